"""Node start/stop for the control nodes (ROS adapter): SIGINT/SIGTERM only set a flag that the
node's loop polls; rospy is shut down afterwards from the loop thread, outside any lock.

rospy's own handler shuts rospy down inside the signal handler, i.e. in the main thread at an
arbitrary point; if that point is inside `with lock:` while a subscriber thread waits for the same
lock, closing the subscriber can wait forever (seen as a node that ignores SIGTERM).
"""
import signal
import threading

import rospy


def init_node(name: str) -> threading.Event:
    """rospy.init_node without rospy's signal handlers; returns the event set on SIGINT/SIGTERM."""
    rospy.init_node(name, disable_signals=True)
    stop = threading.Event()

    def _handler(signum, frame):
        stop.set()
    signal.signal(signal.SIGINT, _handler)
    signal.signal(signal.SIGTERM, _handler)
    return stop


def running(stop: threading.Event) -> bool:
    return not stop.is_set() and not rospy.is_shutdown()


def shutdown(reason: str = 'signal'):
    if not rospy.is_shutdown():
        rospy.signal_shutdown(reason)

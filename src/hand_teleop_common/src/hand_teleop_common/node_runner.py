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


def listen_with_retry(start, address, port, delay):
    """Call start() (binds a server socket, returns the bound port) until it succeeds, waiting
    `delay` s after each OSError (port still taken, e.g. by a previous instance shutting down).
    Returns the port, or None if ROS shut down first."""
    while not rospy.is_shutdown():
        try:
            return start()
        except OSError as e:
            rospy.logwarn('cannot listen on %s:%d (%s); retrying in %.1f s', address, port, e, delay)
            rospy.sleep(delay)
    return None

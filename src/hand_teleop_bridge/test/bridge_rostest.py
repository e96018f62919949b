"""Shared by the bridge's rostest clients: waiting for a bridge node to come up, the master's view of
a topic, and a TestCase base whose class-setup errors are reported with their message.

Waiting for a bridge to come up has no deadline of its own: under load a node start can take tens
of seconds (an import stalled 20 s at load 20 on the 2-core test VM) and how long it takes is not
what these suites test. The .test's time-limit bounds it.
"""

import time
import traceback
import unittest

import rosgraph
import rospy


def wait_for(pred, timeout=10.0, step=0.05):
    """Poll pred() until it is true (True) or `timeout` s passed (False); timeout None: no
    deadline (until ROS shuts down)."""
    end = None if timeout is None else time.time() + timeout
    while end is None or time.time() < end:
        if pred():
            return True
        if rospy.is_shutdown():
            break
        time.sleep(step)
    return False


def bridge_port(node='/hand_teleop_bridge'):
    """The port the bridge node bound (its ~actual_port), once it has bound it."""
    assert wait_for(lambda: rospy.has_param(node + '/actual_port'), None), 'ROS shut down'
    return rospy.get_param(node + '/actual_port')


def master_nodes_on(topic, kind):
    """Nodes the master lists as publishers (kind 'pub') or subscribers ('sub') of `topic`."""
    pubs, subs, _ = rosgraph.Master('/t').getSystemState()
    return [n for t, nodes in (pubs if kind == 'pub' else subs) if t == topic for n in nodes]


class ClassSetupTestCase(unittest.TestCase):
    """rosunit writes an exception in setUpClass only as an error count, without its message or any
    test case ("errors without test cases"). Subclasses put their class setup in setUpSuite();
    its exception fails every test with the traceback instead."""

    setup_error = None

    @classmethod
    def setUpSuite(cls):
        pass

    @classmethod
    def setUpClass(cls):
        try:
            cls.setUpSuite()
        except Exception:
            cls.setup_error = traceback.format_exc()

    def setUp(self):
        if self.setup_error:
            self.fail('class setup failed:\n' + self.setup_error)

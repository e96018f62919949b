"""ROS adapter for declared parameters: read a node's private parameters, validate them, and
refuse to start (log + exit 1) with a message naming the bad parameter."""

import sys

import rospy

from hand_teleop_common.params import ParamError, validate


def load_private_params(specs):
    """Read every declared parameter from the node's private namespace ('~name').

    Keys under '~' that are not declared are reported as errors (a typo in a YAML file must not
    be silently ignored). On any error the node logs it with rospy.logfatal and exits with status 1.
    """
    try:
        raw = {}
        ns = rospy.get_name() + '/'
        for key in rospy.get_param_names():
            if key.startswith(ns) and '/' not in key[len(ns) :]:
                raw[key[len(ns) :]] = rospy.get_param(key)
        return validate(specs, raw)
    except ParamError as e:
        rospy.logfatal('%s: refusing to start: %s', rospy.get_name(), e)
        sys.exit(1)

"""Parameters of ur_driver_node (no rospy: docs and tests read this without ROS) and the start checks
that span several of them."""

import math

from hand_teleop_common.params import Param


def _nonempty(v):
    return None if v.strip() else 'must not be empty'


PARAMS = [
    Param('robot_ip', str, '127.0.0.1', '', 'UR controller (or simulator) host name or IP', check=_nonempty),
    Param('realtime_port', int, 30003, '', 'realtime interface TCP port', min=1, max=65535),
    Param(
        'primary_port',
        int,
        30001,
        '',
        'primary interface port, used once at start to log the software version',
        min=1,
        max=65535,
    ),
    Param('check_version', bool, True, '', 'read the version message from primary_port at start (warning only)'),
    Param('command_rate', float, 125.0, 'Hz', 'speedj (re)send rate while /joint_speed is fresh', min=1.0, max=500.0),
    Param(
        'speedj_time', float, 0.02, 's', 'speedj t: the arm brakes if no new command comes within t', min=0.008, max=0.2
    ),
    Param(
        'command_timeout',
        float,
        0.02,
        's',
        'a /joint_speed older than this is no longer repeated; stopj is sent',
        min=0.008,
        max=2.0,
    ),
    Param(
        'default_acceleration',
        float,
        10.0,
        'rad/s^2',
        'speedj a when points[0].accelerations is empty',
        min=0.01,
        max=100.0,
    ),
    Param('max_acceleration', float, 40.0, 'rad/s^2', 'upper clamp of speedj a', min=0.01, max=100.0),
    Param(
        'max_joint_speed',
        float,
        math.pi,
        'rad/s',
        'joint speed limit; faster vectors are scaled down',
        min=0.01,
        max=3.2,
    ),
    Param(
        'stop_acceleration', float, 40.0, 'rad/s^2', 'stopj a when input goes stale and at shutdown', min=0.1, max=100.0
    ),
    Param('connect_timeout', float, 1.0, 's', 'TCP connect timeout', min=0.01, max=30.0),
    Param('data_timeout', float, 0.5, 's', 'no realtime packet for this long -> reconnect', min=0.02, max=30.0),
    Param('reconnect_min', float, 0.1, 's', 'first reconnect delay (doubles up to reconnect_max)', min=0.01, max=60.0),
    Param('reconnect_max', float, 2.0, 's', 'longest reconnect delay', min=0.01, max=60.0),
    Param('joint_prefix', str, '', '', 'prefix of the joint names in /joint_states'),
    Param('base_frame', str, 'base', '', 'frame of ~tool_pose (ROS-I base = controller Base)', check=_nonempty),
]


def start_problems(p):
    """(fatal, warnings): messages about parameter combinations; the node refuses to start on any fatal one."""
    fatal, warnings = [], []
    if p.speedj_time < 1.0 / p.command_rate:
        fatal.append(
            'parameter speedj_time (%.4f s) must be >= 1/command_rate (%.4f s)' % (p.speedj_time, 1.0 / p.command_rate)
        )
    if p.reconnect_min > p.reconnect_max:
        fatal.append('parameter reconnect_min must be <= reconnect_max')
    if p.default_acceleration > p.max_acceleration:
        warnings.append(
            'default_acceleration %.2f > max_acceleration %.2f: it will be clamped'
            % (p.default_acceleration, p.max_acceleration)
        )
    return fatal, warnings


__all__ = ['PARAMS', 'start_problems']

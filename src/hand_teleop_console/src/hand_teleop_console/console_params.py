"""Declared parameters of console_node (config/console.yaml documents each one; no ROS import),
and the page configuration (/config.json) built from them."""

import re

from hand_teleop_common.params import Param, validate

DEFAULT_CAMERAS = ['/camera1/image/compressed', '/camera2/image/compressed', '/camera3/image/compressed']
_TOPIC = re.compile(r'^/[A-Za-z][A-Za-z0-9_/]*$')


def _bridge_url(v):
    if not re.match(r'^wss?://[^\s/]+(/\S*)?$', v):
        return 'must be a ws:// or wss:// URL ("{host}" stands for the host the page was loaded from)'
    return None


def _topics(v):
    if not v:
        return 'at least one camera topic'
    for t in v:
        if not isinstance(t, str) or not _TOPIC.match(t) or t.endswith('/') or '//' in t:
            return 'entries must be absolute ROS topic names'
    if len(set(v)) != len(v):
        return 'duplicate topics'
    return None


SPECS = [
    Param(
        'address',
        str,
        '127.0.0.1',
        '',
        'interface address the HTTP server binds ("0.0.0.0" = all; '
        'the console can publish to the robot: keep it on localhost unless the network is trusted)',
    ),
    Param(
        'port', int, 8080, '', 'TCP port; 0 picks a free port (the bound one goes to ~actual_port)', min=0, max=65535
    ),
    Param(
        'bridge_url',
        str,
        'ws://127.0.0.1:9090',
        '',
        'rosbridge endpoint the page connects to; "{host}" is replaced by the host name the page was loaded from',
        check=_bridge_url,
    ),
    Param(
        'virtual_hand',
        bool,
        False,
        '',
        'virtual-hand input enabled when the page loads (it is always shown; false = the user must tick it first)',
    ),
    Param(
        'vhand_hand',
        str,
        'left',
        '',
        'Human_Orion hand the virtual hand fills (the control nodes\' `hand`)',
        choices=('left', 'right'),
    ),
    Param(
        'vhand_rate',
        float,
        90.0,
        'Hz',
        'virtual-hand publishing rate (Leap/Unity ~90-110 Hz; the arm '
        'nodes stop the arm when frames are older than their hand_timeout)',
        min=20.0,
        max=200.0,
    ),
    Param(
        'cameras',
        list,
        list(DEFAULT_CAMERAS),
        '',
        'sensor_msgs/CompressedImage topics shown side by side',
        check=_topics,
    ),
    Param(
        'camera_throttle',
        float,
        0.05,
        's',
        'least interval between two frames of one camera sent to the page (rosbridge throttle_rate)',
        min=0.0,
        max=10.0,
    ),
    Param(
        'joint_states_throttle',
        float,
        0.033,
        's',
        'least interval between /joint_states sent to the page',
        min=0.0,
        max=10.0,
    ),
    # Staleness: data older than its timeout is marked stale on the page (greyed, no green values), and
    # the connection pill is green only while /joint_states and /teleop/status are both fresh.
    Param(
        'camera_timeout',
        float,
        1.0,
        's',
        'a camera image older than this is marked stale (15 Hz shipped: '
        '15 frame periods; 3 frame periods at the browser test\'s 3 Hz)',
        min=0.1,
        max=30.0,
    ),
    Param(
        'joint_states_timeout',
        float,
        0.5,
        's',
        '/joint_states older than this: the 3-D view is marked stale '
        '(driver 125 Hz, sent to the page every joint_states_throttle)',
        min=0.1,
        max=30.0,
    ),
    Param(
        'status_timeout',
        float,
        0.5,
        's',
        '/teleop/status older than this: the status values and the stop '
        'state are marked stale (status_rate 10 Hz: 5 periods)',
        min=0.1,
        max=30.0,
    ),
    Param(
        'gripper_timeout',
        float,
        0.5,
        's',
        '/SModelRobotInput older than this: the gripper state is marked '
        'stale (driver 50 Hz, sent to the page at 10 Hz)',
        min=0.1,
        max=30.0,
    ),
    Param(
        'retry_startup_delay',
        float,
        2.0,
        's',
        'wait between attempts while the port cannot be bound',
        min=0.1,
        max=60.0,
    ),
]


def load(raw):
    return validate(SPECS, raw)


def page_config(p):
    """The page's /config.json (contract keys bridge_url, virtual_hand, cameras, plus rates in ms/Hz)."""
    return {
        'bridge_url': p.bridge_url,
        'virtual_hand': p.virtual_hand,
        'cameras': list(p.cameras),
        'vhand_hand': p.vhand_hand,
        'vhand_rate_hz': p.vhand_rate,
        'camera_throttle_ms': int(round(p.camera_throttle * 1000)),
        'joint_states_throttle_ms': int(round(p.joint_states_throttle * 1000)),
        'timeouts_ms': {
            'camera': int(round(p.camera_timeout * 1000)),
            'joint_states': int(round(p.joint_states_timeout * 1000)),
            'status': int(round(p.status_timeout * 1000)),
            'gripper': int(round(p.gripper_timeout * 1000)),
        },
    }

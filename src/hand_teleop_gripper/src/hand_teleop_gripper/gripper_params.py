"""Parameters of gripper_driver_node (no rospy: docs and tests read this without ROS) and the start
check that spans two of them."""

from hand_teleop_common.params import Param
from hand_teleop_gripper import robotiq_registers as rq

PARAMS = [
    Param(
        'gripper_ip',
        str,
        '127.0.0.1',
        '',
        'gripper (or simulator) host name or IP',
        check=lambda v: None if v.strip() else 'must not be empty',
    ),
    Param('gripper_port', int, rq.DEFAULT_PORT, '', 'Modbus TCP port', min=1, max=65535),
    Param('unit_id', int, rq.DEFAULT_UNIT_ID, '', 'Modbus unit id (the 3F uses 2)', min=0, max=255),
    Param('status_rate', float, 50.0, 'Hz', 'status read/publish rate', min=1.0, max=100.0),
    Param('min_command_interval', float, 0.01, 's', 'minimum time between two command writes', min=0.0, max=1.0),
    Param('timeout', float, 0.1, 's', 'reply timeout of one Modbus request', min=0.005, max=5.0),
    Param('connect_timeout', float, 1.0, 's', 'TCP connect timeout', min=0.01, max=30.0),
    Param('reconnect_min', float, 0.1, 's', 'first reconnect delay (doubles up to reconnect_max)', min=0.01, max=60.0),
    Param('reconnect_max', float, 2.0, 's', 'longest reconnect delay', min=0.01, max=60.0),
]


def start_problems(p):
    """Messages about parameter combinations the node refuses to start with."""
    return ['parameter reconnect_min must be <= reconnect_max'] if p.reconnect_min > p.reconnect_max else []


__all__ = ['PARAMS', 'start_problems']

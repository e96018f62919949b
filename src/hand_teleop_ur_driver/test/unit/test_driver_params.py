"""ur_driver_node's parameter declarations (read without ROS) and its start checks."""

import subprocess
import sys

from hand_teleop_common.params import validate
from hand_teleop_ur_driver.driver_params import PARAMS, start_problems


def test_declaration_module_imports_no_rospy():
    code = 'import sys, hand_teleop_ur_driver.driver_params; sys.exit("rospy" in sys.modules)'
    assert subprocess.run([sys.executable, '-c', code]).returncode == 0


def test_defaults_start_without_problems():
    assert start_problems(validate(PARAMS, {})) == ([], [])


def test_speedj_time_shorter_than_the_send_period_is_fatal():
    fatal, _ = start_problems(validate(PARAMS, {'command_rate': 100.0, 'speedj_time': 0.008}))
    assert len(fatal) == 1 and 'speedj_time' in fatal[0]


def test_reconnect_min_above_max_is_fatal():
    fatal, _ = start_problems(validate(PARAMS, {'reconnect_min': 3.0, 'reconnect_max': 2.0}))
    assert fatal == ['parameter reconnect_min must be <= reconnect_max']


def test_default_acceleration_above_max_only_warns():
    fatal, warnings = start_problems(validate(PARAMS, {'default_acceleration': 50.0, 'max_acceleration': 40.0}))
    assert fatal == [] and len(warnings) == 1 and 'clamped' in warnings[0]

"""Declared parameters of the ur5_sim node (pure, no ROS): config/sim.yaml (servers, rates,
cameras) and config/scene.yaml (cell layout), validated with hand_teleop_control.params."""
import math

from hand_teleop_control.params import Param

from ur5_sim import ur5_model


def _rate_multiple_of_125(v):
    return None if abs(v / 125.0 - round(v / 125.0)) < 1e-9 else 'must be a multiple of 125 Hz'


def _port(name, default, doc):
    return Param(name, int, default, '', doc, min=0, max=65535)


SIM_PARAMS = (
    Param('host', str, '0.0.0.0', '', 'address the controller servers listen on'),
    _port('primary_port', 30001, 'UR primary interface port (version message + 10 Hz state); 0 = any free port'),
    _port('secondary_port', 30002, 'UR secondary interface port (10 Hz state)'),
    _port('realtime_port', 30003, 'UR realtime interface port (125 Hz, 1060-byte packets)'),
    _port('modbus_port', 502, 'Robotiq 3F Modbus TCP port (502 needs root; use e.g. 5020 unprivileged)'),
    Param('physics_rate', float, 500.0, 'Hz', 'physics and joint-control tick rate', min=500.0, max=2000.0,
          check=_rate_multiple_of_125),
    Param('solver_iterations', int, 30, '', 'pybullet constraint solver iterations per tick', min=5, max=200),
    Param('max_lag', float, 0.01, 's', 'largest backlog the real-time loop catches up before dropping ticks',
          min=0.004, max=1.0),
    Param('truth_rate', float, 50.0, 'Hz', 'rate of the /sim ground-truth topics', min=1.0, max=500.0),
    Param('set_robot_description', bool, True, '', 'write the cell URDF to /robot_description'),
    Param('gripper_activation_time', float, 1.5, 's', 'duration of the gripper activation (gIMC=1)', min=0.0, max=30.0),
    Param('gripper_mode_change_time', float, 0.6, 's', 'duration of a grasp-mode change (gIMC=2)', min=0.0, max=30.0),
    Param('cameras_enabled', bool, True, '', 'render and publish the three cameras'),
    Param('camera_rate', float, 15.0, 'Hz', 'camera frame rate (all three cameras)', min=0.5, max=30.0),
    Param('camera_width', int, 320, 'px', 'image width', min=64, max=1920),
    Param('camera_height', int, 240, 'px', 'image height', min=48, max=1080),
    Param('jpeg_quality', int, 80, '', 'JPEG quality 1..95', min=1, max=95),
)

SCENE_PARAMS = (
    Param('table_height', float, 0.75, 'm', 'table top above the floor (robot base_link is bolted to it)',
          min=0.3, max=1.5),
    Param('q0', list, list(ur5_model.Q0), 'rad', 'initial joints shoulder_pan..wrist_3', length=6),
    Param('canister_xy', list, [0.60, 0.25], 'm', 'canister centre (x, y) in base_link', length=2),
    Param('canister_yaw', float, 0.0, 'rad', 'canister rotation about z', min=-math.pi, max=math.pi),
    Param('canister_radius', float, 0.033, 'm', 'canister radius', min=0.01, max=0.1),
    Param('canister_height', float, 0.115, 'm', 'canister height', min=0.02, max=0.4),
    Param('canister_mass', float, 0.02, 'kg', 'canister mass (empty aluminium can)', min=0.001, max=2.0),
    Param('canister_friction', float, 0.8, '', 'canister Coulomb friction coefficient', min=0.05, max=3.0),
    Param('place_target_xyz', list, [0.50, -0.20, 0.0575], 'm',
          'where the canister should be put down (centre, base_link)', length=3),
)


def cell_config(p):
    """CellConfig from a validated namespace holding SIM_PARAMS + SCENE_PARAMS."""
    from ur5_sim.cell import CellConfig     # imports pybullet, which prints to stdout
    return CellConfig(physics_rate=p.physics_rate, table_height=p.table_height, q0=tuple(p.q0),
                      canister_xy=tuple(p.canister_xy), canister_yaw=p.canister_yaw,
                      canister_radius=p.canister_radius, canister_height=p.canister_height,
                      canister_mass=p.canister_mass, canister_friction=p.canister_friction,
                      solver_iterations=p.solver_iterations,
                      gripper_activation_time=p.gripper_activation_time,
                      gripper_mode_change_time=p.gripper_mode_change_time)


__all__ = ['SIM_PARAMS', 'SCENE_PARAMS', 'cell_config']

"""Declared parameters of the control nodes (reaching, manipulating, grasping, gesture mode, teleop
status) and builders from a validated namespace to the pure configs (no ROS import). README tables:
`python3 -m hand_teleop_control.control_params`.

The shipped YAMLs in config/ are the one source of the values: the defaults declared here equal them
(test_control_params checks it), and tests and benches build their configs with shipped_arm_config().
The arm nodes load config/arm.yaml (shared) and then their own file (ARM_CONFIG_FILES)."""

import math
import os

from hand_teleop_common.params import Param, load_yaml, validate
from hand_teleop_common.vocabulary import MANIPULATING, REACHING
from hand_teleop_control import safety, teleop_status
from hand_teleop_control.control_laws import ArmConfig, GraspConfig
from hand_teleop_control.filters import OneEuroParams
from hand_teleop_control.gestures import GestureConfig
from hand_teleop_control.hand_mapping import UNITY2ROS, HandMapping, check_unity_to_base

TWO_PI = 2.0 * math.pi
CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'config')
ARM_CONFIG_FILES = {REACHING: ('arm.yaml', 'reaching.yaml'), MANIPULATING: ('arm.yaml', 'manipulating.yaml')}
Q_LIMIT = [6.283185, 6.283185, 3.141593, 6.283185, 6.283185, 6.283185]  # rad, as written in config/arm.yaml


def _hand_params(default_side):
    return [
        Param('hand', str, default_side, '', 'which Human_Orion hand drives this node', choices=('left', 'right')),
        Param(
            'unity_to_base',
            list,
            list(UNITY2ROS),
            '',
            'row-major 3x3 M, v_base_link = M v_unity; orthonormal, det -1 (Unity is left-handed). '
            'Default = ROS# Unity2Ros (x,y,z)->(z,-x,y): operator forward = base_link +x, up = +z',
            length=9,
            check=check_unity_to_base,
        ),
        Param(
            'unit_tolerance',
            float,
            0.05,
            '',
            'accepted deviation of the norms of palm_normal and palm_direction from 1',
            min=0.0,
            max=0.5,
        ),
        Param(
            'orthogonality_tolerance',
            float,
            0.2,
            '',
            'accepted abs(palm_normal . palm_direction), i.e. cosine of their angle',
            min=0.0,
            max=0.9,
        ),
    ]


def _filter_params():
    return [
        Param('filter_enabled', bool, True, '', 'One-Euro filtering of palm position and hand rotation'),
        Param('position_min_cutoff', float, 2.0, 'Hz', 'One-Euro cutoff of the palm position at rest', min=1e-3),
        Param('position_beta', float, 40.0, 'Hz/(m/s)', 'cutoff increase per m/s of palm speed', min=0.0),
        Param('position_d_cutoff', float, 1.0, 'Hz', 'cutoff of the palm speed estimate', min=1e-3),
        Param('rotation_min_cutoff', float, 2.0, 'Hz', 'One-Euro cutoff of the hand rotation at rest', min=1e-3),
        Param('rotation_beta', float, 4.0, 'Hz/(rad/s)', 'cutoff increase per rad/s of hand angular speed', min=0.0),
        Param('rotation_d_cutoff', float, 1.0, 'Hz', 'cutoff of the angular speed estimate', min=1e-3),
        Param('filter_reset_after', float, 0.5, 's', 'a longer gap between hand frames restarts the filters', min=1e-3),
    ]


def arm_param_specs(law):
    """Parameters of reaching_node (law=REACHING) or manipulating_node (law=MANIPULATING)."""
    specs = (
        _hand_params('left')
        + [
            Param('motion_scale', float, 1.0, 'm/m', 'gripper displacement per palm displacement', min=0.01, max=10.0),
        ]
        + _filter_params()
        + [
            Param(
                'rate', float, 125.0, 'Hz', 'control tick between hand frames (UR needs 125 Hz)', min=10.0, max=1000.0
            ),
            Param(
                'hand_timeout',
                float,
                0.03,
                's',
                'hand input older than this decelerates the arm to rest at a_max',
                min=0.005,
                max=2.0,
            ),
            Param(
                'hand_stop_timeout',
                float,
                0.05,
                's',
                'hand input older than this with the arm still commanded to '
                'move: zero speed at once, braked by the controller at stop_acceleration (> hand_timeout)',
                min=0.01,
                max=2.0,
            ),
            Param(
                'stop_acceleration',
                float,
                40.0,
                'rad/s^2',
                'speedj a of that zero command (controller-side braking, not a commanded ramp)',
                min=0.01,
                max=40.0,
            ),
            Param(
                'joint_state_timeout',
                float,
                0.2,
                's',
                '/joint_states older than this -> zero joint speed',
                min=0.005,
                max=2.0,
            ),
            Param(
                'min_frame_interval',
                float,
                0.004,
                's',
                'lower bound of the frame interval over which a palm displacement is spread',
                min=1e-4,
                max=0.1,
            ),
            Param(
                'max_frame_interval',
                float,
                0.1,
                's',
                'frames further apart are not differenced (re-anchor)',
                min=0.005,
                max=1.0,
            ),
            Param(
                'max_hand_step',
                float,
                0.05,
                'm',
                'larger palm jump between two frames = tracking glitch, ignored (re-anchor)',
                min=1e-3,
                max=1.0,
            ),
            Param(
                'qd_max',
                list,
                [1.0, 1.0, 1.5, 2.0, 2.0, 2.0],
                'rad/s',
                'joint speed limits (whole vector scaled)',
                length=6,
                min=1e-3,
                max=math.pi,
            ),
            Param(
                'a_max',
                list,
                [3.0] * 6,
                'rad/s^2',
                'joint acceleration limits of the commanded joint speeds',
                length=6,
                min=0.01,
                max=40.0,
            ),
            Param(
                'speedj_acceleration',
                float,
                3.0,
                'rad/s^2',
                'acceleration sent with every command (the speedj '
                '`a`): how fast the controller ramps to each new speed; the larger of this and max(a_max) is '
                'sent (a command that expires brakes at the UR driver\'s stop_acceleration)',
                min=0.01,
                max=40.0,
            ),
            Param('q_min', list, [-x for x in Q_LIMIT], 'rad', 'joint lower limits', length=6, min=-TWO_PI, max=TWO_PI),
            Param('q_max', list, list(Q_LIMIT), 'rad', 'joint upper limits', length=6, min=-TWO_PI, max=TWO_PI),
            Param('q_margin', float, 0.1, 'rad', 'band inside the joint limits never commanded into', min=0.0, max=1.0),
            Param(
                'w_stop',
                float,
                0.001,
                '',
                'manipulability at which motion towards a singularity stops '
                '(UR5: wrist centre ~1 cm from the shoulder singularity, or abs(sin q5) ~0.02)',
                min=0.0,
            ),
            Param(
                'w_slow',
                float,
                0.005,
                '',
                'manipulability below which motion towards a singularity slows '
                '(~5 cm from the shoulder singularity; the pick-and-place path stays above 0.016)',
                min=0.0,
            ),
            Param(
                'workspace_min',
                list,
                [-0.9, -0.9, 0.02],
                'm',
                'base_link lower corner (x, y, z) of the box the TCP point stays in; z is the table-top floor',
                length=3,
            ),
            Param('workspace_max', list, [0.9, 0.9, 1.0], 'm', 'base_link upper corner of the workspace box', length=3),
            Param(
                'tcp_offset',
                list,
                [0.0, 0.0, 0.2],
                'm',
                'point kept in the box, in tool0 (default: gripper finger tips ~0.2 m along the flange normal)',
                length=3,
            ),
            Param(
                'workspace_decel',
                float,
                0.5,
                'm/s^2',
                'braking deceleration towards a box wall (the step towards a wall is capped at sqrt(2 a d))',
                min=0.01,
                max=10.0,
            ),
            Param(
                'tracking_gain',
                float,
                5.0,
                '1/s',
                'correction of the execution error (what the arm did not '
                'execute of the commands) per second; 0 = open loop',
                min=0.0,
                max=50.0,
            ),
            Param(
                'max_tracking_error',
                float,
                0.03,
                'm',
                'the execution reference stays this close to the measured '
                'tool0 (larger errors are dropped, not stored)',
                min=1e-4,
                max=0.5,
            ),
            Param(
                'max_tracking_rotation_error',
                float,
                0.3,
                'rad',
                'same for the tool0 orientation',
                min=1e-3,
                max=math.pi,
            ),
            Param(
                'prediction_time',
                float,
                0.024,
                's',
                'lead of the predicted hand pose p + t v (hand velocity v): '
                'makes up the One-Euro lag, the frame interval and the limiter lag; 0 = no prediction',
                min=0.0,
                max=0.1,
            ),
            Param(
                'prediction_cutoff',
                float,
                5.0,
                'Hz',
                'low-pass cutoff of the hand velocity used for the prediction',
                min=0.1,
                max=100.0,
            ),
            Param(
                'status_rate',
                float,
                10.0,
                'Hz',
                'rate of the ~status messages (hand_teleop_msgs/ArmStatus)',
                min=0.1,
                max=125.0,
            ),
            Param(
                'sched_fifo_priority',
                int,
                0,
                '',
                '0 = normal scheduling; 1..99 = SCHED_FIFO priority of all node '
                'threads (lower hand->command latency on a loaded machine; needs CAP_SYS_NICE)',
                min=0,
                max=99,
            ),
        ]
    )
    if law == REACHING:
        specs += [
            Param('c1', float, 0.9, '', 'grab strength that engages the clutch (Algorithm 1 c1)', min=0.0, max=1.0),
            Param(
                'c1_release',
                float,
                0.85,
                '',
                'grab strength below which the clutch releases (hysteresis)',
                min=0.0,
                max=1.0,
            ),
        ]
    elif law == MANIPULATING:
        specs += [
            Param(
                'max_hand_rotation_step',
                float,
                0.6,
                'rad',
                'larger hand rotation between two frames = tracking glitch, ignored (re-anchor)',
                min=0.01,
                max=math.pi,
            ),
        ]
    else:
        raise ValueError(law)
    return specs


def grasp_param_specs():
    return [
        Param('hand', str, 'left', '', 'which Human_Orion hand drives the gripper', choices=('left', 'right')),
        Param('c2', float, 0.1, '', 'grab strength below which the gripper opens (Algorithm 3 c2)', min=0.0, max=0.99),
        Param('position_max', int, 255, 'register', 'rPRx at a full fist (255 = fully closed)', min=1, max=255),
        Param(
            'speed_floor', int, 40, 'register', 'rSPx at zero grab speed (so the gripper always moves)', min=0, max=255
        ),
        Param('speed_full', float, 2.0, '1/s', 'grab speed (grab strength per second) giving rSPx = 255', min=1e-3),
        Param('force', int, 100, 'register', 'rFRx, 0 (~15 N) .. 255 (~60 N)', min=0, max=255),
        Param('gripper_mode', int, 0, '', 'rMOD: 0 basic, 1 pinch, 2 wide, 3 scissor', min=0, max=3),
        Param(
            'min_frame_interval',
            float,
            0.004,
            's',
            'lower bound of the interval used for the grab speed',
            min=1e-4,
            max=0.1,
        ),
        Param('max_frame_interval', float, 0.1, 's', 'a longer gap gives grab speed 0', min=0.005, max=1.0),
        Param(
            'hand_timeout',
            float,
            0.5,
            's',
            'console open/close are refused while a present hand drives the '
            'gripper (manipulating mode, frames newer than this)',
            min=0.01,
            max=10.0,
        ),
        Param('command_speed', int, 128, 'register', 'rSPx of the console open/close commands', min=0, max=255),
    ]


def gesture_param_specs():
    return _hand_params('right') + [
        Param(
            'hold_time', float, 0.3, 's', 'a gesture must persist this long before the mode changes', min=0.0, max=5.0
        ),
        Param(
            'thumbs_grab_on',
            float,
            0.8,
            '',
            'grab strength at which the four fingers count as curled',
            min=0.0,
            max=1.0,
        ),
        Param('thumbs_grab_off', float, 0.6, '', 'grab strength below which they no longer count', min=0.0, max=1.0),
        Param('thumbs_pinch_max', float, 0.5, '', 'pinch strength above which it is not a thumbs-up', min=0.0, max=1.0),
        Param(
            'thumb_up_on_angle',
            float,
            25.0,
            'deg',
            'thumb-side hand axis within this of world up: on',
            min=1.0,
            max=89.0,
        ),
        Param('thumb_up_off_angle', float, 35.0, 'deg', 'thumb-side hand axis beyond this: off', min=1.0, max=89.0),
        Param('open_grab_on', float, 0.1, '', 'grab strength at/below which the hand counts as open', min=0.0, max=1.0),
        Param('open_grab_off', float, 0.25, '', 'grab strength above which it no longer counts', min=0.0, max=1.0),
        Param('open_pinch_max', float, 0.3, '', 'pinch strength above which the hand is not open', min=0.0, max=1.0),
    ]


# -- builders (raise ValueError with the parameter name on inconsistent combinations) ----------
def mapping_from(ns, scale=1.0) -> HandMapping:
    return HandMapping.from_params(ns.unity_to_base, scale, ns.unit_tolerance, ns.orthogonality_tolerance)


def filter_params_from(ns):
    pos = OneEuroParams(
        ns.position_min_cutoff, ns.position_beta, ns.position_d_cutoff, ns.filter_enabled, ns.filter_reset_after
    )
    rot = OneEuroParams(
        ns.rotation_min_cutoff, ns.rotation_beta, ns.rotation_d_cutoff, ns.filter_enabled, ns.filter_reset_after
    )
    return pos, rot


def arm_config_from(ns, law) -> ArmConfig:
    try:
        limits = safety.Limits(
            qd_max=ns.qd_max,
            a_max=ns.a_max,
            q_min=ns.q_min,
            q_max=ns.q_max,
            q_margin=ns.q_margin,
            w_stop=ns.w_stop,
            w_slow=ns.w_slow,
        )
    except ValueError as e:
        raise ValueError(f'parameters qd_max/a_max/q_min/q_max/q_margin/w_stop/w_slow: {e}') from None
    lo, hi = ns.workspace_min, ns.workspace_max
    try:
        box = safety.WorkspaceBox(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])
    except ValueError as e:
        raise ValueError(f'parameters workspace_min/workspace_max: {e}') from None
    if ns.min_frame_interval > ns.max_frame_interval:
        raise ValueError('parameter min_frame_interval must be <= max_frame_interval')
    if ns.hand_stop_timeout <= ns.hand_timeout:
        raise ValueError('parameter hand_stop_timeout must be > hand_timeout')
    extra = {}
    if law == REACHING:
        if ns.c1_release > ns.c1:
            raise ValueError('parameter c1_release must be <= c1')
        extra = dict(c1=ns.c1, c1_release=ns.c1_release)
    else:
        extra = dict(max_hand_rotation_step=ns.max_hand_rotation_step)
    return ArmConfig(
        law=law,
        dt=1.0 / ns.rate,
        hand_timeout=ns.hand_timeout,
        joint_state_timeout=ns.joint_state_timeout,
        min_frame_interval=ns.min_frame_interval,
        max_frame_interval=ns.max_frame_interval,
        max_hand_step=ns.max_hand_step,
        limits=limits,
        workspace=box,
        tcp_offset=tuple(ns.tcp_offset),
        workspace_decel=ns.workspace_decel,
        tracking_gain=ns.tracking_gain,
        max_tracking_error=ns.max_tracking_error,
        max_tracking_rotation_error=ns.max_tracking_rotation_error,
        prediction_time=ns.prediction_time,
        prediction_cutoff=ns.prediction_cutoff,
        **extra,
    )


def grasp_config_from(ns) -> GraspConfig:
    if ns.min_frame_interval > ns.max_frame_interval:
        raise ValueError('parameter min_frame_interval must be <= max_frame_interval')
    return GraspConfig(
        c2=ns.c2,
        position_max=ns.position_max,
        speed_floor=ns.speed_floor,
        speed_full=ns.speed_full,
        force=ns.force,
        mode=ns.gripper_mode,
        min_frame_interval=ns.min_frame_interval,
        max_frame_interval=ns.max_frame_interval,
    )


def gesture_config_from(ns) -> GestureConfig:
    try:
        return GestureConfig(
            hold_time=ns.hold_time,
            thumbs_grab_on=ns.thumbs_grab_on,
            thumbs_grab_off=ns.thumbs_grab_off,
            thumbs_pinch_max=ns.thumbs_pinch_max,
            thumb_up_on_angle=ns.thumb_up_on_angle,
            thumb_up_off_angle=ns.thumb_up_off_angle,
            open_grab_on=ns.open_grab_on,
            open_grab_off=ns.open_grab_off,
            open_pinch_max=ns.open_pinch_max,
        )
    except ValueError as e:
        raise ValueError(f'gesture thresholds: {e}') from None


# -- the shipped configuration ------------------------------------------------------------------
def arm_yaml(law, config_dir=None) -> dict:
    """The raw parameters of the arm node of `law` as its launch loads them: config/arm.yaml, then
    the node's own file over it (files missing from config_dir are skipped)."""
    raw = {}
    for name in ARM_CONFIG_FILES[law]:
        path = os.path.join(config_dir or CONFIG_DIR, name)
        if os.path.isfile(path):
            raw.update(load_yaml(path))
    return raw


def shipped_arm_params(law, config_dir=None):
    """Validated namespace of the arm node of `law` from the shipped YAMLs."""
    return validate(arm_param_specs(law), arm_yaml(law, config_dir))


def shipped_arm_config(law, config_dir=None) -> ArmConfig:
    """The ArmConfig the arm node of `law` runs with (tests and benches start from it)."""
    return arm_config_from(shipped_arm_params(law, config_dir), law)


NODE_SPECS = {
    'reaching_node': lambda: arm_param_specs(REACHING),
    'manipulating_node': lambda: arm_param_specs(MANIPULATING),
    'grasping_node': grasp_param_specs,
    'gesture_mode_node': gesture_param_specs,
    'teleop_status_node': teleop_status.param_specs,
}

if __name__ == '__main__':
    from hand_teleop_common.params import describe

    for node, specs in NODE_SPECS.items():
        print(f'\n### {node}\n')
        print(describe(specs()))

"""Parameters of the hand-session planner and its signal synthesis (units in the comments; hand
speeds are palm speeds in the Unity world frame), and the control-law thresholds the plan is made for."""

from dataclasses import dataclass
from typing import Tuple

CLUTCH_GRAB = 0.9  # c1 of Algorithm 1 (the reaching clutch engages at this grab strength)
GRIP_GRAB = 0.1  # c2 of Algorithm 3 (f_P = 0 below)


@dataclass
class PlanParams:
    """Planner parameters (units in the comments). Hand speeds are palm speeds in Unity."""

    rate_hz: float = 110.0  # Hz, mean Leap frame rate
    rate_jitter: float = 0.0008  # s, std of the frame interval (Leap rate is uneven)
    palm_home: Tuple[float, float, float] = (-0.12, 1.0, 0.35)  # Unity m, arm hand, seated
    max_stroke: float = 0.16  # m (hand), longest comfortable clutched stroke
    min_strokes: int = 2  # reaching always shows re-anchoring
    reach_peak_speed: float = 0.22  # m/s, palm peak speed in reaching strokes
    return_peak_speed: float = 0.30  # m/s, re-anchoring strokes (arm does not move)
    fine_peak_speed: float = 0.08  # m/s, fine approach
    carry_peak_speed: float = 0.12  # m/s, lift/carry/lower
    rotate_rate: float = 0.35  # rad/s, mean wrist rotation rate
    joint_speed_limit: Tuple[float, ...] = (1.0, 1.0, 1.5, 2.0, 2.0, 2.0)  # rad/s, control nodes' qd_max
    joint_speed_fraction: float = 0.5  # planned peak joint speeds stay below this share of it
    ee_peak_speed: float = 0.22  # m/s, cap of the gripper's planned peak speed (any scale)
    carry_turn: bool = True  # turn the wrist during the carry to face the place radially
    reach_back: float = 0.10  # m, back-off before a sideways reach past the canister
    stroke_settle: float = 0.35  # s, fist held still at the end of a reaching stroke
    grasp_offset: float = 0.115  # m, tool0 -> canister axis along tool0 z at the grasp
    held_offset: float = 0.122  # m, the same once held: in the ur5_sim world the closed
    # 3F holds the canister axis 0.120-0.124 m out along tool0 z
    # (/sim truth of 6 closed-loop runs, 2 scenes)
    held_lateral: float = 0.006  # m, and 0.004-0.008 m along tool0 x (the single middle
    # finger pushes it against the two others: off-centre)
    grasp_height: float = 0.07  # m, tool0 axis height above the table top at the grasp
    min_standoff: float = 0.08  # m, shortest pre-grasp standoff tried
    standoff: float = 0.20  # m, longest pre-grasp standoff (the open 3F, fingertips
    # ~0.22 m out and +-0.10 m wide, can always turn there about
    # tool0 without touching the canister)
    approach_yaw_offset: Tuple[float, float] = (8.0, 18.0)  # deg, |extra yaw| vs the radial direction
    lift_height: float = 0.10  # m
    hold_lifted: float = 2.8  # s
    place_drop: float = 0.004  # m, released this high above the grasp height
    retreat: float = 0.10  # m, straight back along the approach after release
    retreat_up: float = 0.05  # m, then up
    release_wait: float = 3.0  # s, hand held still after opening: Algorithm 3 opens at the
    # floor speed once the grab stops changing (slow fingers)
    fist_grab: float = 0.97  # grab strength of a closed fist (noise keeps it < 1)
    relaxed_grab: float = 0.45  # relaxed, partly curled hand (no gesture)
    open_grab: float = 0.02  # flat open hand
    thumbs_grab: float = 0.95
    grab_noise: float = 0.006  # std of grab strength noise
    tremor_amp: Tuple[float, float] = (0.00015, 0.0004)  # m, per-axis tremor amplitude range
    tremor_freq: Tuple[float, float] = (8.0, 12.0)  # Hz
    position_noise: float = 0.00015  # m, std of Leap position noise per axis
    angle_noise: float = 0.0010  # rad, std of palm vector angular noise
    velocity_noise: float = 0.004  # m/s, std of palm velocity noise
    n_dropouts: int = 3
    dropout_s: Tuple[float, float] = (0.05, 0.30)  # s
    gesture_hold: float = 0.9  # s a mode gesture is held
    mode_event_delay: float = 0.30  # s from gesture onset to Unity's /system_mode message
    start_idle: float = 1.5  # s of idle hand at the start
    end_idle: float = 1.0  # s after the hand left the view
    arm_hand: str = 'left'  # hand that drives the arm
    gesture_hand: str = 'right'  # hand that makes the mode gestures
    gesture_palm_home: Tuple[float, float, float] = (0.15, 1.0, 0.33)  # Unity m, gesture hand

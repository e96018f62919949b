"""The paper's control laws as pure step functions and small state machines (no ROS import).

Algorithm 1 (reaching) and Algorithm 2 (manipulating), per control cycle k (dt = 8 ms):
    theta_k <- /joint_states;  B_k = FK(theta_k) = [E_k p_k; 0 1]   (base_link -> tool0)
    p_{k+1} = p_k + dp;  E_{k+1} = E_k (reaching)  or  T E_k (manipulating)
    theta_{k+1} = IK(B_{k+1}, nearest theta_k);  theta_dot = (theta_{k+1} - theta_k) / dt
then the safety limits (singularity slow-down, joint margins, joint speed, acceleration).

Hand frames arrive at their own, uneven rate (Leap ~100 Hz, Unity FixedUpdate ~50 Hz, rosbridge
bursts), not once per cycle. A hand displacement dp (and rotation T = H_k H_{k-1}^-1) between
two frames is therefore added to a *pending* budget and spread over the next frame interval:
each cycle executes v*dt with v = pending / frame interval, and never more than what is
pending. The integral of the commanded motion equals the hand motion (as in the paper), while
the arm moves smoothly between frames instead of in 8 ms bursts. Because each step starts
from the measured theta_k, a lagging joint_states reading does not make the arm overshoot.

Prediction (prediction_time tau > 0, the nodes' default). Spreading a frame's displacement over
the next frame interval, the One-Euro filters and the acceleration limiter each delay the arm
(together ~24 ms: 6 mm at 0.25 m/s). So what goes into the budget is the displacement of the
predicted hand pose p + L, not of p: dp + L_k - L_{k-1}, with the lead L = tau v s^2 / (s^2 +
floor^2), v the filtered hand velocity low-passed again (two stages, lag 1 / (2 pi
prediction_cutoff)), s = |v|; the speed floor (PREDICTION_SPEED_FLOOR) keeps the velocity noise
of a hand at rest out of it. Rotations likewise (angular velocity, PREDICTION_RATE_FLOOR). The
lead terms telescope: a motion from rest to rest adds up to exactly the hand motion, so the
reference and the budget stay what the hand did, and a hand that stops leaves the arm at its
final pose (a filtered hand decelerates: the lead shrinks with it). A hand stopping dead is
braked past by about the lead (the arm cannot stop at once; without the lead its lag absorbs part
of the braking), then taken back. Motion that a limit drops (leash, workspace wall) is counted
against the lead first (its share shrinks until the hand rests), so the lead's retraction never
takes the dropped part off the hand motion a second time.

Clutch (Algorithm 1): the arm moves only while grab_strength >= c1 (0.9); it is released below
c1_release (hysteresis; the paper has a single threshold). The first frame after (re-)engaging
only re-anchors (no dp from the released period), so there is never a jump.

Stops: stale joint_states -> decelerate to rest at once (nothing to integrate from; the hand
motion is kept, the arm catches up when they resume); hand stale -> decelerate, keeping the last
frame and the budget (a late frame continues the motion); hand lost, invalid, clutch open, IK
failure -> decelerate to rest within the acceleration limit.

Limits hold in the command stream. Every command differs from the previous command of the
stream the arm receives (/joint_speed) by at most a_max dt, dt the time since that command (its
command time; at most one control period). The previous command is this node's own last one,
unless the stream shows a later one that is not (observe_command): a stop (the regulator's
zeros after a stall, sent with their own braking acceleration: the next command continues from
where that braking has taken the controller's speed), or the other arm node's last command
(hand-over). A node that takes over with no live stream starts from the measured joint speed.

Closing the loop on the measured pose. Starting each step from the measured theta_k keeps the
arm from overshooting on late joint_states, but whatever the arm does not execute of a command
(the simulator or a loaded controller running slower than real time, dropped or timed-out
commands, a regulator stop after a stall, the acceleration limit clipping a step, sag under
load) would be lost for good. So an execution reference p_ref, anchored at the measured pose
when the hand starts driving, advances by exactly the hand motion taken from the budget
(v*dt over the time each command ran, at most max_frame_interval like the regulator's and
driver's stale timeouts; plus the motion of burst frames and of frames that arrive while
joint_states are stale): p_ref is where the hand has put the arm, whatever the arm did. The
next step adds g (p_ref - p_k) (and the rotation error in manipulating), g = tracking_gain dt,
so the arm makes up every shortfall, whatever its cause:
    p_{k+1} = p_k + dp + g (p_ref - p_k),
except for the lag that the arm's braking would cover if the hand stopped now (the travel
b = v t_stop / 2 of a ramp down at a_max): that share is not made up, or an acceleration-limited
arm would catch up a lag and then overshoot when the hand stops. p_ref is taken as it was when
theta_k was measured (q_time; joint_states are tens of ms old on a
loaded machine, and that age is not a shortfall). Frames that arrive in a burst (held up, then
delivered at once: arrival gap < half their stamp gap) go into the reference directly instead of
being spread over one frame interval. On an ideal arm the reference equals the arm and the law
is exactly Algorithm 1/2. The reference stays within max_tracking_error (rotation:
max_tracking_rotation_error) of the measured pose: a leash, so an arm held back by a limit never
stores a jump (event 'tracking_limit'); what the workspace wall holds back is taken out of it.
With the hand at rest, errors below REST_ERROR are left alone.

Algorithm 3 (grasping): f_P and f_S map grab strength / grab speed to Robotiq registers.
"""

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from hand_teleop_common.vocabulary import ARM_MODES, MANIPULATING, REACHING
from hand_teleop_control import safety
from hand_teleop_control.arm_budget import DisplacementBudget
from hand_teleop_control.arm_prediction import POSITION, PREDICTION_RATE_FLOOR, PREDICTION_SPEED_FLOOR, HandPredictor  # noqa: F401 (re-exported)
from hand_teleop_control.arm_reference import ExecutionReference
from hand_teleop_control.arm_stream import CommandStream
from hand_teleop_control.arm_workspace import WorkspaceClamp
from hand_teleop_control.hand_mapping import MappedHand
from hand_teleop_gripper.robotiq_registers import fingers_together
from hand_teleop_kinematics import so3
from hand_teleop_kinematics import ur5_kinematics as kin

TWO_PI = 2.0 * math.pi
REST_ERROR = 0.0005  # m, with the hand at rest a smaller execution error is not corrected
REST_ROTATION_ERROR = 0.005  # rad, same for the orientation


# ----------------------------------------------------------------------------------------------
# Pure step functions
# ----------------------------------------------------------------------------------------------
def reaching_target(B_k: np.ndarray, dp: np.ndarray) -> np.ndarray:
    """Algorithm 1: B_{k+1} with p_{k+1} = p_k + dp (base_link, m) and the orientation kept."""
    B = np.array(B_k, dtype=float)
    B[:3, 3] += dp
    return B


def manipulating_target(B_k: np.ndarray, dp: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Algorithm 2: B_{k+1} with p_{k+1} = p_k + dp and E_{k+1} = T E_k (T in base_link)."""
    B = np.array(B_k, dtype=float)
    B[:3, 3] += dp
    B[:3, :3] = T @ B[:3, :3]  # product of rotations: orthonormal to round-off
    return B


def hand_rotation_change(H_k: np.ndarray, H_prev: np.ndarray) -> np.ndarray:
    """T = H_k H_{k-1}^-1 (base_link); H may be the paper's H or the proper rotation (same T)."""
    return H_k @ np.linalg.inv(H_prev)


def wrap_to_pi(a):
    """Angles (rad) wrapped to [-pi, pi)."""
    return (np.asarray(a, dtype=float) + math.pi) % (2.0 * math.pi) - math.pi


def joint_speed(q_next: Sequence[float], q_k: Sequence[float], dt: float) -> np.ndarray:
    """theta_dot = (theta_{k+1} - theta_k) / dt (rad/s), the difference wrapped to [-pi, pi)."""
    return wrap_to_pi(np.asarray(q_next, dtype=float) - np.asarray(q_k, dtype=float)) / dt


def _joint_speed_rows(q_next, q_k, dt):
    """joint_speed() on Python float lists, operation for operation (the control cycle's path:
    numpy's per-call overhead dominates on 6-vectors; Python's float % is numpy's remainder)."""
    return np.array([((a - b + math.pi) % TWO_PI - math.pi) / dt for a, b in zip(q_next, q_k)])


def f_P(grab: float, c2: float = 0.1, p_max: int = 255) -> int:
    """Algorithm 3 position map: 0 below c2, linear from 0 at c2 to p_max at a full fist (1.0)."""
    if not math.isfinite(grab) or grab < c2:
        return 0
    return int(round(min(1.0, (grab - c2) / (1.0 - c2)) * p_max))


def f_S(grab_speed: float, floor: int = 40, full_speed: float = 2.0) -> int:
    """Algorithm 3 speed map: floor at rest, linear to 255 at full_speed (grab units/s), clamped;
    the floor keeps the gripper moving when the hand closes slowly. Non-finite -> floor."""
    if not math.isfinite(grab_speed) or grab_speed <= 0.0:
        return int(floor)
    return int(round(min(255.0, floor + (255.0 - floor) * grab_speed / full_speed)))


def _beyond_braking(e: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The execution error e less the part of it, along the braking travel b, that braking
    covers: a lag along b is reduced by |b| (not below zero); being ahead, or off to the side,
    counts in full."""
    bx, by, bz = b.tolist()  # (Python floats: the same operations as numpy's, faster)
    nb = math.sqrt(bx * bx + by * by + bz * bz)  # = np.linalg.norm(b)
    if nb == 0.0:
        return e
    ux, uy, uz = bx / nb, by / nb, bz / nb
    ex, ey, ez = e.tolist()
    along = ex * ux + ey * uy + ez * uz
    if along <= 0.0:
        return e
    m = min(along, nb)
    return np.array([ex - m * ux, ey - m * uy, ez - m * uz])


# ----------------------------------------------------------------------------------------------
# Arm controller (Algorithms 1 and 2 with budgeted displacement and safety)
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ArmConfig:
    """Configuration of one arm controller. No defaults here: the shipped values are in the nodes'
    YAMLs (config/arm.yaml + reaching.yaml / manipulating.yaml); control_params.shipped_arm_config()
    builds this from them, for the nodes, tests and benches alike."""

    law: str  # REACHING or MANIPULATING
    dt: float  # s, control period (125 Hz)
    hand_timeout: float  # s, hand input older than this stops the arm
    joint_state_timeout: float  # s, joint_states older than this -> zero speed
    min_frame_interval: float  # s, lower bound of the frame interval used to spread dp
    max_frame_interval: float  # s, frames further apart are not differenced (re-anchor)
    max_hand_step: float  # m, larger palm jump between frames = tracking glitch
    tracking_gain: float  # 1/s, correction of the execution error per second
    max_tracking_error: float  # m, the execution reference stays this close to tool0
    max_tracking_rotation_error: float  # rad, same for the orientation
    limits: safety.Limits
    workspace: safety.WorkspaceBox
    tcp_offset: Tuple[float, float, float]  # m, tool0 frame, point kept in the box
    workspace_decel: float  # m/s^2, braking deceleration assumed towards a box wall
    prediction_time: float  # s, lead of the predicted hand pose (0 = no prediction)
    prediction_cutoff: float  # Hz, low-pass of the hand velocity used for the prediction
    c1: Optional[float] = None  # reaching only: grab strength that engages the clutch
    c1_release: Optional[float] = None  # reaching only: grab strength below which it releases
    max_hand_rotation_step: Optional[float] = None  # manipulating only: rad, larger hand rotation = glitch

    def __post_init__(self):
        if self.law not in ARM_MODES:
            raise ValueError(f'law must be one of {ARM_MODES}')
        if self.law == REACHING and not (
            self.c1 is not None and self.c1_release is not None and 0.0 <= self.c1_release <= self.c1 <= 1.0
        ):
            raise ValueError('need 0 <= c1_release <= c1 <= 1')
        if self.law == MANIPULATING and not (self.max_hand_rotation_step or 0.0) > 0.0:
            raise ValueError('need max_hand_rotation_step > 0')
        if self.min_frame_interval > self.max_frame_interval:
            raise ValueError('min_frame_interval > max_frame_interval')
        if not 0.0 <= self.tracking_gain * self.dt <= 1.0:
            raise ValueError('need 0 <= tracking_gain * dt <= 1')
        if not (self.max_tracking_error > 0.0 and self.max_tracking_rotation_error > 0.0):
            raise ValueError('max_tracking_error and max_tracking_rotation_error must be > 0')
        if not (0.0 <= self.prediction_time <= 0.1 and self.prediction_cutoff > 0.0):
            raise ValueError('need 0 <= prediction_time <= 0.1 and prediction_cutoff > 0')


@dataclass
class ArmCommand:
    """One joint-speed command (JOINT_NAMES order)."""

    velocities: np.ndarray  # rad/s
    positions: np.ndarray  # rad, theta_{k+1} (the target; theta_k when not moving)
    acceleration: float  # rad/s^2, for the speedj acceleration field
    events: List[str]  # what limited or stopped this command
    hand_arrival: Optional[float]  # monotonic s at which the newest hand frame used arrived
    new_frame: bool  # True if this cycle consumed a newly arrived hand frame


class ArmController:
    """State machine of one arm node. Call hand_frame() per hand message, step() per cycle.

    Composes the displacement budget (arm_budget), the execution reference (arm_reference), the
    prediction lead (arm_prediction), the workspace clamp (arm_workspace) and the command stream
    the limits start from (arm_stream). All times are monotonic seconds from the caller's clock.
    """

    def __init__(self, cfg: ArmConfig):
        self.cfg = cfg
        self.active = False  # this node is the one commanding the arm
        self.stopping = False  # mode left for 'no arm mode': ramping down, then silent
        self.qd_prev = np.zeros(6)
        self.t_prev: Optional[float] = None
        self.engaged = False
        self.present = False
        self.last_frame_arrival: Optional[float] = None
        self.last_reject = ''
        self.counters: Dict[str, int] = {}
        self._manipulating = cfg.law == MANIPULATING
        self._prev: Optional[MappedHand] = None
        self._prev_arrival = 0.0
        self._new_frame = False
        self._gain = cfg.tracking_gain * cfg.dt
        self._a_max = [float(a) for a in cfg.limits.a_max]
        self._a_max_top = float(max(cfg.limits.a_max))
        self.predictor = HandPredictor(cfg.prediction_time, cfg.prediction_cutoff, self._manipulating)
        self.budget = DisplacementBudget(
            cfg.dt,
            cfg.max_frame_interval,
            cfg.max_tracking_error,
            cfg.max_tracking_rotation_error,
            self.predictor.drop_lead,
        )
        self.reference = ExecutionReference(
            cfg.max_tracking_error, cfg.max_tracking_rotation_error, self.predictor.drop_lead
        )
        self.workspace = WorkspaceClamp(cfg.workspace, cfg.tcp_offset, cfg.workspace_decel, cfg.dt)
        self.stream = CommandStream(cfg.dt, cfg.max_frame_interval, self._a_max_top)

    @property
    def tracking_error(self) -> Optional[np.ndarray]:
        """m, base_link: execution reference minus tool0 at the last step (None: no reference)."""
        return self.reference.error if self.reference.anchored else None

    def _count(self, ev):
        self.counters[ev] = self.counters.get(ev, 0) + 1

    def _drop_motion(self):
        self._prev = None
        self.budget.clear()
        self.predictor.reset()
        self.reference.clear()

    def _consume(self, now):
        """Take what the last command executed out of the budget: it is where the hand put the
        arm, executed or not, so it goes into the reference."""
        b, ref = self.budget, self.reference
        b.consume(now)
        if ref.anchored:
            ref.advance(b.taken_p)
            if ref.R is not None and b.cmd_w.any():
                ref.rotate(b.taken_r)

    # -- inputs --------------------------------------------------------------------------------
    def hand_frame(self, hand: Optional[MappedHand], arrival: float, reject: str = ''):
        """A new hand frame arrived at `arrival`; hand is None if not present or rejected (reason)."""
        self._consume(arrival)
        self.last_frame_arrival = arrival
        self._new_frame = True
        if hand is None:
            self.present = False
            self.engaged = False
            self.last_reject = reject
            if reject and reject != 'hand not present':
                self._count('invalid_hand')
            self._drop_motion()
            return
        self.present = True
        self.last_reject = ''
        engaged = self._clutch(hand.grab_strength)
        if engaged and not self.engaged:
            self._count('clutch_engaged')
        self.engaged = engaged
        if not (engaged and self.active and not self.stopping):
            self._drop_motion()
            return
        prev, self._prev = self._prev, hand
        prev_arrival, self._prev_arrival = self._prev_arrival, arrival
        if prev is not None:  # else (re-)anchor: no displacement yet
            self._frame_motion(hand, prev, arrival, prev_arrival)

    def _clutch(self, grab: float) -> bool:
        """Algorithm 1's clutch with hysteresis (reaching); manipulating is always engaged."""
        if self._manipulating:
            return True
        return grab >= (self.cfg.c1_release if self.engaged else self.cfg.c1)

    def _frame_motion(self, hand: MappedHand, prev: MappedHand, arrival: float, prev_arrival: float):
        """The hand motion since the previous frame into the budget (or the reference, in a burst)."""
        cfg = self.cfg
        ds = hand.stamp - prev.stamp
        stamped = prev.stamp > 0.0 and 0.0 < ds <= cfg.max_frame_interval
        interval = ds if stamped else arrival - prev_arrival
        if interval > cfg.max_frame_interval:
            self._drop_motion()
            self._prev = hand
            self._count('frame_gap')
            return
        interval = max(interval, cfg.min_frame_interval)
        self.budget.interval = interval
        dp = hand.position - prev.position
        rv = so3.log(hand.rotation @ prev.rotation.T) if self._manipulating else np.zeros(3)
        if math.sqrt(dp.dot(dp)) > cfg.max_hand_step or (
            self._manipulating and math.sqrt(rv.dot(rv)) > cfg.max_hand_rotation_step
        ):
            self._drop_motion()
            self._prev = hand
            self._count('hand_jump')
            return
        if cfg.prediction_time > 0.0:
            dp, rv = self.predictor.predict(dp, rv, interval)
        b, ref = self.budget, self.reference
        if stamped and ref.anchored and arrival - prev_arrival < 0.5 * ds:
            # Part of a burst (frames held up, then delivered at once): the arm is already late
            # by this motion; it goes into the reference, which the arm makes up smoothly, instead
            # of being spread over one frame interval (tens of times the hand speed).
            # (with what is pending: also pays back a run-ahead while this frame was late)
            ref.advance(b.pending_p)
            ref.advance(dp)
            b.pending_p[:] = 0.0
            b.v[:] = 0.0
            if self._manipulating:
                ref.rotate(b.pending_r + rv)
                b.pending_r[:] = 0.0
                b.w[:] = 0.0
            return
        b.add(dp, rv, interval, self._manipulating)

    def observe_command(self, velocities, t: float, acceleration: float):
        """A command of the stream the arm receives (/joint_speed, this node's own included) at
        its command time t (caller's clock) with its speedj acceleration [rad/s^2]. All-zero
        speeds sent with an acceleration above a_max are a stop (controller-side braking)."""
        self.stream.observe(velocities, t, acceleration)

    # -- stops -----------------------------------------------------------------------------------
    def hard_stop(self, now: float) -> ArmCommand:
        """Zero joint speed at once (the node's hand input is older than hand_stop_timeout while the
        arm is still commanded to move): the node sends it with its stop_acceleration, so the
        controller brakes; the next frames re-anchor and the arm starts again from rest."""
        self._drop_motion()
        return self._command(np.zeros(6), np.zeros(6), ['hand_stop'], now)

    def emergency_stop(self, now: float) -> ArmCommand:
        """Ramp to rest within the acceleration limit from the previous command (used by a node
        after an unexpected internal error; called every cycle while the error lasts)."""
        self._drop_motion()
        step = self.cfg.dt if self.t_prev is None else min(max(now - self.t_prev, 1e-6), self.cfg.dt)
        qd = safety.decelerate_to_rest(self.qd_prev, self.cfg.limits.a_max, step)
        return self._command(qd, np.zeros(6), ['internal_error'], now)

    def _ramp_down(self, positions, events, now, elapsed) -> ArmCommand:
        """Decelerate to rest within the acceleration limit (ending a mode-off ramp at rest)."""
        qd = safety.decelerate_to_rest(self.qd_prev, self.cfg.limits.a_max, elapsed)
        if self.stopping and not qd.any():
            self.stopping = False
        return self._command(qd, positions, events, now)

    # -- cycle ---------------------------------------------------------------------------------
    def step(
        self,
        now: float,
        mode: str,
        q: Optional[Sequence[float]],
        q_time: Optional[float],
        qd_measured: Optional[Sequence[float]] = None,
    ) -> Optional[ArmCommand]:
        """One control cycle. Returns the command to publish, or None to publish nothing.

        mode: the current /system_mode string. Own mode -> command; the other arm mode -> silent at
        once (that node takes over, starting from the measured speed); anything else -> ramp down
        to rest, then silent.
        """
        if not self._follow_mode(mode):
            return None
        self.qd_prev, elapsed = self.stream.limiter_start(now, self.t_prev, self.qd_prev, qd_measured)
        self._consume(now)
        cfg = self.cfg
        if not (
            q is not None
            and q_time is not None
            and now - q_time <= cfg.joint_state_timeout
            and len(q) == 6
            and math.isfinite(sum(q))
        ):
            self._keep_motion_in_reference()
            return self._ramp_down(q if q is not None else np.zeros(6), ['stale_joint_states'], now, elapsed)
        q = np.asarray(q, dtype=float)
        reason = self._reason_not_to_move(now)
        if reason:
            if reason == 'stale_hand':
                # Late frames (a loaded machine, rosbridge bursts): stop taking up the budget but keep
                # it, the last frame and the reference, so a late frame continues the motion; a frame
                # after a real gap (> max_frame_interval by its stamp) re-anchors in hand_frame().
                self.budget.hold()
            else:
                self._drop_motion()
            return self._ramp_down(q, [reason], now, elapsed)
        return self._move(now, q, q_time, elapsed)

    def _follow_mode(self, mode: str) -> bool:
        """Mode switching; False: publish nothing this cycle."""
        if mode != self.cfg.law:
            if self.active and mode not in ARM_MODES and self.qd_prev.any():
                self.stopping = True
            self.active = False
            self._drop_motion()
            return self.stopping
        if not self.active:
            # Activation (hand-over): continue from the stream's last command (or the measured speed).
            self.active, self.stopping = True, False
            self.t_prev = None
            self._drop_motion()
        return True

    def _keep_motion_in_reference(self):
        """Stale joint_states: keep the hand motion; it goes into the reference, which the arm
        catches up with (smoothly, at tracking_gain, within the leash) when joint_states resume."""
        b, ref = self.budget, self.reference
        b.stop_commanding()
        if ref.anchored:
            ref.advance(b.pending_p)
            if b.pending_r.any():
                ref.rotate(b.pending_r)
            b.pending_p[:] = 0.0
            b.pending_r[:] = 0.0

    def _reason_not_to_move(self, now) -> str:
        if self.stopping:
            return 'mode_off'
        if self.last_frame_arrival is None or now - self.last_frame_arrival > self.cfg.hand_timeout:
            return 'stale_hand'
        if not self.present:
            return 'invalid_hand' if self.last_reject and self.last_reject != 'hand not present' else 'hand_lost'
        if not self.engaged:
            return 'clutch_open'
        return ''

    def _move(self, now, q, q_time, elapsed) -> ArmCommand:
        """Algorithm 1/2 with the budgeted step, the reference correction and the limits."""
        cfg, b = self.cfg, self.budget
        frame_due = self.last_frame_arrival + b.interval
        dp = b.step_amount(now, frame_due, b.pending_p, b.v)
        dr = b.step_amount(now, frame_due, b.pending_r, b.w) if self._manipulating else np.zeros(3)
        b.cmd_v = dp / cfg.dt
        b.cmd_w = dr / cfg.dt
        B = kin.forward(q)
        e_p, e_r = self.reference.update(B, now, q_time)
        events = list(self.reference.events)
        if not self._manipulating:
            e_r = np.zeros(3)  # Algorithm 1 keeps E_k
        # A lag the arm's braking would recover is not a shortfall yet: if the hand stopped now,
        # the arm (ramping down within a_max, all joints together) would still travel
        # b = v t_stop / 2. Making up that share of the lag would make an acceleration-limited
        # arm overshoot the hand target when the hand stops, so it is left to the braking.
        b_p, b_r = self._braking_travel(q)
        corr_p = self._gain * _beyond_braking(e_p, b_p)
        corr_r = self._gain * _beyond_braking(e_r, b_r) if self._manipulating else np.zeros(3)
        if (
            float(dp @ dp) < 1e-18
            and float(dr @ dr) < 1e-18
            and float(e_p @ e_p) < REST_ERROR**2
            and float(e_r @ e_r) < REST_ROTATION_ERROR**2
        ):
            # Nothing to follow this cycle: come to rest along the path (no IK round-off noise).
            return self._ramp_down(q, events, now, elapsed)
        if self._manipulating:
            B_next = manipulating_target(B, dp + corr_p, so3.exp(dr + corr_r))
        else:
            B_next = reaching_target(B, dp + corr_p)
        held_back = self.workspace.clamp(B, B_next)
        if held_back is not None:
            events.append('workspace')  # what the wall holds back is dropped, not stored
            self.reference.shift(held_back)
            self.predictor.drop_lead(held_back, POSITION)
        ik = kin.inverse_nearest(B_next, q, (cfg.limits.q_min, cfg.limits.q_max))
        if ik.q is None:
            events.append('ik_' + ik.status)
            self._drop_motion()
            return self._ramp_down(q, events, now, elapsed)
        return self._command(*self._limit(ik.q, q, elapsed, events), now)

    def _limit(self, q_next, q, elapsed, events):
        """(joint speed, target, events) of the IK step within the safety limits. A limited cycle
        loses no hand displacement: the reference holds it."""
        cfg = self.cfg
        qd_des = _joint_speed_rows(q_next.tolist(), q.tolist(), cfg.dt)  # = joint_speed(q_next, q, dt)
        w_now, w_next = kin.manipulability(q), kin.manipulability(q_next)
        # Slow down only when approaching a singularity, so the arm can always back out of one.
        qd, rep = safety.limit_joint_speed(
            qd_des, q, self.qd_prev, cfg.limits, elapsed, w_next if w_next < w_now else None
        )
        if rep.singularity < 1.0:
            events.append('singularity')
        if rep.margin < 1.0 - 1e-9:
            events.append('joint_limit')
        if rep.velocity < 1.0:
            events.append('velocity_limit')
        if rep.rejected:
            events.append('rejected')
        return qd, q_next, events

    def _braking_travel(self, q):
        """(m, rad) base_link translation and rotation of tool0 while the last command ramps
        down to rest at the acceleration limit (decelerate_to_rest): twist(qd_prev) t_stop / 2."""
        qd = self.qd_prev
        speeds = qd.tolist()
        if not any(speeds):
            return np.zeros(3), np.zeros(3)
        t_stop = max([abs(v) / a for v, a in zip(speeds, self._a_max)])
        tw = kin.jacobian(q) @ qd * (0.5 * t_stop)
        return tw[:3], tw[3:]

    def _command(self, qd, positions, events, now):
        self.qd_prev = np.asarray(qd, dtype=float)
        self.t_prev = now
        new, self._new_frame = self._new_frame, False
        for e in events:
            self._count(e)
        return ArmCommand(
            self.qd_prev.copy(),
            np.asarray(positions, dtype=float),
            self._a_max_top,
            events,
            self.last_frame_arrival,
            new,
        )


# ----------------------------------------------------------------------------------------------
# Grasping (Algorithm 3)
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class GraspConfig:
    c2: float = 0.1  # grab strength below which the gripper opens fully
    position_max: int = 255  # rPRx at a full fist
    speed_floor: int = 40  # rSPx at zero grab speed
    speed_full: float = 2.0  # 1/s, grab speed (grab units per second) that gives rSPx 255
    force: int = 100  # rFRx
    mode: int = 0  # rMOD: 0 basic, 1 pinch, 2 wide, 3 scissor
    min_frame_interval: float = 0.004  # s, lower bound of the interval for the grab speed
    max_frame_interval: float = 0.1  # s, older previous frames give grab speed 0


class GraspController:
    """Algorithm 3: grab strength -> rPRA=rPRB=rPRC, grab speed -> rSPA=rSPB=rSPC.

    grab_speed = |grab_k - grab_{k-1}| / frame interval (1/s; the paper used the per-loop
    difference, which depends on the frame rate). A lost hand gives no command: the gripper
    keeps its position (never drops the object because tracking dropped out).
    """

    def __init__(self, cfg: GraspConfig = GraspConfig()):
        self.cfg = cfg
        self._prev: Optional[Tuple[float, float]] = None  # (grab, time)

    def reset(self):
        self._prev = None

    def registers(self, grab: float, t: float) -> Optional[Dict[str, int]]:
        """Register values for a present hand's grab strength at time t (s); None if invalid."""
        if not math.isfinite(grab) or not math.isfinite(t):
            return None
        grab = min(1.0, max(0.0, grab))
        speed = 0.0
        if self._prev is not None:
            g0, t0 = self._prev
            dt = t - t0
            if 0.0 < dt <= self.cfg.max_frame_interval:
                speed = abs(grab - g0) / max(dt, self.cfg.min_frame_interval)
            elif dt <= 0.0:
                return None  # duplicate / reordered frame
        self._prev = (grab, t)
        c = self.cfg
        pos = f_P(grab, c.c2, c.position_max)
        spd = f_S(speed, c.speed_floor, c.speed_full)
        return fingers_together(c.mode, pos, spd, c.force)


__all__ = [
    'REACHING',
    'MANIPULATING',
    'ARM_MODES',
    'reaching_target',
    'manipulating_target',
    'hand_rotation_change',
    'joint_speed',
    'wrap_to_pi',
    'f_P',
    'f_S',
    'ArmConfig',
    'ArmCommand',
    'ArmController',
    'GraspConfig',
    'GraspController',
]

"""Verdicts of the system tests from the simulator's ground truth (pure: numpy only, no ROS).

Inputs are time series recorded from /sim/* (times in s on the simulator's stamps, simulated time
from /sim/time, positions in base_link [m], joint speeds [rad/s] in the order shoulder_pan ..
wrist_3). Each function returns plain numbers/dicts so a failing test can print what it saw.
"""

import numpy as np

from hand_teleop_kinematics import so3
from hand_teleop_sessions import run_analysis

# 3F gripper points in tool0 [m]: palm box corners (0.12 x 0.11 x 0.09 m box centred 0.045 m along
# tool0 z, src/hand_teleop_description/urdf) and the finger-tip TCP 0.1525 m along tool0 z.
GRIPPER_POINTS_TOOL0 = np.array(
    [[sx * 0.06, sy * 0.055, 0.045 + sz * 0.045] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    + [[0.0, 0.0, 0.1525]]
)


def longest_true_run(t, mask):
    """Longest time span [s] over which mask stays true (from first to last sample of a run)."""
    t = np.asarray(t, dtype=float)
    mask = np.asarray(mask, dtype=bool)
    best, start = 0.0, None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        if start is not None and (not m or i == len(mask) - 1):
            end = i if m else i - 1
            best = max(best, float(t[end] - t[start]))
            start = None
    return best


def pick_and_place(t, canister_xyz, target_xyz, lift_height=0.05, lift_hold=2.0, place_tol=0.03, settle=1.0):
    """Judge the pick-and-place on the canister's ground-truth centre.

    lifted: the centre stays >= lift_height above its initial height for >= lift_hold s;
    placed: after that lift, the canister ends (mean over the last `settle` s) standing on the
    table (height back within 1.5 cm of the initial one) with its centre within place_tol
    (x-y distance) of the target. Returns a dict with the numbers and 'ok'."""
    t = np.asarray(t, dtype=float)
    p = np.asarray(canister_xyz, dtype=float)
    if len(t) < 10:
        return {'ok': False, 'reason': 'only %d canister samples' % len(t)}
    z0 = float(np.median(p[:5, 2]))
    rise = p[:, 2] - z0
    lifted = rise >= lift_height
    hold = longest_true_run(t, lifted)
    tail = t >= t[-1] - settle
    final = p[tail].mean(axis=0)
    dist_xy = float(np.hypot(final[0] - target_xyz[0], final[1] - target_xyz[1]))
    standing = abs(final[2] - z0) < 0.015
    last_lift = float(t[lifted][-1]) if np.any(lifted) else None
    out = {
        'z0': z0,
        'max_rise': float(rise.max()),
        'hold': hold,
        'final_xyz': final.tolist(),
        'place_distance': dist_xy,
        'standing': bool(standing),
        'last_lift_t': last_lift,
    }
    out['lifted_ok'] = hold >= lift_hold
    out['placed_ok'] = bool(out['lifted_ok'] and standing and dist_xy <= place_tol)
    out['ok'] = out['placed_ok']
    return out


def time_to_rest(t, qd, t_ref, threshold=0.01, hold=0.3):
    """First time after t_ref from which every joint speed stays below threshold [rad/s] for at
    least `hold` s (all later samples in that window). Returns (delay [s] from t_ref, or None if
    it never happens in the record, speed at t_ref [rad/s, max over joints])."""
    t = np.asarray(t, dtype=float)
    v = np.max(np.abs(np.asarray(qd, dtype=float)), axis=1)
    before = np.nonzero(t <= t_ref)[0]
    v_ref = float(v[before[-1]]) if len(before) else float('nan')
    idx = np.nonzero(t > t_ref)[0]
    for k, i in enumerate(idx):
        if v[i] >= threshold:
            continue
        window = (t >= t[i]) & (t <= t[i] + hold)
        if t[-1] < t[i] + hold:
            return None, v_ref
        if np.all(v[window] < threshold):
            return float(t[i] - t_ref), v_ref
    return None, v_ref


simulated_times = run_analysis.simulated_times


def physics_time(t, t_ref, sim_stamp, sim_time, period):
    """(simulated time of each truth sample stamped t, simulated time of the wall time t_ref) [s]
    (see simulated_times). t_ref (a fault) maps to the simulated time of the last sample stamped
    at or before it plus the wall time since that sample, at most one truth period (the stop tests
    inject the fault while the newest sample is at most one period old; the next sample is one
    period of simulated time later)."""
    t = np.asarray(t, dtype=float)
    tp = simulated_times(t, sim_stamp, sim_time, period)
    before = np.nonzero(t <= t_ref)[0]
    if not len(before):
        return tp, float(tp[0] - (t[0] - t_ref)) if len(t) else float(t_ref)
    i = before[-1]
    return tp, float(tp[i] + min(t_ref - t[i], period))


def finite_difference_acceleration(t, qd, min_dt=0.006):
    """Joint accelerations [rad/s^2] from speeds sampled at times t, differenced over spans of at
    least min_dt s (closer samples are merged so timestamp jitter does not blow up the result).
    Returns (t_mid, qdd) arrays."""
    return run_analysis.difference_over(t, qd, min_dt)


def speed_violations(t, qd, qd_max, tol=0.05):
    """Samples where some |qd_j| > qd_max_j * (1 + tol). Returns a list of (t, joint, |qd|)."""
    qd = np.abs(np.asarray(qd, dtype=float))
    lim = np.asarray(qd_max, dtype=float) * (1.0 + tol)
    bad = np.argwhere(qd > lim)
    return [(float(t[i]), int(j), float(qd[i, j])) for i, j in bad]


def acceleration_violations(t, qd, a_max, tol=0.25, min_dt=0.016, exclude=(), t_sim=None):
    """Accelerations above a_max_j * (1 + tol) [rad/s^2], ignoring times inside the (start, end)
    windows of `exclude` (commanded emergency stops). Speeds are differenced over >= min_dt
    (default 16 ms = two control periods) of t_sim, the samples' simulated time (simulated_times;
    default: the stamps t). On the stamps a slow simulator stretches the time between samples and
    a catch-up burst bunches them. A real jump (a step in speed) still shows as step / min_dt.
    Times (exclude, returned) are stamps. Returns (violations [(t, joint, |qdd|)], peak |qdd| per
    joint outside the excluded windows)."""
    t = np.asarray(t, dtype=float)
    ts = t if t_sim is None else np.asarray(t_sim, dtype=float)
    tm, qdd = finite_difference_acceleration(ts, qd, min_dt)
    if len(tm) == 0:
        return [], [0.0] * len(a_max)
    if t_sim is not None:
        tm = np.interp(tm, ts, t)
    keep = np.ones(len(tm), dtype=bool)
    for a, b in exclude:
        keep &= ~((tm >= a) & (tm <= b))
    qdd = np.abs(qdd[keep])
    tm = tm[keep]
    if len(tm) == 0:
        return [], [0.0] * len(a_max)
    lim = np.asarray(a_max, dtype=float) * (1.0 + tol)
    bad = np.argwhere(qdd > lim)
    return ([(float(tm[i]), int(j), float(qdd[i, j])) for i, j in bad], [float(x) for x in qdd.max(axis=0)])


def lowest_gripper_z(tcp_xyz, tcp_quat, points=GRIPPER_POINTS_TOOL0):
    """Per sample, the lowest base_link z [m] of the gripper points (tool0 pose series)."""
    out = np.empty(len(tcp_xyz))
    for k, (p, q) in enumerate(zip(tcp_xyz, tcp_quat)):
        out[k] = float(np.min((so3.matrix_from_quaternion(q) @ points.T)[2] + p[2]))
    return out


def max_step(t, x, window=None):
    """Largest change of a vector series between consecutive samples (norm), optionally only
    for samples with window[0] <= t <= window[1]. Returns (max step, time)."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if len(t) < 2:
        return 0.0, None
    d = np.linalg.norm(np.diff(x, axis=0), axis=1)
    tm = t[1:]
    if window is not None:
        sel = (tm >= window[0]) & (tm <= window[1])
        d, tm = d[sel], tm[sel]
    if len(d) == 0:
        return 0.0, None
    i = int(np.argmax(d))
    return float(d[i]), float(tm[i])


__all__ = [
    'GRIPPER_POINTS_TOOL0',
    'longest_true_run',
    'pick_and_place',
    'time_to_rest',
    'simulated_times',
    'physics_time',
    'finite_difference_acceleration',
    'speed_violations',
    'acceleration_violations',
    'lowest_gripper_z',
    'max_step',
]

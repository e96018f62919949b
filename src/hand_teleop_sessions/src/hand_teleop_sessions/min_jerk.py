"""Minimum-jerk motion profile 10s^3 - 15s^4 + 6s^5 of the planned hand strokes (s = t / T)."""


def min_jerk(s):
    s = min(1.0, max(0.0, s))
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def min_jerk_rate(s):
    if s <= 0.0 or s >= 1.0:
        return 0.0
    return 30.0 * s * s * (1.0 - s) * (1.0 - s)


def mj_duration(dist, peak_speed, minimum=0.3):
    """Minimum-jerk duration for a peak speed (peak = 1.875 dist / T)."""
    return max(minimum, 1.875 * dist / max(peak_speed, 1e-6))

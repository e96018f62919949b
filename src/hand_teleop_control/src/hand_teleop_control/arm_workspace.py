"""Workspace clamp of the arm target: the TCP point stays in the box, braking towards its walls."""

import math
from typing import Optional, Sequence

import numpy as np

from hand_teleop_control import safety


class WorkspaceClamp:
    """Keeps the TCP point (tcp_offset in tool0) of each target pose inside a WorkspaceBox."""

    def __init__(self, box: safety.WorkspaceBox, tcp_offset: Sequence[float], decel: float, dt: float):
        self.tcp = tuple(float(v) for v in tcp_offset)
        self.lo = box.lower.tolist()
        self.hi = box.upper.tolist()
        self.brake = math.sqrt(2.0 * decel) * dt  # step cap towards a wall is brake * sqrt(d)

    def clamp(self, B: np.ndarray, B_next: np.ndarray) -> Optional[np.ndarray]:
        """Keep the TCP point of B_next in the box (modifies B_next). Towards a wall the step is
        also capped at the braking speed sqrt(2 a d) (a = workspace_decel) so the arm can stop at
        the wall under its acceleration limit; an axis already outside may only move inwards.
        Returns the shift applied to B_next's position [m, base_link], None if none."""
        ox, oy, oz = self.tcp
        cur = [r[0] * ox + r[1] * oy + r[2] * oz + r[3] for r in B[:3].tolist()]
        nxt = [r[0] * ox + r[1] * oy + r[2] * oz + r[3] for r in B_next[:3].tolist()]
        lo, hi = self.lo, self.hi
        fixed = list(nxt)
        hit = False
        for i in range(3):
            step = nxt[i] - cur[i]
            if cur[i] < lo[i] or cur[i] > hi[i]:  # outside: never further out
                if (cur[i] < lo[i] and step < 0.0) or (cur[i] > hi[i] and step > 0.0):
                    fixed[i] = cur[i]
                    hit = True
                continue
            d = (hi[i] - cur[i]) if step > 0.0 else (cur[i] - lo[i])
            allowed = min(d, self.brake * math.sqrt(d))
            if abs(step) > allowed:
                fixed[i] = cur[i] + math.copysign(allowed, step)
                hit = True
        if not hit:
            return None
        shift = np.subtract(fixed, nxt)
        B_next[:3, 3] += shift
        return shift

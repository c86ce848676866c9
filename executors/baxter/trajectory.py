"""Minimum-jerk joint trajectories through via points, timed to respect velocity limits.

Each segment between via points is the quintic q(s) = qa + Δ(10s³ − 15s⁴ + 6s⁵), s = t/T,
which starts and ends at rest (zero velocity and acceleration) and minimises jerk. Its peak
speed is 1.875·|Δ|/T, so T = 1.875·max_j |Δ_j| / (speed · vmax_j) keeps every joint under
``speed`` times its limit. Minimum-jerk rather than DMPs: there are no demonstrations to learn
a DMP's forcing term from in a plan of symbolic commands, and the closed form gives exact,
checkable velocity bounds.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PEAK = 1.875  # max of d/ds (10s³ − 15s⁴ + 6s⁵)


@dataclass(frozen=True, eq=False)
class Trajectory:
    t: np.ndarray        # (K,) seconds from the start
    q: np.ndarray        # (K,7)
    qd: np.ndarray       # (K,7)
    via_index: tuple[int, ...]  # sample index at which each via point is reached

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0


def min_jerk(vias: np.ndarray, vmax: np.ndarray, *, speed: float = 0.5, dt: float = 0.02,
             min_segment: float = 0.25) -> Trajectory:
    """A trajectory from vias[0] through every later via point, stopping at each."""
    vias = np.asarray(vias, dtype=float)
    ts, qs, qds, idx = [np.zeros(1)], [vias[:1]], [np.zeros((1, vias.shape[1]))], [0]
    t0 = 0.0
    for a, b in zip(vias[:-1], vias[1:]):
        delta = b - a
        T = max(min_segment, float(np.max(PEAK * np.abs(delta) / (speed * vmax))))
        n = max(2, int(np.ceil(T / dt)))
        s = np.arange(1, n + 1) / n
        shape = 10 * s**3 - 15 * s**4 + 6 * s**5
        dshape = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
        ts.append(t0 + s * T)
        qs.append(a + shape[:, None] * delta)
        qds.append(dshape[:, None] * delta)
        t0 += T
        idx.append(idx[-1] + n)
    return Trajectory(np.concatenate(ts), np.concatenate(qs), np.concatenate(qds), tuple(idx))

"""
The swing foot's path: a quintic in x, y and yaw, and the lift profile.

The quintic goes from any position, velocity and acceleration to a rest at the target, so a
swing re-planned mid-air (a new plan moved its footstep) continues without a jump in
position, velocity or acceleration.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class Quintic:
    """
    x(t) from (x0, v0, a0) at t0 to (x1, 0, 0) at t1, per component; held outside.

    :param t0: start time [s].
    :param t1: end time [s].
    :param x0: start position.
    :param v0: start velocity.
    :param a0: start acceleration.
    :param x1: end position.
    """

    def __init__(self, t0: float, t1: float, x0: FloatArray, v0: FloatArray, a0: FloatArray,
                 x1: FloatArray) -> None:
        self.t0, self.duration = t0, max(t1 - t0, 1e-9)
        d = self.duration
        h = x1 - x0
        self.c = (x0, v0, a0 / 2.0,
                  (20.0 * h - (12.0 * v0 + 3.0 * a0 * d) * d) / (2.0 * d ** 3),
                  (-30.0 * h + (16.0 * v0 + 3.0 * a0 * d) * d) / (2.0 * d ** 4),
                  (12.0 * h - (6.0 * v0 + a0 * d) * d) / (2.0 * d ** 5))

    def evaluate(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """
        Return position, velocity and acceleration at t.

        :param t: time [s].
        :return: three arrays shaped like x0.
        """
        s = min(max(t - self.t0, 0.0), self.duration)
        c0, c1, c2, c3, c4, c5 = self.c
        x = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
        v = c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))
        a = 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))
        return x, v, a


def lift_height(phase: float, apex: float) -> float:
    """
    Return the sole's height at a phase of the swing: 0 with zero slope at both ends.

    :param phase: share of the swing elapsed, in [0, 1] [-].
    :param apex: height at mid-swing [m].
    :return: ``64 apex phase^3 (1 - phase)^3`` [m].
    """
    return apex * 64.0 * phase ** 3 * (1.0 - phase) ** 3

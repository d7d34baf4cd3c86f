"""
The swing foot's path in x, y and yaw, and the lift profile.

The horizontal path keeps the foot's peak speed low, which is what a position servo with
a 5 rad/s limit can follow: its velocity rises along a half cosine over ``ramp`` of the
swing, stays constant, and falls the same way (a jerk-limited trapezoid: 1.43 times the
mean speed at the peak for ``ramp = 0.3``, where a quintic reaches 1.875). When a new plan
moves the footstep mid-air, the change is added through a quintic ramp from that instant
to touchdown (zero velocity and acceleration at both ends), so the foot continues without
a jump in position, velocity or acceleration.
"""

from __future__ import annotations

import math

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


def trapezoid_share(phase: float, ramp: float) -> float:
    """
    Return the share of the way covered at a phase of a jerk-limited trapezoidal motion.

    :param phase: share of the time elapsed, clipped to [0, 1] [-].
    :param ramp: share of the time spent accelerating (and decelerating), in (0, 0.5].
    :return: the share of the distance, 0 to 1 with zero velocity and acceleration at
        both ends.
    """
    phase = min(max(phase, 0.0), 1.0)
    if phase > 0.5:
        return 1.0 - trapezoid_share(1.0 - phase, ramp)
    peak = 1.0 / (1.0 - ramp)
    if phase < ramp:
        return peak / 2.0 * (phase - ramp / math.pi * math.sin(math.pi * phase / ramp))
    return peak * (ramp / 2.0 + phase - ramp)


class SwingPath:
    """
    The swing foot's [x, y, yaw] from lift-off to touchdown, retargetable mid-air.

    :param lift_off: [s].
    :param touchdown: [s].
    :param start: where the foot lifts off.
    :param goal: where it lands.
    :param ramp: acceleration share of the trapezoid, in (0, 0.5] [-].
    """

    def __init__(self, lift_off: float, touchdown: float, start: FloatArray, goal: FloatArray,
                 ramp: float = 0.3) -> None:
        self.lift_off, self.touchdown = lift_off, touchdown
        self.start, self.goal = start, goal
        self.ramp = ramp
        self._first_goal = goal
        self._corrections: list[Quintic] = []

    def retarget(self, now: float, goal: FloatArray) -> None:
        """
        Move the landing point from time ``now`` on, smoothly.

        :param now: time of the change [s].
        :param goal: the new landing point.
        """
        change = goal - self.goal
        zero = np.zeros_like(change)
        if now < self.touchdown and np.any(change != 0.0):
            self._corrections.append(Quintic(now, self.touchdown, zero, zero, zero, change))
        elif now >= self.touchdown:
            self._first_goal = self._first_goal + change
        self.goal = goal

    def evaluate(self, t: float) -> FloatArray:
        """
        Return the foot's [x, y, yaw] at t.

        :param t: time [s].
        :return: the pose.
        """
        phase = (t - self.lift_off) / max(self.touchdown - self.lift_off, 1e-9)
        x = self.start + (self._first_goal - self.start) * trapezoid_share(phase, self.ramp)
        for correction in self._corrections:
            x = x + correction.evaluate(t)[0]
        return np.asarray(x, dtype=np.float64)


def lift_height(phase: float, apex: float) -> float:
    """
    Return the sole's height at a phase of the swing: 0 with zero slope at both ends.

    :param phase: share of the swing elapsed, in [0, 1] [-].
    :param apex: height at mid-swing [m].
    :return: ``64 apex phase^3 (1 - phase)^3`` [m].
    """
    return apex * 64.0 * phase ** 3 * (1.0 - phase) ** 3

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


def quintic_share(phase: float) -> float:
    """
    Return the share of a rest-to-rest quintic move covered at a phase of it.

    :param phase: share of the time elapsed, clipped to [0, 1] [-].
    :return: ``10 s^3 - 15 s^4 + 6 s^5``: zero velocity and acceleration at both ends.
    """
    s = min(max(phase, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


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
        # Plain floats: evaluated at servo rate, where numpy's per-call cost dominates.
        self._start = start.tolist()
        self._travel = (goal - start).tolist()
        self._corrections: list[tuple[float, float, list[float]]] = []

    def retarget(self, now: float, goal: FloatArray) -> None:
        """
        Move the landing point from time ``now`` on, smoothly.

        :param now: time of the change [s].
        :param goal: the new landing point.
        """
        change = goal - self.goal
        if now < self.touchdown and np.any(change != 0.0):
            # A rest-to-rest quintic of the change from now to touchdown: it starts with
            # zero position, velocity and acceleration, so the foot's motion stays smooth.
            self._corrections.append((now, max(self.touchdown - now, 1e-9), change.tolist()))
        elif now >= self.touchdown:
            self._first_goal = self._first_goal + change
            self._travel = (self._first_goal - self.start).tolist()
        self.goal = goal

    def evaluate(self, t: float) -> tuple[float, float, float]:
        """
        Return the foot's [x, y, yaw] at t.

        :param t: time [s].
        :return: the pose.
        """
        phase = (t - self.lift_off) / max(self.touchdown - self.lift_off, 1e-9)
        share = trapezoid_share(phase, self.ramp)
        (x0, y0, yaw0), (dx, dy, dyaw) = self._start, self._travel
        x, y, yaw = x0 + dx * share, y0 + dy * share, yaw0 + dyaw * share
        for begin, duration, (cx, cy, cyaw) in self._corrections:
            weight = quintic_share((t - begin) / duration)
            x, y, yaw = x + cx * weight, y + cy * weight, yaw + cyaw * weight
        return x, y, yaw


def lift_height(phase: float, apex: float) -> float:
    """
    Return the sole's height at a phase of the swing: 0 with zero slope at both ends.

    :param phase: share of the swing elapsed, in [0, 1] [-].
    :param apex: height at mid-swing [m].
    :return: ``64 apex phase^3 (1 - phase)^3`` [m].
    """
    return apex * 64.0 * phase ** 3 * (1.0 - phase) ** 3

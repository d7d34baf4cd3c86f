"""
The last gate before the motors: position limits, velocity limits, no NaN.

Whatever the IK, the supervisor or a bad plan asks for, what leaves the limiter is finite,
inside the joint limits and at most one period's worth of motion from the last command.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class JointLimiter:
    """
    The last gate before the motors: limits, velocity limits and NaN rejection.

    :param lower: lower position limits [rad].
    :param upper: upper position limits [rad].
    :param velocity: velocity limits [rad/s].
    """

    def __init__(self, lower: FloatArray, upper: FloatArray, velocity: FloatArray) -> None:
        self.lower, self.upper, self.velocity = lower, upper, velocity
        self.last: FloatArray | None = None

    def reset(self, positions: FloatArray) -> None:
        """
        Start from a known (e.g. measured) position.

        :param positions: joint positions [rad]; non-finite entries become the mid-range.
        """
        safe = np.where(np.isfinite(positions), positions, (self.lower + self.upper) / 2.0)
        self.last = np.clip(safe, self.lower, self.upper)

    def limit(self, target: FloatArray, dt: float) -> tuple[FloatArray, FloatArray, bool]:
        """
        Return the command moving towards ``target`` within all limits.

        :param target: desired joint positions [rad].
        :param dt: time since the previous command [s].
        :return: positions [rad], velocities [rad/s], and True when anything was limited.
        """
        finite = np.isfinite(target)
        if self.last is None:
            self.reset(np.where(finite, target, np.nan))
        assert self.last is not None
        wanted = np.where(finite, target, self.last)
        clipped = np.clip(wanted, self.lower, self.upper)
        step = max(dt, 0.0) * self.velocity
        command = np.clip(clipped, self.last - step, self.last + step)
        velocity = (command - self.last) / dt if dt > 0.0 else np.zeros_like(command)
        limited = bool(np.any(command != target))
        self.last = command
        return command, velocity, limited

"""
Re-planning between two samples: the state the last plan started from, and the interval.

After a push the planner goes back to the instant it was measured at (a rewind) and plans
from there with the first interval shortened to the sample the last plan led to, so the
later samples and the steps' timing stay where they were.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from mpc_walking.core.planning.lipm import LipmAxis
from mpc_walking.core.planning.planner_state import frozen_array, PlannerState
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

MIN_INTERVAL = 1e-3
"""A re-plan closer than this to the next sample is not worth one [s]."""


@dataclass(frozen=True)
class LastSample:
    """
    The state the last plan started from.

    :param state: the planner state (immutable: its own snapshot).
    :param first_jerk: the jerk the plan applied first ``[x, y]`` [m/s^3].
    :param interval: the plan's first interval [s].
    """

    state: PlannerState
    first_jerk: FloatArray
    interval: float


class ReplanTiming:
    """
    The interval of the cycle to come, and the last plan's start for a rewind.

    :param sample_period: T [s].
    """

    def __init__(self, sample_period: float) -> None:
        self.sample_period = sample_period
        self.interval = sample_period
        """The time from the state planned from to the next sample instant [s]."""
        self.last: LastSample | None = None

    @property
    def between_samples(self) -> bool:
        """Return True after a rewind, until the next plan."""
        return self.interval < self.sample_period

    def sample_start(self, now: float) -> float:
        """
        Return the sample instant the current cycle belongs to (before a rewind's time).

        :param now: the state's time [s].
        :return: the instant [s].
        """
        return now + self.interval - self.sample_period

    def planned(self, state: PlannerState, first_jerk: FloatArray) -> None:
        """
        Record a plan made from a state; the next cycle is a whole sample.

        :param state: the state the plan started from.
        :param first_jerk: its first jerk [m/s^3].
        """
        self.last = LastSample(state, first_jerk.copy(), self.interval)
        self.interval = self.sample_period

    def state_at(self, axis: LipmAxis, offset: float) -> FloatArray | None:
        """
        Return the planned CoM state ``offset`` seconds after the last plan's time.

        :param axis: the LIPM the plan integrates.
        :param offset: time since the last plan [s], within its first interval.
        :return: rows ``[position, velocity, acceleration]``, columns x, y; None before
            the first plan or outside its first interval.
        """
        last = self.last
        if last is None or not 0.0 <= offset <= last.interval:
            return None
        return np.column_stack([axis.evaluate(last.state.com[:, i], float(last.first_jerk[i]),
                                              offset) for i in (0, 1)])

    def rewind(self, axis: LipmAxis, offset: float) -> PlannerState | None:
        """
        Return the last plan's state ``offset`` seconds on, the next interval shortened.

        :param axis: the LIPM the plan integrates.
        :param offset: time since the last plan [s].
        :return: the state to plan from, or None (nothing done) before the first plan or
            too close to a sample.
        """
        last = self.last
        com = self.state_at(axis, offset)
        if last is None or com is None or last.interval - offset < MIN_INTERVAL:
            return None
        self.interval = last.interval - offset
        return replace(last.state, com=frozen_array(com), time=last.state.time + offset)

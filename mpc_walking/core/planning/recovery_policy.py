"""
What the planner does after a push: how long it plans a recovery, and which step it takes.

A push is reported from outside (``WalkPlanner.begin_recovery``): where it sends the CoM and
the measured state. Standing, the planner steps only when the ankles cannot hold that
state. The step is taken with the foot on the side the push sends the CoM to (a mostly
forward or backward push: either foot), at one of a few step timings (the current step
entered some samples in: a quicker step), whichever QP costs least.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import math

from mpc_walking.core.geometry import rotate_planar
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.walk_types import Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
StepChoice = tuple[Side, int]
"""A recovery step: the foot that steps, and how many samples into its step it starts."""

SAGITTAL_PUSH = 0.5
"""A push with less sideways than this share of its forward part may be stepped after with
either foot (a sideways one: with the foot on its side, the other would cross) [-]."""


class RecoveryPolicy:
    """
    The push recovery of one configuration; its state is the last push's.

    :param config: MPC configuration (``recovery_time``, ``recovery_step_timings``).
    """

    def __init__(self, config: MpcConfig) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        """Forget every push."""
        self._recover_until = -math.inf
        self._push_toward: FloatArray | None = None
        self._pushed_state: FloatArray | None = None

    def begin(self, now: float, com: FloatArray, toward: FloatArray | None,
              measured: tuple[FloatArray, FloatArray] | None) -> None:
        """
        Plan the next ``recovery_time`` as a recovery.

        :param now: the planner's time [s].
        :param com: the planner's CoM state (its acceleration is kept with a measured one).
        :param toward: where the push sends the CoM, world ``[x, y]``, or None (the last
            push's direction is kept).
        :param measured: the measured CoM position and velocity, world, or None.
        """
        self._recover_until = now + self.config.recovery_time
        if toward is not None and np.all(np.isfinite(toward)):
            self._push_toward = np.asarray(toward, dtype=float)
        self._pushed_state = None
        if measured is not None and all(np.all(np.isfinite(m)) for m in measured):
            self._pushed_state = np.vstack([measured[0], measured[1], com[2]])

    def active(self, now: float) -> bool:
        """
        Return True within ``recovery_time`` of the last push.

        :param now: the planner's time [s].
        :return: whether the push's recovery time runs.
        """
        return now < self._recover_until

    def take_pushed_state(self) -> FloatArray | None:
        """Return the measured state of the last push, once (then None)."""
        pushed, self._pushed_state = self._pushed_state, None
        return pushed

    def candidates(self, heading: float, recovering: bool, default: Side
                   ) -> list[StepChoice]:
        """
        Return the steps worth comparing when walking resumes.

        :param heading: the planner's heading [rad].
        :param recovering: whether a recovery is planned.
        :param default: the foot that steps when nothing else decides.
        :return: foot and timing pairs, in the order they are tried.
        """
        sides = [default]
        timings = (min(self.config.recovery_step_timings, self.config.samples_per_step)
                   if recovering else 1)
        if recovering and self._push_toward is not None:
            forward, lateral = rotate_planar(-heading, self._push_toward)
            if lateral != 0.0:
                sides = [Side.LEFT if lateral > 0.0 else Side.RIGHT]
            if timings > 1 and abs(lateral) < SAGITTAL_PUSH * abs(forward):
                # Mostly forward or backward: either foot may step (the cheaper QP).
                sides = [Side.LEFT, Side.RIGHT]
        return [(side, into) for side in sides for into in range(timings)]

    @staticmethod
    def cheapest(candidates: Sequence[StepChoice],
                 cost: Callable[[StepChoice], float | None]) -> StepChoice:
        """
        Return the candidate whose QP costs least.

        :param candidates: the steps, at least one.
        :param cost: a candidate's optimal cost, or None when its QP is infeasible.
        :return: the cheapest (the first of equals); the last one when none is feasible;
            a lone candidate is not solved.
        """
        if len(candidates) == 1:
            return candidates[0]
        best: tuple[float, StepChoice] | None = None
        for candidate in candidates:
            value = cost(candidate)
            if value is not None and (best is None or value < best[0]):
                best = (value, candidate)
        return candidates[-1] if best is None else best[1]

"""
What the planner does after a push: how long it plans a recovery, and which step it takes.

A push is reported from outside (``WalkPlanner.begin_recovery``): where it sends the CoM and
the measured state. Standing, a mostly forward or backward push steps at once when the
ankles cannot hold that measured state; a push with a sideways part steps only when the
blended state cannot be held. The step is taken with the foot on the side the push sends
the CoM to (a mostly forward or backward push: either foot), at one of a few step timings
(the current step entered some samples in: a quicker step), whichever QP costs least.

Why the sideways push waits: it loads the very foot that must step, the CoP on that
sole's outer edge and the other foot lifting as the body rolls over it; a step at once
from the measured state planned the weight onto the lifted foot within a sample, which the
robot cannot do, and tipped it over that edge (``docs/push_recovery.md``: on a grid of
pushes standing, both robots recovered more sideways and diagonally without it, fewer
forward and backward).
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

    def take_pushed_state(self, heading: float) -> FloatArray | None:
        """
        Return the measured state of the last push to step from, once (then None).

        :param heading: the planner's heading [rad].
        :return: the state (``[x, y]`` rows: position, velocity, the planner's
            acceleration), or None: no push since, or one with a sideways part (module
            docstring: the foot it loads must step).
        """
        pushed, self._pushed_state = self._pushed_state, None
        return pushed if self._either_foot(heading) else None

    def _either_foot(self, heading: float) -> bool:
        # A push mostly forward or backward loads neither foot more: either may step.
        if self._push_toward is None:
            return True
        forward, lateral = rotate_planar(-heading, self._push_toward)
        return bool(abs(lateral) < SAGITTAL_PUSH * abs(forward))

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
            lateral = rotate_planar(-heading, self._push_toward)[1]
            if lateral != 0.0:
                sides = [Side.LEFT if lateral > 0.0 else Side.RIGHT]
            if timings > 1 and self._either_foot(heading):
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

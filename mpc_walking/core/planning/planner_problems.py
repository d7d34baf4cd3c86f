"""
The QPs the planner chooses from, built once per configuration.

Walking with a command, walking with a zero command (no velocity window), recovering from a
push (the recovery footstep weight), standing, and the shortened-first-interval variants of
a re-plan between samples, cached by interval.
"""

from __future__ import annotations

from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.qp_solver import QpSolver
from mpc_walking.core.planning.standing_qp import StandingQpBuilder
from mpc_walking.core.planning.walking_qp import WalkingQpBuilder

BETWEEN_CACHE_SIZE = 16
"""Shortened-first-interval QP pairs kept before the cache is cleared."""


class PlannerProblems:
    """
    The walking and standing QP builders of one configuration, their factorisations ready.

    :param config: MPC configuration.
    :param solver: the solver whose factorisations are prepared now (not in the first
        walking cycles).
    """

    def __init__(self, config: MpcConfig, solver: QpSolver) -> None:
        self.config = config
        self.walking = WalkingQpBuilder(config)
        """The QP of a non-zero command."""
        # A mean velocity of zero does not stop a robot that rocks back and forth (the
        # feet stay a stride apart): a zero command tracks the instantaneous velocity.
        self.idle = (WalkingQpBuilder(config.with_changes(mean_velocity_window=0.0))
                     if config.mean_velocity_samples else self.walking)
        """The QP of a zero command."""
        self.standing = StandingQpBuilder(config)
        """The QP of standing: the ZMP in both feet's hull."""
        # Pushed, the footsteps go where the state needs them (a low footstep weight).
        self.recovery = (
            WalkingQpBuilder(config.with_changes(footstep_weight=config.recovery_footstep_weight,
                                                 mean_velocity_window=0.0))
            if config.recovery_footstep_weight != config.footstep_weight
            or config.mean_velocity_samples else self.idle)
        """The QP of a push recovery."""
        self._between: dict[float, tuple[WalkingQpBuilder, StandingQpBuilder]] = {}
        for builder in {id(b): b for b in (self.walking, self.idle, self.recovery)}.values():
            for hessian in builder.hessians():
                solver.prepare(hessian)
        solver.prepare(self.standing.hessian)

    def walking_builder(self, interval: float, recovering: bool, idle: bool
                        ) -> WalkingQpBuilder:
        """
        Return this cycle's walking QP.

        :param interval: the time to the next sample [s] (shorter after a rewind).
        :param recovering: whether a push recovery is planned.
        :param idle: whether the command is zero.
        :return: the builder.
        """
        if interval < self.config.sample_period:
            return self._between_builders(interval)[0]
        if recovering:
            return self.recovery
        return self.idle if idle else self.walking

    def standing_builder(self, interval: float) -> StandingQpBuilder:
        """
        Return this cycle's standing QP.

        :param interval: the time to the next sample [s] (shorter after a rewind).
        :return: the builder.
        """
        if interval < self.config.sample_period:
            return self._between_builders(interval)[1]
        return self.standing

    def _between_builders(self, interval: float
                          ) -> tuple[WalkingQpBuilder, StandingQpBuilder]:
        """Return the recovery and standing QPs with the first interval shortened."""
        key = round(interval, 6)
        builders = self._between.get(key)
        if builders is None:
            # Between samples only for a push: the recovery QP (no velocity window).
            config = self.recovery.config.with_changes(mean_velocity_window=0.0)
            builders = (WalkingQpBuilder(config, key), StandingQpBuilder(self.config, key))
            if len(self._between) > BETWEEN_CACHE_SIZE:
                self._between.clear()
            self._between[key] = builders
        return builders

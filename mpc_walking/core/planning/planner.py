"""
The receding-horizon walking pattern generator.

Each :meth:`WalkPlanner.step` builds and solves a QP at the current state, applies the
first jerk on both axes, advances the state one sample and, when a step completes, lands
the swing foot on the planned first footstep and swaps the feet. The gait (standing, the
weight-shift start, walking, stopping) is :mod:`.gait_state_machine`'s; the QPs and their
inputs :mod:`.planner_problems`' and :mod:`.mpc_input_assembly`'s; a cycle's solve
:mod:`.solve_ladder`'s; pushes :mod:`.recovery_policy`'s. The planner composes them
around one immutable :class:`~.planner_state.PlannerState`.
"""

from __future__ import annotations

from dataclasses import replace

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.geometry import SupportRectangle
from mpc_walking.core.planning.active_set_solver import solver_for
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.gait_state_machine import GaitStateMachine
from mpc_walking.core.planning.mpc_input_assembly import MpcInputAssembly
from mpc_walking.core.planning.plan_assembly import PlanAssembly
from mpc_walking.core.planning.planner_problems import PlannerProblems
from mpc_walking.core.planning.planner_state import (
    blended_com,
    frozen_array,
    PlannerState,
    side_by_side,
    standing_state,
)
from mpc_walking.core.planning.qp_solver import QpSolver
from mpc_walking.core.planning.recovery_policy import RecoveryPolicy, StepChoice
from mpc_walking.core.planning.replan_timing import ReplanTiming
from mpc_walking.core.planning.resumed_state import resumed_state
from mpc_walking.core.planning.solve_ladder import CORRECTION_SHARES, SolveLadder
from mpc_walking.core.planning.standing_cycle import StandingCycle
from mpc_walking.core.planning.walk_plan import PlanStatus, WalkPlan
from mpc_walking.core.planning.walking_cycle import WalkingCycle
from mpc_walking.core.planning.walking_qp import MpcInputs, WalkingQp, WalkingQpBuilder
from mpc_walking.core.trajectory import WalkTrajectory
from mpc_walking.core.walk_types import Footstep, GaitMode, VelocityCommand
import numpy as np
from numpy.typing import NDArray

__all__ = ['CORRECTION_SHARES', 'WalkPlanner']

FloatArray = NDArray[np.float64]

_STRUCTURAL_FIELDS = ('sample_period', 'horizon_samples', 'step_duration',
                      'mean_velocity_window')


class WalkPlanner:
    """
    The MPC walking pattern generator of Maximo et al. (after Herdt et al. 2010).

    :param config: MPC configuration.
    :param left_foot: initial left foot pose.
    :param right_foot: initial right foot pose.
    :param start_time: time of the first sample [s].
    :param correction_shares: the shares of a measured correction the QP cannot hold that
        are tried before softening, largest first, each in [0, 1] (default
        :data:`CORRECTION_SHARES`; empty: softened at once) [-].
    :raises ConfigError: when a share is outside [0, 1].
    """

    def __init__(self, config: MpcConfig, left_foot: Footstep, right_foot: Footstep,
                 start_time: float = 0.0,
                 correction_shares: tuple[float, ...] = CORRECTION_SHARES) -> None:
        self._ladder = SolveLadder(solver_for(config.solver), correction_shares)
        self.correction_shares = self._ladder.correction_shares
        self._recovery = RecoveryPolicy(config)
        self._configure(config)
        self._stance_width = float(np.hypot(*(left_foot.position - right_foot.position)))
        self._stand_on(left_foot, right_foot, start_time, steps_taken=0)

    def _configure(self, config: MpcConfig) -> None:
        self.config = self._recovery.config = config
        self._gait = GaitStateMachine(config)
        self._problems = PlannerProblems(config, self._ladder.solver)
        self._assembly = MpcInputAssembly(config, self._gait,
                                          self._problems.walking.touchdown_offsets)
        self._plans = PlanAssembly(config, self._assembly.sample_times)
        self._standing = StandingCycle(self._gait, self._problems, self._ladder, self._plans)
        self._walking = WalkingCycle(self._gait, self._problems, self._ladder, self._plans)

    def _stand_on(self, left_foot: Footstep, right_foot: Footstep, at: float,
                  steps_taken: int) -> None:
        """Set the state: standing at rest over these feet at this time."""
        self._start_from(standing_state(left_foot, right_foot, at, self._gait.history_length,
                                        steps_taken))

    def _start_from(self, state: PlannerState) -> None:
        """Plan from this state next, nothing of the previous plans carried over."""
        self._state = state
        self._recovery.reset()
        self._timing = ReplanTiming(self.config.sample_period)
        self._uncorrected: FloatArray | None = None

    def stand_again(self) -> None:
        """
        Start over standing at rest about the current CoM.

        The feet side by side at the first stance width, facing the current heading. For a
        robot whose legs stopped following the plan (they closed their stance while
        the plan walked on): its legs take only a plan that starts from a stance.
        """
        state = self._state
        self._stand_on(*side_by_side(state.position, state.heading, self._stance_width),
                       state.time, state.steps_taken)

    def take_over(self, trajectory: WalkTrajectory, at: float,
                  command: VelocityCommand | None = None) -> bool:
        """
        Plan on from the trajectory the legs follow, at one of its sample instants.

        For legs that refuse this planner's plans because they track another one (a
        restarted planner's predecessor's last plan): the next plan starts where that one
        has the robot at ``at``, so it continues it (:mod:`.resumed_state`).

        :param trajectory: the legs' trajectory, on this planner's timeline.
        :param at: the instant to plan from next [s].
        :param command: the command the step in progress is planned for, robot frame.
        :return: False (nothing changed) where the gait cannot continue the trajectory.
        """
        state = resumed_state(trajectory, at, self.config, self._gait.history_length,
                              command, self._state.steps_taken)
        if state is None:
            return False
        self._start_from(state)
        return True

    def reconfigure(self, config: MpcConfig) -> None:
        """
        Use new weights, limits or geometry from the next cycle on (a push under way goes on).

        :param config: the new configuration.
        :raises ConfigError: when it changes the timing (sample period, horizon, step
            duration, velocity window), which the planner state depends on.
        """
        for name in _STRUCTURAL_FIELDS:
            if getattr(config, name) != getattr(self.config, name):
                raise ConfigError(name, getattr(config, name),
                                  f'unchanged at run time ({getattr(self.config, name)})')
        self._ladder = SolveLadder(solver_for(config.solver), self.correction_shares)
        self._configure(config)
        self._state = replace(self._state, previous=None)

    # State, read by the experiments and the ROS node.
    @property
    def state(self) -> PlannerState:
        """Return the immutable planner state of the current sample."""
        return self._state

    @property
    def solver(self) -> QpSolver:
        """Return the QP solver."""
        return self._ladder.solver

    @property
    def problems(self) -> PlannerProblems:
        """Return the QPs the planner chooses from."""
        return self._problems

    @property
    def com_state(self) -> FloatArray:
        """Return the CoM state, rows ``[position, velocity, acceleration]``, columns x, y."""
        return np.array(self._state.com)

    @property
    def zmp(self) -> FloatArray:
        """Return the current ZMP ``[x, y]`` [m]."""
        return np.asarray(self._gait.axis.C @ self._state.com)

    @property
    def support_polygon(self) -> SupportRectangle:
        """Return the rectangle the ZMP must be in now."""
        return self._gait.support_polygon(self._state)

    def correct_com(self, position: FloatArray, gain: float,
                    velocity: FloatArray | None = None, velocity_gain: float = 0.0) -> None:
        """
        Blend a measured CoM position (and velocity) into the predicted state.

        The state before the cycle's first correction is kept until its plan: when the QP
        cannot hold the corrected state, a share of the correction is tried
        (``correction_shares``).

        :param position: measured CoM ``[x, y]`` [m]; ignored unless finite.
        :param gain: blend gain in [0, 1]; 0 keeps the prediction, 1 takes the measurement.
        :param velocity: measured CoM velocity ``[vx, vy]`` [m/s], or None.
        :param velocity_gain: its blend gain in [0, 1].
        """
        com = blended_com(self._state.com, position, gain, velocity, velocity_gain)
        if com is not None:
            if self._uncorrected is None:
                self._uncorrected = self._state.com
            self._state = replace(self._state, com=com)

    def begin_recovery(self, toward: FloatArray | None = None,
                       measured: tuple[FloatArray, FloatArray] | None = None) -> None:
        """
        Plan the next ``recovery_time`` as a push recovery (see :mod:`.recovery_policy`).

        Standing, the robot steps only when the standing QP cannot hold the measured state.

        :param toward: where the push sends the CoM, world ``[x, y]``, or None.
        :param measured: the measured CoM position and velocity, world ``[x, y]`` [m],
            ``[vx, vy]`` [m/s], or None.
        """
        self._recovery.begin(self._state.time, self._state.com, toward, measured)

    @property
    def recovering(self) -> bool:
        """
        Return True while planning a recovery from a push.

        A recovery lasts ``recovery_time`` after the last push, and to the end of the step
        it is in then (see :mod:`.recovery_policy`).
        """
        return self._recovering(self._state)

    def _recovering(self, state: PlannerState) -> bool:
        return self._recovery.active(state.time) or state.recovery_step

    @property
    def swing_foot_in_air(self) -> bool:
        """Return True when the plan has the swing foot off the ground now."""
        state, cfg = self._state, self.config
        if state.mode is not GaitMode.WALKING:
            return False
        elapsed = (state.time - self._timing.sample_start(state.time)
                   + state.samples_into_step * cfg.sample_period)
        return elapsed >= cfg.step_duration - cfg.swing_duration - 1e-9

    # Re-planning between samples (a push): see :mod:`.replan_timing`.
    def state_at(self, offset: float) -> FloatArray | None:
        """
        Return the planned CoM state ``offset`` seconds after the last plan's time.

        :param offset: time since the last plan [s], within its first interval.
        :return: rows ``[position, velocity, acceleration]``, columns x, y; None before
            the first plan or outside its first interval.
        """
        return self._timing.state_at(self._gait.axis, offset)

    def rewind(self, offset: float) -> bool:
        """
        Go back to ``offset`` seconds after the last plan, to re-plan from there.

        The next :meth:`step` plans from the last plan's state at that time, its first
        interval shortened to the sample the last plan led to. Correct the state
        (:meth:`correct_com`) between the two.

        :param offset: time since the last plan [s].
        :return: False (nothing done) before the first plan, or too close to a sample.
        """
        state = self._timing.rewind(self._gait.axis, offset)
        if state is not None:
            self._state = state
        return state is not None

    @property
    def between_samples(self) -> bool:
        """Return True after :meth:`rewind`, until the next step."""
        return self._timing.between_samples

    def inputs(self, command: VelocityCommand, state: PlannerState | None = None
               ) -> MpcInputs:
        """
        Return the walking QP's inputs of this cycle.

        :param command: the velocity reference, robot frame.
        :param state: the state planned from (default: the current one).
        :return: the inputs.
        """
        state = self._state if state is None else state
        weighted = bool(self._builder(command, state).config.footstep_weight)
        return self._assembly.inputs(state, self._gait.schedule(state), command,
                                     self._timing.sample_start(state.time), weighted)

    def build_qp(self, command: VelocityCommand
                 ) -> tuple[WalkingQp, FloatArray | None, FloatArray | None]:
        """
        Return the walking QP this cycle would solve, and its warm start, without solving.

        :param command: the velocity reference, robot frame.
        :return: the QP, the primal guess and the multiplier guess (None for a cold start).
        """
        qp = self._builder(command, self._state).build(self.inputs(command))
        shifted = self._walking.shifted_previous(self._state)
        if shifted is None:
            return qp, None, None
        return qp, qp.pack(shifted.jerks, shifted.footsteps), shifted.multipliers

    # The MPC cycle.
    def step(self, command: VelocityCommand) -> WalkPlan:
        """
        Plan at the current state, then advance the state by one sample.

        Never raises on a solver failure (see :mod:`.solve_ladder`): the plan's status says
        which rung of the ladder gave it.

        :param command: the velocity reference, robot frame; must be finite (see
            :class:`~mpc_walking.core.planning.command_filter.CommandFilter`).
        :return: the plan computed at the current sample (or, after :meth:`rewind`, at
            the time rewound to, with its first interval shortened to the next sample).
        """
        before = self._state
        plan = self._plan_cycle(command)
        self._uncorrected = None
        self._timing.planned(before, plan.jerks[0])
        return plan

    def catch_up(self, command: VelocityCommand, samples: int) -> int:
        """
        Advance the plan over samples whose cycles did not run (a stalled process).

        Each plan starts at its sample's time: after a stall, the state must be where the
        plan that the legs kept tracking has it at the next sample, or the next plan does
        not continue that one. Beyond the horizon that plan has ended: start over standing.

        :param command: the velocity reference the missed cycles would have followed.
        :param samples: how many sample cycles were missed.
        :return: how many of the catch-up plans were not the optimum of their QP.
        """
        if samples <= 0:
            return 0
        if samples >= self.config.horizon_samples:
            self.stand_again()
            return 0
        return sum(self.step(command).status is not PlanStatus.OPTIMAL for _ in range(samples))

    def _plan_cycle(self, command: VelocityCommand) -> WalkPlan:
        # This cycle's measured state after a push, if any; used once, standing only.
        state, interval = self._state, self._timing.interval
        pushed = self._recovery.take_pushed_state(state.heading)
        if state.mode is GaitMode.STANDING:
            if (command.is_zero and pushed is not None
                    and not self._standing.holds(state, pushed, interval)):
                # The ankles cannot hold the measured state: step now, from it.
                self._state = replace(state, com=frozen_array(pushed))
                self._resume_walking(command)
                return self._walk(command)
            if command.is_zero:
                plan, after = self._standing.plan(state, interval)
                if after is not None:
                    self._state = after
                    return plan
                # The CoM cannot be stopped over both feet: step to catch it.
                self._resume_walking(command)
                return self._walk(command)
            self._state = self._gait.start_walking(state, command)
        return self._walk(command)

    def _builder(self, command: VelocityCommand, state: PlannerState) -> WalkingQpBuilder:
        return self._problems.walking_builder(self._timing.interval, self._recovering(state),
                                              command.is_zero)

    def _resume_walking(self, command: VelocityCommand) -> None:
        # Pushed, the foot on the side the CoM goes steps (at the timing whose QP costs
        # least); otherwise the last landed foot supports, the other one swings next.
        state = replace(self._state, mode=GaitMode.WALKING, previous=None)
        candidates = self._recovery.candidates(state.heading, self._recovering(state),
                                               state.swing.side)

        def cost(candidate: StepChoice) -> float | None:
            stepping = self._gait.step_with(state, *candidate)
            qp = self._builder(command, stepping).build(self.inputs(command, stepping))
            solution = self._ladder.solver.solve(qp.problem)
            return None if solution.x is None else qp.problem.objective(solution.x)

        chosen = self._recovery.cheapest(candidates, cost)
        self._state = replace(self._gait.step_with(state, *chosen), lift_off_after=state.time)

    def _walk(self, command: VelocityCommand) -> WalkPlan:
        state = self._state
        plan, self._state = self._walking.plan(
            state, command, self._builder(command, state),
            lambda planned_from: self.inputs(command, planned_from), self._recovering(state),
            self._timing.interval, self._timing.sample_start(state.time), self._uncorrected)
        return plan

"""
A cycle while walking: the walking QP solved down the ladder, the plan, the state advanced.

The plan's first jerk is applied over the interval to the next sample, the swing foot moves
one sample towards the planned footstep 1, and at the step's end it lands there.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
import time

from mpc_walking.core.planning.gait_state_machine import GaitStateMachine
from mpc_walking.core.planning.plan_assembly import PlanAssembly
from mpc_walking.core.planning.planner_problems import PlannerProblems
from mpc_walking.core.planning.planner_state import frozen_array, PlannerState, PreviousSolution
from mpc_walking.core.planning.solve_ladder import fallback_solution, shift_previous, SolveLadder
from mpc_walking.core.planning.walk_plan import WalkPlan
from mpc_walking.core.planning.walking_qp import MpcInputs, WalkingQpBuilder
from mpc_walking.core.walk_types import Footstep, GaitMode, VelocityCommand
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
InputsFor = Callable[[PlannerState], MpcInputs]
"""This cycle's MPC inputs from a state."""


class WalkingCycle:
    """
    The walking cycle of one configuration.

    :param gait: the gait (schedule, integration, the feet).
    :param problems: the QPs (the walking one's multiplier layout for the warm start).
    :param ladder: the solve ladder.
    :param plans: builds the published plan.
    """

    def __init__(self, gait: GaitStateMachine, problems: PlannerProblems, ladder: SolveLadder,
                 plans: PlanAssembly) -> None:
        self._gait, self._problems, self._ladder, self._plans = gait, problems, ladder, plans

    def shifted_previous(self, state: PlannerState) -> PreviousSolution | None:
        """
        Return the state's last solution moved one sample on (the warm start), or None.

        :param state: the state.
        :return: the shifted solution (None after a standing plan, which has no footsteps).
        """
        if state.previous is None or not len(state.previous.footsteps):
            return None
        return shift_previous(state.previous, state.samples_into_step == 0,
                              self._problems.walking)

    def plan(self, state: PlannerState, command: VelocityCommand, builder: WalkingQpBuilder,
             inputs_for: InputsFor, recovering: bool, interval: float, sample_start: float,
             uncorrected: FloatArray | None) -> tuple[WalkPlan, PlannerState]:
        """
        Plan walking from a state and advance it one interval.

        :param state: the state (its CoM corrected by this cycle's measurement, if any).
        :param command: the velocity reference, robot frame.
        :param builder: this cycle's walking QP.
        :param inputs_for: the MPC inputs from a state.
        :param recovering: whether a push recovery is planned.
        :param interval: the time to the next sample [s].
        :param sample_start: the sample instant the cycle belongs to [s].
        :param uncorrected: the CoM state before this cycle's correction, or None.
        :return: the plan and the next state.
        """
        setup_start = time.perf_counter()
        if state.samples_into_step == 0:
            state = replace(state, step_command=command)
        inputs = inputs_for(state)
        state = replace(state, recovery_step=recovering and state.mode is GaitMode.WALKING)
        qp = builder.build(inputs)
        setup_time = time.perf_counter() - setup_start
        shifted = self.shifted_previous(state)
        measured = state

        def corrected(share: float) -> tuple[FloatArray, MpcInputs]:
            assert uncorrected is not None  # (asked only after a correction)
            com = frozen_array(uncorrected + share * (measured.com - uncorrected))
            return com, inputs_for(replace(measured, com=com))

        cfg = self._gait.config
        result = self._ladder.solve_walking(
            builder, qp, inputs, state.com, shifted,
            fallback_solution(shifted, state.swing.position, state.support.position,
                              cfg.horizon_samples, cfg.footstep_count),
            None if uncorrected is None else corrected)
        state = replace(state, com=result.com, previous=PreviousSolution(
            result.jerks, result.footsteps, result.solution.z))
        side, planned = result.inputs.first_side, []
        for (x, y), yaw in zip(result.footsteps.tolist(), result.inputs.footstep_yaws.tolist()):
            planned.append(Footstep(x, y, yaw, side))
            side = side.other
        touchdown = sample_start + builder.touchdown_offsets(state.samples_into_step)
        plan = self._plans.plan(state, interval, result.jerks, tuple(planned), touchdown,
                                result.inputs.support, result.status, result.solution,
                                setup_time, builder.prediction)
        state = replace(state, idle_samples=state.idle_samples + 1 if command.is_zero else 0)
        state = self._gait.integrate(state, plan.jerks[0], interval)
        return plan, self._gait.move_feet(state, plan.footsteps[0], command.yaw_rate)

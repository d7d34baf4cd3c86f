"""
A cycle while standing: the CoM brought to rest over both feet, or the news that it cannot.

At rest (the CoM still, the ZMP in the feet) no QP is solved. Otherwise the standing QP keeps
the ZMP in both feet's hull; when it cannot, nothing is applied and the planner steps.
"""

from __future__ import annotations

from dataclasses import replace
import time

from mpc_walking.core.planning.gait_state_machine import GaitStateMachine
from mpc_walking.core.planning.plan_assembly import PlanAssembly
from mpc_walking.core.planning.planner_problems import PlannerProblems
from mpc_walking.core.planning.planner_state import frozen_array, PlannerState, PreviousSolution
from mpc_walking.core.planning.qp_solver import QpSolution, SolveStatus
from mpc_walking.core.planning.solve_ladder import SolveLadder
from mpc_walking.core.planning.walk_plan import PlanStatus, WalkPlan
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

REST_TOLERANCE = 1e-6
"""Below this CoM speed [m/s] and acceleration [m/s^2] a standing robot is at rest."""


class StandingCycle:
    """
    The standing cycle of one configuration.

    :param gait: the gait (support polygon, integration).
    :param problems: the QPs (the standing one).
    :param ladder: the solver, warm then cold.
    :param plans: builds the published plan.
    """

    def __init__(self, gait: GaitStateMachine, problems: PlannerProblems, ladder: SolveLadder,
                 plans: PlanAssembly) -> None:
        self._gait, self._problems, self._ladder, self._plans = gait, problems, ladder, plans

    def holds(self, state: PlannerState, com: FloatArray, interval: float) -> bool:
        """
        Return whether the standing QP keeps the ZMP in the feet from a CoM state.

        :param state: the standing state (its feet).
        :param com: the CoM state, rows ``[p, v, a]``, columns x, y.
        :param interval: the time to the next sample [s].
        :return: whether it is feasible.
        """
        qp = self._problems.standing_builder(interval).build(
            com, self._gait.support_polygon(state))
        return self._ladder.solver.solve(qp.problem).x is not None

    def plan(self, state: PlannerState, interval: float
             ) -> tuple[WalkPlan, PlannerState | None]:
        """
        Plan standing from a state.

        :param state: a standing state.
        :param interval: the time to the next sample [s].
        :return: the plan and the state one interval on; None when the CoM cannot be
            stopped over the feet (the plan, ``PREVIOUS_SHIFTED``, is not applied).
        """
        setup_start = time.perf_counter()
        hull, n = self._gait.support_polygon(state), self._gait.config.horizon_samples
        builder = self._problems.standing_builder(interval)
        zmp = self._gait.axis.C @ state.com
        if np.all(np.abs(state.com[1:]) < REST_TOLERANCE) and hull.distance_outside(zmp) == 0.0:
            # Snap the residue of the solver's tolerance (< 1 um/s) to an exact rest.
            com = np.array(state.com)
            com[1:] = 0.0
            state = replace(state, com=frozen_array(com))
            solution = QpSolution(SolveStatus.NOT_RUN, None, None, 0, 0.0)
            jerks = np.zeros((n, 2))
            setup_time = time.perf_counter() - setup_start
        else:
            qp = builder.build(state.com, hull)
            setup_time = time.perf_counter() - setup_start
            guess = dual = None
            if state.previous is not None:
                previous = state.previous.jerks
                guess = qp.pack(np.vstack([previous[1:], previous[-1:]]))
                if state.previous.multipliers is not None:
                    dual = qp.shift_multipliers(state.previous.multipliers)
            solution = self._ladder.solve(qp.problem, guess, dual)
            if solution.x is None:
                return self._plans.plan(state, interval, np.zeros((n, 2)), (), np.zeros(0),
                                        hull, PlanStatus.PREVIOUS_SHIFTED, solution,
                                        setup_time, self._problems.standing.prediction), None
            jerks = qp.jerks(solution.x)
        state = replace(state, previous=PreviousSolution(jerks, np.zeros((0, 2)), solution.z))
        plan = self._plans.plan(state, interval, jerks, (), np.zeros(0), hull,
                                PlanStatus.OPTIMAL, solution, setup_time, builder.prediction)
        return plan, self._gait.integrate(state, plan.jerks[0], interval)

"""
How a cycle's walking QP is solved, and what is used when it cannot be.

In order, each rung tried only when the one before found nothing:

1. warm-started from the last plan moved one sample on, then cold;
2. from the state with a share of this cycle's measured correction (largest first): a
   pushed state the ZMP rectangles and the step spans cannot hold;
3. with the footstep rows (reach, separation, span) soft;
4. the last plan, moved one sample on.

The plan's :class:`~mpc_walking.core.planning.walk_plan.PlanStatus` says which rung it came
from. The ladder never raises on a solver failure.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.planning.planner_state import PreviousSolution
from mpc_walking.core.planning.qp_problem import QpProblem
from mpc_walking.core.planning.qp_solver import QpSolution, QpSolver
from mpc_walking.core.planning.walk_plan import PlanStatus
from mpc_walking.core.planning.walking_qp import MpcInputs, WalkingQp, WalkingQpBuilder
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
CorrectedInputs = Callable[[float], tuple[FloatArray, MpcInputs]]
"""The CoM state with a share of this cycle's correction, and the inputs from it."""

CORRECTION_SHARES = (0.5, 0.25, 0.0)
"""When this cycle's measured correction makes the QP infeasible, the shares of it tried,
in turn, before the footstep rows are softened [-]. A pushed state the ZMP rectangles
and the step spans cannot hold was otherwise "solved" with the spans soft: a step 0.45 m
wide (logged, 1.75 N s right in single support), which the swing leg chased while the
stance foot still carried the robot, and it fell. The share left out stays for the legs'
stabiliser, and the next cycle measures what is left of it."""


@dataclass(frozen=True)
class LadderResult:
    """
    A walking cycle's solution and where it came from.

    :param status: which rung gave it.
    :param solution: the solver's last answer, with every attempt's iterations and time.
    :param jerks: the plan's CoM jerks, world (N, 2) [m/s^3].
    :param footsteps: the plan's footstep positions, world (N_f, 2) [m].
    :param qp: the QP solved (from the reduced state when a share solved).
    :param inputs: its inputs.
    :param com: the CoM state the plan starts from.
    """

    status: PlanStatus
    solution: QpSolution
    jerks: FloatArray
    footsteps: FloatArray
    qp: WalkingQp
    inputs: MpcInputs
    com: FloatArray


def shift_previous(previous: PreviousSolution, step_completed: bool,
                   walking: WalkingQpBuilder) -> PreviousSolution:
    """
    Return the last walking solution moved one sample on.

    :param previous: the last plan's solution.
    :param step_completed: whether a step completed at this sample (footstep 1 is now the
        support foot: one more footstep of the same side as the last but one is
        extrapolated).
    :param walking: the walking QP, whose multipliers' layout it keeps.
    :return: the shifted solution.
    """
    jerks = np.vstack([previous.jerks[1:], previous.jerks[-1:]])
    footsteps = previous.footsteps
    if step_completed:
        extra = footsteps[-2] + (footsteps[-1] - footsteps[-3])
        footsteps = np.vstack([footsteps[1:], extra])
    multipliers = previous.multipliers
    if multipliers is not None:
        multipliers = walking.shift_multipliers(multipliers, step_completed)
    return PreviousSolution(jerks, footsteps, multipliers)


def fallback_solution(shifted: PreviousSolution | None, swing: FloatArray,
                      support: FloatArray, horizon: int, footstep_count: int
                      ) -> tuple[FloatArray, FloatArray]:
    """
    Return the jerks and footsteps of a cycle nothing solves: the last plan, shifted.

    :param shifted: the last solution moved one sample on, or None (no plan yet).
    :param swing: the swing foot's position [m].
    :param support: the support foot's position [m].
    :param horizon: N.
    :param footstep_count: N_f.
    :return: the jerks (N, 2) and footsteps (N_f, 2); with no plan yet, holding still
        with the footsteps where the feet are.
    """
    if shifted is not None:
        return shifted.jerks, shifted.footsteps
    feet = [swing, support]
    return np.zeros((horizon, 2)), np.array([feet[j % 2] for j in range(footstep_count)])


class SolveLadder:
    """
    The rungs of a cycle's solve, with one solver.

    :param solver: the QP solver.
    :param correction_shares: the shares of a measured correction the QP cannot hold that
        are tried before softening, largest first, each in [0, 1] (empty: softened at
        once) [-].
    :raises ConfigError: when a share is outside [0, 1].
    """

    def __init__(self, solver: QpSolver,
                 correction_shares: tuple[float, ...] = CORRECTION_SHARES) -> None:
        for share in correction_shares:
            if not 0.0 <= share <= 1.0:
                raise ConfigError('correction_shares', correction_shares, 'each in [0, 1]')
        self.solver = solver
        self.correction_shares = tuple(correction_shares)

    def solve(self, problem: QpProblem, guess: FloatArray | None = None,
              dual_guess: FloatArray | None = None) -> QpSolution:
        """
        Solve warm-started, then cold when the warm start found nothing.

        :param problem: the QP.
        :param guess: a primal guess, or None (cold).
        :param dual_guess: a multiplier guess, or None.
        :return: the solution, with both attempts' iterations and time.
        """
        solution = self.solver.solve(problem, guess, dual_guess)
        if solution.found or guess is None:
            return solution
        retry = self.solver.solve(problem)
        return QpSolution(retry.status, retry.x, retry.z, solution.iterations + retry.iterations,
                          solution.solve_time + retry.solve_time)

    def solve_walking(self, builder: WalkingQpBuilder, qp: WalkingQp, inputs: MpcInputs,
                      com: FloatArray, shifted: PreviousSolution | None,
                      fallback: tuple[FloatArray, FloatArray],
                      corrected: CorrectedInputs | None) -> LadderResult:
        """
        Return a walking cycle's plan from the first rung that gives one.

        :param builder: this cycle's QP builder.
        :param qp: the QP from the (corrected) state.
        :param inputs: its inputs.
        :param com: the (corrected) state.
        :param shifted: the last solution moved one sample on (the warm start), or None.
        :param fallback: the jerks and footsteps used when nothing solves.
        :param corrected: the state and inputs with a share of this cycle's correction, or
            None when the state was not corrected this cycle.
        :return: the result.
        """
        guess = dual = None
        if shifted is not None:
            guess, dual = qp.pack(shifted.jerks, shifted.footsteps), shifted.multipliers
        solution = self.solve(qp.problem, guess, dual)
        status = PlanStatus.OPTIMAL
        if solution.x is None and corrected is not None:
            iterations, solve_time = solution.iterations, solution.solve_time
            for share in self.correction_shares:
                share_com, share_inputs = corrected(share)
                share_qp = builder.build(share_inputs)
                attempt = self.solver.solve(share_qp.problem)
                iterations += attempt.iterations
                solve_time += attempt.solve_time
                if attempt.x is not None:
                    solution = attempt
                    qp, inputs, com = share_qp, share_inputs, share_com
                    status = PlanStatus.CORRECTION_REDUCED
                    break
            # (none solved: the first failure's status, every attempt counted)
            solution = replace(solution, iterations=iterations, solve_time=solve_time)
        if solution.x is None:
            softened = self.solver.solve(builder.soften(qp).problem)
            if softened.x is not None:
                status = PlanStatus.SOFTENED
                solution = QpSolution(solution.status, softened.x[:qp.layout.size], None,
                                      solution.iterations + softened.iterations,
                                      solution.solve_time + softened.solve_time)
        if solution.x is None:
            return LadderResult(PlanStatus.PREVIOUS_SHIFTED, solution, *fallback, qp, inputs,
                                com)
        return LadderResult(status, solution, qp.jerks(solution.x), qp.footsteps(solution.x),
                            qp, inputs, com)

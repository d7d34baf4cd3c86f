"""
Dense QP solving with proxsuite; the only module that imports it.

The loop never raises here: every outcome is a :class:`QpSolution` with a status, and a
failed solve carries no vector at all rather than a vector of NaN.
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
import time
from typing import Protocol

from mpc_walking.core.planning.config import SolverConfig
from mpc_walking.core.planning.qp_problem import QpProblem
import numpy as np
from numpy.typing import NDArray
from proxsuite import proxqp

FloatArray = NDArray[np.float64]


class SolveStatus(enum.Enum):
    """Outcome of one QP solve."""

    SOLVED = 'solved'
    MAX_ITERATIONS = 'max_iterations'
    PRIMAL_INFEASIBLE = 'primal_infeasible'
    DUAL_INFEASIBLE = 'dual_infeasible'
    CLOSEST_FEASIBLE = 'closest_primal_feasible'
    NOT_RUN = 'not_run'
    NOT_FINITE = 'not_finite'


_PROXQP_STATUS = {
    proxqp.PROXQP_SOLVED: SolveStatus.SOLVED,
    proxqp.PROXQP_MAX_ITER_REACHED: SolveStatus.MAX_ITERATIONS,
    proxqp.PROXQP_PRIMAL_INFEASIBLE: SolveStatus.PRIMAL_INFEASIBLE,
    proxqp.PROXQP_DUAL_INFEASIBLE: SolveStatus.DUAL_INFEASIBLE,
    proxqp.PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE: SolveStatus.CLOSEST_FEASIBLE,
    proxqp.PROXQP_NOT_RUN: SolveStatus.NOT_RUN,
}


@dataclass(frozen=True)
class QpSolution:
    """
    Result of one solve.

    :param status: what happened.
    :param x: the primal solution, or None unless the status is SOLVED.
    :param z: the inequality multipliers, or None unless the status is SOLVED.
    :param iterations: solver iterations used.
    :param solve_time: wall time of the solver call, set-up of its factorisations
        included [s].
    """

    status: SolveStatus
    x: FloatArray | None
    z: FloatArray | None
    iterations: int
    solve_time: float

    @property
    def found(self) -> bool:
        """Return True when ``x`` is an optimal solution."""
        return self.status is SolveStatus.SOLVED


class QpSolver(Protocol):
    """What the planner needs of a QP solver."""

    def prepare(self, hessian: FloatArray) -> None:
        """
        Do now what a solve with this Hessian would do first (a factorisation).

        :param hessian: a Hessian that later QPs will share (the same array).
        """

    def solve(self, problem: QpProblem, x0: FloatArray | None = None,
              z0: FloatArray | None = None) -> QpSolution:
        """
        Solve a QP, warm-started when a guess is given.

        :param problem: the QP.
        :param x0: primal guess, (n,), or None.
        :param z0: inequality multiplier guess, (m,), or None.
        :return: the solution and its status.
        """


class ProxQpSolver:
    """
    proxsuite's dense solver with fixed-size workspaces and warm starts.

    One workspace is kept per problem size and re-initialised for every QP. proxsuite's
    Ruiz preconditioner is not computed: on these 72-variable problems it cost 0.5 ms per
    QP, more than the solve, without fewer iterations; reusing the first QP's one after
    ``update()`` caused 16 ms outliers. A warm start (primal and multipliers) starts the
    proximal parameters small, since the guess is close to the solution.

    :param settings: tolerances and iteration limit.
    """

    def __init__(self, settings: SolverConfig) -> None:
        self.settings = settings
        self._workspaces: dict[tuple[int, int], proxqp.dense.QP] = {}
        self._lower: dict[int, FloatArray] = {}

    def _workspace(self, n: int, m: int) -> proxqp.dense.QP:
        key = (n, m)
        if key not in self._workspaces:
            qp = proxqp.dense.QP(n, 0, m)
            qp.settings.eps_abs = self.settings.eps_abs
            qp.settings.eps_rel = self.settings.eps_rel
            # proxsuite's max_iter counts outer iterations only, each allowed max_iter_in
            # inner ones (1500 by default): an infeasible QP ran 2.8 million (60 s).
            qp.settings.max_iter = self.settings.max_iter
            qp.settings.max_iter_in = self.settings.max_iter_in
            qp.settings.eps_primal_inf = self.settings.eps_primal_inf
            qp.settings.verbose = False
            self._workspaces[key] = qp
            self._lower[m] = np.full(m, -np.inf)
        return self._workspaces[key]

    def prepare(self, hessian: FloatArray) -> None:
        """
        Do nothing: proxsuite factorises each QP's matrices at its solve.

        :param hessian: unused.
        """

    def solve(self, problem: QpProblem, x0: FloatArray | None = None,
              z0: FloatArray | None = None) -> QpSolution:
        """
        Solve a QP, warm-started when a guess is given.

        :param problem: the QP.
        :param x0: primal guess, (n,), or None for a cold start.
        :param z0: inequality multiplier guess, (m,), or None.
        :return: the solution and its status.
        """
        start = time.perf_counter()
        qp = self._workspace(problem.n, problem.m)
        # A cold start is a warm start from zeros: with NO_INITIAL_GUESS proxsuite started
        # from whatever its workspace held, and identical QPs gave results differing by
        # 1e-10 depending on what the process had solved before.
        qp.settings.initial_guess = proxqp.WARM_START
        warm = {} if x0 is None else {'mu_in': self.settings.warm_start_mu_in,
                                      'rho': self.settings.warm_start_rho}
        qp.init(H=problem.H, g=problem.g, C=problem.C, l=self._lower[problem.m],
                u=problem.upper, compute_preconditioner=self.settings.preconditioner, **warm)
        qp.solve(np.zeros(problem.n) if x0 is None else x0, None,
                 np.zeros(problem.m) if z0 is None else z0)
        elapsed = time.perf_counter() - start
        results = qp.results
        status = _PROXQP_STATUS.get(results.info.status, SolveStatus.NOT_RUN)
        if status is not SolveStatus.SOLVED:
            return QpSolution(status, None, None, int(results.info.iter), elapsed)
        x, z = results.x.copy(), results.z.copy()
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
            return QpSolution(SolveStatus.NOT_FINITE, None, None, int(results.info.iter),
                              elapsed)
        return QpSolution(status, x, z, int(results.info.iter), elapsed)

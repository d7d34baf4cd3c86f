"""
A dual active-set QP solver for the walking QPs, hot-started from the last cycle's active set.

With ``H = L L'`` the QP ``min 1/2 x'Hx + g'x  s.t.  C x <= upper`` is the least-distance
problem ``min 1/2 |v|^2  s.t.  M v <= d`` in ``v = L'x + L^-1 g``, with ``M = C L^-T`` and
``d = upper + M L^-1 g`` (Goldfarb and Idnani 1983; Arnstrom et al. 2022, DAQP). The
walking QP's Hessian is fixed per gait phase, so ``L^-1`` is computed once per phase, and
``M`` once per constraint matrix (the builder shares one while the yaws repeat); a cycle is
a few active-set iterations on the Cholesky factor of the active rows' Gram matrix
(LAPACK). The last cycle's multipliers, moved on one sample, name the starting set: in a
steady walk the active set changes by a row or two per cycle.

The iterates stay dual feasible (multipliers >= 0); the solution is exact to rounding, not
to a residual tolerance. A violated row that depends on the active ones takes the place of
one of them, or shows the QP infeasible (the status says so). The iteration limit or a
numerical failure (a factor that rounding broke twice) ends in :class:`ActiveSetSolver`
solving with proxsuite instead.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import time

from mpc_walking.core.planning.config import SolverConfig
from mpc_walking.core.planning.qp_problem import QpProblem
from mpc_walking.core.planning.qp_solver import ProxQpSolver, QpSolution, QpSolver, SolveStatus
import numpy as np
from numpy.typing import NDArray
from scipy.linalg import lapack

FloatArray = NDArray[np.float64]

DEPENDENT_ROW = 1e-12
"""A row whose part outside the active rows' span has less than this share of its squared
norm depends on them [-]."""
_HESSIAN_CACHE_SIZE = 32
"""Factorised Hessians kept: the walking phases, standing and re-plan builders' ones."""
_PRODUCT_CACHE_SIZE = 64
"""Constraint products kept: a straight walk uses one per phase and stepping foot."""


class ActiveSetSolver:
    """
    Dual active-set solve with a proxsuite fallback.

    :param settings: the iteration limit (``active_set_max_iter``), the allowed constraint
        violation (``eps_abs``) and the fallback's settings.
    """

    def __init__(self, settings: SolverConfig) -> None:
        self.settings = settings
        self.fallback = ProxQpSolver(settings)
        self.fallbacks = 0
        """How many solves ended in proxsuite (the active set failed)."""
        self.factorisations = 0
        """How many Hessians were factorised (once per Hessian array while it is cached)."""
        self.constraint_products = 0
        """How many products ``C L^-T`` were computed (once per read-only C while cached)."""
        self._inverse_factors: dict[int, tuple[FloatArray, FloatArray]] = {}
        # Read-only constraint matrices (the builder's, one per phase, side and yaws) with
        # the factor they were multiplied by and the product.
        self._products: dict[int, tuple[FloatArray, FloatArray, FloatArray]] = {}

    def _inverse_factor(self, hessian: FloatArray) -> FloatArray:
        """Return ``L^-T`` for ``H = L L'``, cached per Hessian array (fixed per phase)."""
        cached = self._inverse_factors.get(id(hessian))
        if cached is not None and cached[0] is hessian:
            return cached[1]
        if len(self._inverse_factors) >= _HESSIAN_CACHE_SIZE:
            self._inverse_factors.clear()
        # Transposed and contiguous: the cycle's product is C @ L^-T.
        inverse = np.ascontiguousarray(np.linalg.inv(np.linalg.cholesky(hessian)).T)
        self.factorisations += 1
        # The array itself is kept with its factor so that its id is not reused.
        self._inverse_factors[id(hessian)] = (hessian, inverse)
        return inverse

    def prepare(self, hessian: FloatArray) -> None:
        """
        Factorise a Hessian that later QPs will share (the same array), now.

        :param hessian: positive definite.
        """
        try:
            self._inverse_factor(hessian)
        except np.linalg.LinAlgError:
            pass  # the solve falls back to proxsuite for it

    def _constraint_product(self, c: FloatArray, inverse: FloatArray) -> FloatArray:
        """Return ``C L^-T``, kept for a read-only C (the builder shares it between cycles)."""
        cached = self._products.get(id(c))
        if cached is not None and cached[0] is c and cached[1] is inverse:
            return cached[2]
        product = c @ inverse
        self.constraint_products += 1
        if not c.flags.writeable:
            if len(self._products) >= _PRODUCT_CACHE_SIZE:
                self._products.clear()
            product.flags.writeable = False
            # The arrays themselves are kept so that their ids are not reused.
            self._products[id(c)] = (c, inverse, product)
        return product

    def solve(self, problem: QpProblem, x0: FloatArray | None = None,
              z0: FloatArray | None = None) -> QpSolution:
        """
        Solve a QP, hot-started from the rows with positive multipliers in ``z0``.

        :param problem: the QP (positive definite Hessian).
        :param x0: primal guess, used only by the fallback (the dual method needs none).
        :param z0: inequality multiplier guess, (m,), or None for a cold start.
        :return: the solution and its status.
        """
        start = time.perf_counter()
        try:
            inverse = self._inverse_factor(problem.H)
        except np.linalg.LinAlgError:
            return self._fall_back(problem, x0, z0, start, 0)
        m_matrix = self._constraint_product(problem.C, inverse)
        shift = problem.g @ inverse
        d = problem.upper + m_matrix @ shift
        active = [] if z0 is None else np.flatnonzero(z0 > 0.0).tolist()
        outcome = _least_distance(m_matrix, d, self.settings.eps_abs, active,
                                  self.settings.active_set_max_iter)
        if outcome.status is SolveStatus.PRIMAL_INFEASIBLE:
            return QpSolution(outcome.status, None, None, outcome.iterations,
                              time.perf_counter() - start)
        if outcome.v is None or outcome.multipliers is None:
            return self._fall_back(problem, x0, z0, start, outcome.iterations)
        x = inverse @ (outcome.v - shift)
        # NaN and infinities propagate into a sum (an overflowing one fails too: proxsuite).
        if not math.isfinite(float(x.sum()) + float(outcome.multipliers.sum())):
            return self._fall_back(problem, x0, z0, start, outcome.iterations)
        return QpSolution(SolveStatus.SOLVED, x, outcome.multipliers, outcome.iterations,
                          time.perf_counter() - start)

    def _fall_back(self, problem: QpProblem, x0: FloatArray | None, z0: FloatArray | None,
                   start: float, iterations: int) -> QpSolution:
        self.fallbacks += 1
        solution = self.fallback.solve(problem, x0, z0)
        return QpSolution(solution.status, solution.x, solution.z,
                          iterations + solution.iterations, time.perf_counter() - start)


def solver_for(settings: SolverConfig) -> QpSolver:
    """
    Return the solver that the settings name.

    :param settings: the solver settings; ``method`` picks the solver.
    :return: a solver.
    """
    if settings.method == 'active_set':
        return ActiveSetSolver(settings)
    return ProxQpSolver(settings)


def _least_distance(m_matrix: FloatArray, d: FloatArray, tolerance: float,
                    start: list[int], max_iter: int) -> _Outcome:
    """
    Solve ``min 1/2 |v|^2  s.t.  M v <= d`` from a starting active set (DAQP's iteration).

    The multipliers of the active rows stay non-negative. When the equality optimum of the
    active rows has a negative multiplier, the iterate moves towards it until one reaches
    zero and that row leaves; when it has none, the most violated row enters (a row that
    depends on the active ones first trades its place with one of them, or shows the QP
    infeasible).

    :param m_matrix: M, (m, n).
    :param d: (m,).
    :param tolerance: how far a row may be violated (``M v - d`` is ``C x - upper``).
    :param start: rows to start from.
    :param max_iter: iteration limit.
    :return: the outcome.
    """
    active = _ActiveRows(m_matrix, start)
    refreshed = False
    for iteration in range(1, max_iter + 1):
        target = active.optimum(d)
        negative = target < 0.0
        if negative.any():
            # Move towards the target until a multiplier reaches zero, and drop that row.
            current = active.multipliers
            ratios = current[negative] / (current[negative] - target[negative])
            blocking = int(np.flatnonzero(negative)[np.argmin(ratios)])
            active.multipliers = current + float(np.min(ratios)) * (target - current)
            if not active.remove(blocking):
                return _Outcome(SolveStatus.NOT_FINITE, iteration)
            continue
        active.multipliers = target
        v = -(target @ active.matrix)
        slack = d - m_matrix @ v
        worst = int(np.argmin(slack))
        drifted = active.rows and np.max(np.abs(slack[active.rows])) > tolerance
        if drifted or (slack[worst] < -tolerance and worst in active.rows):
            # Rounding in the updated factor: go on from a fresh one, once.
            if refreshed or not active.refactor():
                return _Outcome(SolveStatus.NOT_FINITE, iteration)
            refreshed = True
            continue
        if slack[worst] >= -tolerance:
            multipliers = np.zeros(m_matrix.shape[0])
            multipliers[active.rows] = target
            return _Outcome(SolveStatus.SOLVED, iteration, v, multipliers)
        dependence = active.add(worst)
        if dependence is None:
            continue
        # The row is a combination r of active rows: raising its multiplier by t lowers
        # theirs by t r without moving v, until one reaches zero and leaves; with no
        # positive r nothing can leave, and the row is unreachable (Goldfarb-Idnani).
        positive = dependence > 0.0
        if not positive.any():
            return _Outcome(SolveStatus.PRIMAL_INFEASIBLE, iteration)
        current = active.multipliers
        ratios = current[positive] / dependence[positive]
        blocking = int(np.flatnonzero(positive)[np.argmin(ratios)])
        step = float(np.min(ratios))
        active.multipliers = current - step * dependence
        if not active.remove(blocking) or active.add(worst) is not None:
            return _Outcome(SolveStatus.NOT_FINITE, iteration)
        active.multipliers[-1] = step
    return _Outcome(SolveStatus.MAX_ITERATIONS, max_iter)


@dataclass
class _Outcome:
    """How a least-distance solve ended; v and the multipliers only when solved."""

    status: SolveStatus
    iterations: int
    v: FloatArray | None = None
    multipliers: FloatArray | None = None


class _ActiveRows:
    """
    The active rows of M, the Cholesky factor of their Gram matrix and their multipliers.

    A row joins with a bordered factor (two triangular solves); a row leaves with the
    factor of the rows after it updated, so neither refactors the whole Gram matrix.

    :param m_matrix: M, (m, n).
    :param rows: the starting rows; a set whose Gram matrix is singular is dropped.
    """

    def __init__(self, m_matrix: FloatArray, rows: list[int]) -> None:
        self.m_matrix = m_matrix
        self.rows = rows
        self.matrix = m_matrix[rows]
        """The active rows of M, in the order of ``rows``."""
        self.factor = np.zeros((0, 0))
        if not self.refactor():
            self.rows = []
            self.matrix = m_matrix[:0]
            self.factor = np.zeros((0, 0))
        self.multipliers = np.zeros(len(self.rows))

    def refactor(self) -> bool:
        """Factorise the Gram matrix of the active rows afresh; False when singular."""
        if not self.rows:
            return True
        factor, info = lapack.dpotrf(self.matrix @ self.matrix.T, lower=1, clean=1)
        if info != 0:
            return False
        self.factor = factor
        return True

    def optimum(self, d: FloatArray) -> FloatArray:
        """Return the multipliers that put the active rows on their bounds."""
        if not self.rows:
            return np.zeros(0)
        return np.asarray(lapack.dpotrs(self.factor, -d[self.rows], lower=1)[0])

    def add(self, index: int) -> FloatArray | None:
        """
        Add a row, unless it depends on the active ones.

        :param index: the row.
        :return: None when added, else r with ``M[index] = r M[rows]`` (not added).
        """
        row = self.m_matrix[index]
        norm = float(row @ row)
        size = len(self.rows)
        if size:
            coupling = self.matrix @ row
            border = lapack.dtrtrs(self.factor, coupling, lower=1)[0]
            residual = norm - float(border @ border)
        else:
            border = np.zeros(0)
            residual = norm
        if residual <= DEPENDENT_ROW * norm:
            return np.asarray(lapack.dtrtrs(self.factor, border, lower=1, trans=1)[0])
        factor = np.zeros((size + 1, size + 1))
        factor[:size, :size] = self.factor
        factor[size, :size] = border
        factor[size, size] = np.sqrt(residual)
        self.factor = factor
        self.rows.append(index)
        self.matrix = np.vstack([self.matrix, row])
        self.multipliers = np.append(self.multipliers, 0.0)
        return None

    def remove(self, position: int) -> bool:
        """Remove the row at a position of the active set; False when rounding failed."""
        del self.rows[position]
        self.matrix = np.delete(self.matrix, position, axis=0)
        self.multipliers = np.delete(self.multipliers, position)
        # L L' without row and column j: the rows after j gain the removed column's
        # contribution, L33' L33'' = L33 L33' + l32 l32'.
        tail = self.factor[position + 1:, position + 1:]
        column = self.factor[position + 1:, position]
        factor = np.delete(np.delete(self.factor, position, 0), position, 1)
        if column.size:
            updated, info = lapack.dpotrf(tail @ tail.T + np.outer(column, column), lower=1,
                                          clean=1)
            if info != 0:
                return False
            factor[position:, position:] = updated
        self.factor = factor
        return True

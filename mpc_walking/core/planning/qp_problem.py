"""
A solver-independent quadratic program ``min 1/2 u'Hu + g'u  s.t.  C u <= upper``.

Built by :mod:`mpc_walking.core.planning.walking_qp`, solved by
:mod:`mpc_walking.core.planning.qp_solver` or by any other solver in the benchmark.
"""

from __future__ import annotations

from dataclasses import dataclass

from mpc_walking.core.errors import ProblemShapeError
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class QpProblem:
    """
    Inequality-constrained QP in the paper's form (eqs. 29, 30).

    :param H: Hessian, symmetric positive definite, (n, n).
    :param g: linear cost, (n,).
    :param C: inequality matrix, (m, n).
    :param upper: right-hand side, (m,).
    """

    H: FloatArray
    g: FloatArray
    C: FloatArray
    upper: FloatArray

    def __post_init__(self) -> None:
        n = self.g.shape[0]
        m = self.upper.shape[0]
        for name, array, expected in (('H', self.H, (n, n)), ('C', self.C, (m, n)),
                                      ('g', self.g, (n,)), ('upper', self.upper, (m,))):
            if array.shape != expected:
                raise ProblemShapeError(name, array.shape, expected)

    @property
    def n(self) -> int:
        """Return the number of decision variables."""
        return int(self.g.shape[0])

    @property
    def m(self) -> int:
        """Return the number of inequalities."""
        return int(self.upper.shape[0])

    def objective(self, u: FloatArray) -> float:
        """
        Return the cost of a candidate.

        :param u: decision vector, (n,).
        :return: ``1/2 u'Hu + g'u``.
        """
        return float(0.5 * u @ self.H @ u + self.g @ u)

    def max_violation(self, u: FloatArray) -> float:
        """
        Return the largest constraint violation of a candidate (0 when feasible).

        :param u: decision vector, (n,).
        :return: ``max(0, max(C u - upper))``.
        """
        return float(max(0.0, np.max(self.C @ u - self.upper)))

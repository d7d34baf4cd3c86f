"""The softened walking QP: the fallback when the footstep rows cannot all hold."""

from __future__ import annotations

from mpc_walking.core.planning.qp_layout import ConstraintLayout
from mpc_walking.core.planning.qp_problem import QpProblem
import numpy as np

SEPARATION_SLACK_SCALE = 100.0
"""How much stiffer the separation rows' slack is than the other footstep rows' in the
softened fallback QP [-]."""


def soften(problem: QpProblem, rows: ConstraintLayout, slack_weight: float = 1e4) -> QpProblem:
    """
    Return the QP with the footstep rows (reach, separation, span) made soft.

    Each of those rows gets a slack variable s >= 0 with cost ``slack_weight / 2 s^2``, the
    separation rows :data:`SEPARATION_SLACK_SCALE` times that (feet too close collide; a
    step too long or too wide is only beyond the comfortable reach); the ZMP rows stay
    hard. The ZMP rows alone are always feasible (the ZMP can be put on the foot centres),
    so this QP always has a solution: it is the fallback when the footstep constraints
    cannot all hold, e.g. feet too close for y_sep to be reachable, or a state that needs
    a step beyond the span limits.

    :param problem: a walking QP's problem.
    :param rows: its row layout.
    :param slack_weight: penalty on the squared slacks [1/m^2].
    :return: the softened problem; its solution's first n entries are the original
        variables.
    """
    n, m = problem.n, problem.m
    soft_rows = rows.footstep_rows
    soft = soft_rows.stop - soft_rows.start
    hessian = np.zeros((n + soft, n + soft))
    hessian[:n, :n] = problem.H
    weights = np.full(soft, slack_weight)
    separation = rows.separation
    weights[separation.start - soft_rows.start:separation.stop - soft_rows.start] *= (
        SEPARATION_SLACK_SCALE)
    hessian[n:, n:] = np.diag(weights)
    c = np.zeros((m + soft, n + soft))
    c[:m, :n] = problem.C
    c[soft_rows, n:] = -np.eye(soft)
    c[m:, n:] = -np.eye(soft)
    upper = np.concatenate([problem.upper, np.zeros(soft)])
    return QpProblem(hessian, np.concatenate([problem.g, np.zeros(soft)]), c, upper)

"""The dual active-set solver: exact against daqp, hot starts, degenerate and infeasible QPs."""

from ctypes import c_int

import daqp
from mpc_walking.core.errors import ConfigError
from mpc_walking.core.planning.active_set_solver import ActiveSetSolver, solver_for
from mpc_walking.core.planning.config import MpcConfig, SolverConfig
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.qp_problem import QpProblem
from mpc_walking.core.planning.qp_solver import ProxQpSolver, SolveStatus
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.tools.analysis import standing_feet
import numpy as np
import pytest


def _exact(problem):
    x, _, exitflag, info = daqp.solve(problem.H, problem.g, np.array(problem.C), problem.upper,
                                      np.full(problem.m, -1e30),
                                      np.zeros(problem.m, dtype=c_int))
    assert exitflag >= 1
    return np.asarray(x), np.asarray(info['lam'])


def _random_qp(seed, n=12, m=30):
    rng = np.random.default_rng(seed)
    root = rng.normal(size=(n, n))
    # The unconstrained minimum far outside: many rows active at the solution.
    return QpProblem(root @ root.T + 0.1 * np.eye(n), rng.normal(size=n) * 10.0,
                     rng.normal(size=(m, n)), rng.uniform(0.1, 1.0, size=m))


@pytest.mark.parametrize('seed', range(8))
def test_random_qps_match_the_exact_solver_cold_and_hot(seed):
    problem = _random_qp(seed)
    solver = ActiveSetSolver(SolverConfig())
    cold = solver.solve(problem)
    x, lam = _exact(problem)
    assert cold.status is SolveStatus.SOLVED and solver.fallbacks == 0
    np.testing.assert_allclose(cold.x, x, atol=1e-8)
    np.testing.assert_allclose(cold.z, lam, atol=1e-8)
    assert np.count_nonzero(cold.z) >= 3
    # Started from the optimal active set, one iteration confirms it.
    hot = solver.solve(problem, z0=cold.z)
    assert hot.iterations == 1
    np.testing.assert_allclose(hot.x, x, atol=1e-8)


def test_walking_qps_match_the_exact_solver_and_hot_starts_are_short():
    config = MpcConfig(zmp_weight=1e-6)
    planner = WalkPlanner(config, *standing_feet(config))
    assert isinstance(planner.solver, ActiveSetSolver)
    command = VelocityCommand(0.2, 0.05, 0.17)
    planner.step(command)  # walking starts: the QP of the next cycles is built before step
    iterations = []
    for _ in range(40):
        qp, _, dual = planner.build_qp(command)
        plan = planner.step(command)
        x, _ = _exact(qp.problem)
        reference = qp.problem.objective(x)
        solution = qp.pack(plan.jerks, np.array([f.position for f in plan.footsteps]))
        assert abs(qp.problem.objective(solution) - reference) <= 1e-9 * max(1.0, abs(reference))
        np.testing.assert_allclose(qp.footsteps(solution)[0], qp.footsteps(x)[0], atol=1e-8)
        if dual is not None:
            iterations.append(plan.iterations)
    assert planner.solver.fallbacks == 0
    # About 50 rows are active: a cold start adds them one by one, a hot start a few.
    assert np.median(iterations) <= 3


def test_duplicate_and_opposite_rows_are_handled():
    # x0 pinned by two opposite rows, x1 <= 1 written twice: dependent rows at the solution.
    hessian = np.eye(2)
    problem = QpProblem(hessian, np.array([-3.0, -3.0]),
                        np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]),
                        np.array([0.5, -0.5, 1.0, 1.0]))
    solution = ActiveSetSolver(SolverConfig()).solve(problem)
    assert solution.status is SolveStatus.SOLVED
    np.testing.assert_allclose(solution.x, [0.5, 1.0], atol=1e-12)
    # The multipliers price the constraints: 2.5 on x0's upper bound, 2 shared by the copies.
    np.testing.assert_allclose(solution.z[:2], [2.5, 0.0], atol=1e-12)
    assert solution.z[2:].sum() == pytest.approx(2.0)


def test_an_infeasible_qp_is_reported_without_a_vector():
    problem = QpProblem(np.eye(2), np.zeros(2), np.array([[1.0, 0.0], [-1.0, 0.0]]),
                        np.array([-1.0, -1.0]))
    solver = ActiveSetSolver(SolverConfig())
    solution = solver.solve(problem)
    assert solution.status is SolveStatus.PRIMAL_INFEASIBLE
    assert solution.x is None and solution.z is None
    assert solver.fallbacks == 0


def test_the_iteration_limit_falls_back_to_proxsuite():
    problem = _random_qp(3)
    solver = ActiveSetSolver(SolverConfig(active_set_max_iter=1))
    solution = solver.solve(problem)
    assert solver.fallbacks == 1
    assert solution.status is SolveStatus.SOLVED
    np.testing.assert_allclose(solution.x, _exact(problem)[0], atol=1e-6)


def test_a_hessian_is_factorised_once_and_a_read_only_matrix_multiplied_once():
    problem = _random_qp(1)
    constraints = problem.C.copy()
    constraints.flags.writeable = False
    shared = QpProblem(problem.H, problem.g, constraints, problem.upper)
    solver = ActiveSetSolver(SolverConfig())
    solver.prepare(problem.H)
    first = solver.solve(shared)
    second = solver.solve(QpProblem(problem.H, -problem.g, constraints, problem.upper))
    assert (solver.factorisations, solver.constraint_products) == (1, 1)
    # A writeable C may change between solves: its product is computed every time.
    solver.solve(QpProblem(problem.H, problem.g, problem.C.copy(), problem.upper))
    solver.solve(QpProblem(problem.H, problem.g, problem.C.copy(), problem.upper))
    assert (solver.factorisations, solver.constraint_products) == (1, 3)
    np.testing.assert_allclose(first.x, _exact(shared)[0], atol=1e-8)
    assert second.found


def test_the_method_picks_the_solver_and_is_validated():
    assert isinstance(solver_for(SolverConfig()), ActiveSetSolver)
    assert isinstance(solver_for(SolverConfig(method='proxsuite')), ProxQpSolver)
    with pytest.raises(ConfigError, match='method'):
        SolverConfig(method='cplex')
    with pytest.raises(ConfigError, match='active_set_max_iter'):
        SolverConfig(active_set_max_iter=0)


def test_a_violated_row_depending_on_active_ones_takes_the_place_of_one():
    # x0 <= 0 and x1 <= 0 enter first; then 0.1 (x0 + x1) <= -0.05, their combination, is
    # violated: it must replace them (Goldfarb-Idnani's dual step), and alone stays active.
    problem = QpProblem(np.eye(3), np.array([-2.0, -2.0, 0.0]),
                        np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.1, 0.1, 0.0]]),
                        np.array([0.0, 0.0, -0.05]))
    solver = ActiveSetSolver(SolverConfig())
    solution = solver.solve(problem)
    assert solution.status is SolveStatus.SOLVED and solver.fallbacks == 0
    np.testing.assert_allclose(solution.x, [-0.25, -0.25, 0.0], atol=1e-12)
    np.testing.assert_allclose(solution.z, [0.0, 0.0, 22.5], atol=1e-9)


def test_a_step_change_costs_few_iterations_walking_straight():
    # The sample entering the horizon starts from the active edges of the sample two steps
    # before it (the same foot): at a step change 3 iterations here, 5 from the last sample's.
    config = MpcConfig(zmp_weight=1e-6)
    planner = WalkPlanner(config, *standing_feet(config))
    command = VelocityCommand(0.2, 0.0, 0.0)
    for _ in range(20):
        planner.step(command)
    at_step_change = []
    for _ in range(30):
        phase = planner.state.samples_into_step
        plan = planner.step(command)
        if phase == 0:
            at_step_change.append(plan.iterations)
    assert len(at_step_change) == 6 and max(at_step_change) <= 4

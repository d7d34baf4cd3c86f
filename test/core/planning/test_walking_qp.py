"""The QP's structure, and solver behaviour: warm start equals cold start, no NaN."""

from mpc_walking.core.geometry import edge_normals
from mpc_walking.core.planning.config import MpcConfig, SolverConfig
from mpc_walking.core.planning.gait_schedule import GaitSchedule
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.qp_solver import ProxQpSolver
from mpc_walking.core.planning.walk_plan import PlanStatus
from mpc_walking.core.walk_types import Footstep, VelocityCommand
from mpc_walking.tools.analysis import standing_feet
import numpy as np
import pytest

WALK = VelocityCommand(0.2, 0.0, 0.2)


@pytest.mark.parametrize('p', range(5))
def test_schedule_has_six_footsteps_in_every_phase(p):
    schedule = GaitSchedule(p, 5, 30)
    index = schedule.support_index
    assert set(index) == set(range(1, 7)) | ({0} if p < 4 else set())
    assert schedule.future_selection.shape == (30, 6)
    assert np.all(schedule.future_selection.sum(axis=0) >= 1)
    np.testing.assert_allclose(schedule.touchdown_offsets(0.1)[0], (5 - p) * 0.1)
    np.testing.assert_array_equal(schedule.current_selection + schedule.future_selection.sum(1),
                                  np.ones(30))


def _planner_after(cycles, command=WALK, **changes):
    config = MpcConfig(**changes)
    planner = WalkPlanner(config, *standing_feet(config))
    for _ in range(cycles):
        planner.step(command)
    return planner, command


def _qp(planner, command):
    return planner.build_qp(command)[0]


@pytest.mark.parametrize('zmp_weight', [1e-6, 1e3])
def test_problem_size_matches_the_paper(zmp_weight):
    planner, command = _planner_after(7, zmp_weight=zmp_weight)
    problem = _qp(planner, command).problem
    assert (problem.n, problem.m) == (72, 130)
    np.testing.assert_allclose(problem.H, problem.H.T, rtol=0, atol=0)
    assert np.linalg.eigvalsh(problem.H).min() > 0.0


@pytest.mark.parametrize('window', [0.0, 1.0])
@pytest.mark.parametrize('cycles', [6, 9, 13, 20])
def test_warm_started_solve_equals_cold_solve(cycles, window):
    # Production tolerance (eps_abs = 1e-8) on a Hessian of condition number ~1e7: solves
    # agree on the cost and on what is applied (first jerk, first footstep), not on far
    # jerks. Both are compared with a tight, preconditioned cold solve.
    planner, command = _planner_after(cycles, mean_velocity_window=window)
    qp, guess, dual = planner.build_qp(command)
    solver = ProxQpSolver(planner.config.solver)
    cold = solver.solve(qp.problem)
    warm = solver.solve(qp.problem, guess, dual)
    exact = ProxQpSolver(SolverConfig(eps_abs=1e-12, max_iter=10_000, max_iter_in=1500,
                                      preconditioner=True))
    reference = exact.solve(qp.problem)
    assert cold.found and warm.found and reference.found
    assert warm.iterations < cold.iterations
    best = qp.problem.objective(reference.x)
    for solution, jerk_tolerance in ((warm, 1e-4), (cold, 5e-3)):
        cost = qp.problem.objective(solution.x)
        assert abs(cost - best) <= 1e-6 * max(1.0, abs(best))
        assert qp.problem.max_violation(solution.x) < 1e-6
        np.testing.assert_allclose(qp.jerks(solution.x)[0], qp.jerks(reference.x)[0], rtol=0,
                                   atol=jerk_tolerance)
        np.testing.assert_allclose(qp.footsteps(solution.x)[0], qp.footsteps(reference.x)[0],
                                   rtol=0, atol=1e-5)


def test_infeasible_problem_is_softened_without_nan():
    # Feet must end up 1 m apart but may move only 1 mm/s: no footstep satisfies both.
    planner, command = _planner_after(6)
    config = planner.config.with_changes(foot_separation=1.0, max_foot_speed_x=1e-3,
                                         max_foot_speed_y=1e-3)
    stuck = WalkPlanner(config, *standing_feet(planner.config))
    plans = []
    for _ in range(30):
        plans.append(stuck.step(command))
        # The ZMP constraints stay hard in the softened QP.
        assert stuck.support_polygon.distance_outside(stuck.zmp) <= 1e-6
    assert sum(plan.status is PlanStatus.SOFTENED for plan in plans) >= 3
    # Softening ends in a bounded solve (iterations, not wall time: CI machines are loaded):
    # at most the warm-started solve, a cold retry and the softened one, each capped.
    solver = planner.config.solver
    limit = 3 * solver.max_iter * solver.max_iter_in
    assert max(plan.iterations for plan in plans) <= limit
    for plan in plans:
        for array in (plan.com_position, plan.zmp, plan.jerks, plan.com_velocity):
            assert np.all(np.isfinite(array))
        assert all(np.isfinite([f.x, f.y, f.yaw]).all() for f in plan.footsteps)
    assert np.all(np.isfinite(stuck.com_state))


def test_zmp_rows_are_the_rotated_rectangles_of_the_support_feet():
    # Turning, so that every footstep has its own yaw; the rows must equal eqs. (21-24)
    # written out directly, in the QP's frame (the support rectangle's):
    # d(theta) . (Z_u jerks - U f + Z_s x) <= half extents.
    planner, command = _planner_after(13, VelocityCommand(0.1, 0.05, 0.4))
    qp, _, _ = planner.build_qp(command)
    inputs = planner.inputs(command)
    problem, layout, pred = qp.problem, qp.layout, planner.problems.walking.prediction
    schedule = inputs.schedule
    assert inputs.support.yaw != 0.0
    np.testing.assert_allclose(qp.rotation @ [1.0, 0.0],
                               [np.cos(inputs.support.yaw), np.sin(inputs.support.yaw)])
    yaws = np.concatenate([[inputs.support.yaw], inputs.footstep_yaws])[schedule.support_index]
    yaws = yaws - inputs.support.yaw
    states = np.column_stack([inputs.com_x, inputs.com_y])
    states[0] -= qp.origin
    states = states @ qp.rotation
    foot = np.array([planner.config.foot_length] * 2 + [planner.config.foot_width] * 2) / 2.0
    for i in range(planner.config.horizon_samples):
        normals = edge_normals(yaws[i])
        half = inputs.support.half_extents if schedule.support_index[i] == 0 else foot
        for e in range(4):
            row = problem.C[4 * i + e]
            for axis in (0, 1):
                np.testing.assert_allclose(row[layout.jerk(axis)], normals[e, axis] * pred.z_u[i],
                                           atol=1e-15)
                np.testing.assert_allclose(row[layout.footsteps(axis)],
                                           -normals[e, axis] * schedule.future_selection[i],
                                           atol=1e-15)
            expected = half[e] - normals[e] @ (pred.z_s[i] @ states)
            assert problem.upper[4 * i + e] == pytest.approx(expected, abs=1e-15)


def test_a_rotated_start_gives_the_rotated_plans():
    # The QP is built in the support foot's frame and read back in the world: a robot
    # starting turned by an angle plans the same walk turned by that angle.
    config = MpcConfig()
    command = VelocityCommand(0.15, 0.05, 0.3)
    angle = 0.7
    turn = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    left, right = standing_feet(config)
    turned = [Footstep(*(turn @ f.position), f.yaw + angle, f.side) for f in (left, right)]
    straight, rotated = WalkPlanner(config, left, right), WalkPlanner(config, *turned)
    for _ in range(17):
        a, b = straight.step(command), rotated.step(command)
        np.testing.assert_allclose(a.jerks @ turn.T, b.jerks, atol=1e-5)
        np.testing.assert_allclose(a.com_position @ turn.T, b.com_position, atol=1e-9)
        for fa, fb in zip(a.footsteps, b.footsteps):
            np.testing.assert_allclose(turn @ fa.position, fb.position, atol=1e-9)
            assert fb.yaw == pytest.approx(fa.yaw + angle)


@pytest.mark.parametrize('yaw_rate', [0.0, 0.3])
def test_the_constraint_matrix_is_shared_while_the_relative_yaws_repeat(yaw_rate):
    walk = VelocityCommand(0.2, 0.0, yaw_rate)
    planner, _ = _planner_after(12, walk)
    first = _qp(planner, walk).problem.C
    assert not first.flags.writeable
    # One gait cycle on (two steps): the same phase, side and yaws relative to the support.
    for _ in range(2 * planner.config.samples_per_step):
        planner.step(walk)
    assert _qp(planner, walk).problem.C is first
    other = VelocityCommand(0.2, 0.0, yaw_rate + 0.2)
    assert _qp(planner, other).problem.C is not first


def test_the_step_span_rows_come_only_with_a_step_span_limit():
    planner, command = _planner_after(7, max_step_length=0.12, max_step_width=0.25)
    problem = _qp(planner, command).problem
    # 3 rows per footstep (forward, backward, outward) after the paper's 130.
    assert (problem.n, problem.m) == (72, 130 + 3 * 6)
    planner, command = _planner_after(7, max_step_length=0.12)
    assert _qp(planner, command).problem.m == 130 + 3 * 6
    # An unlimited direction's rows are empty.
    assert not np.any(_qp(planner, command).problem.C[130 + 2 * 6:])


@pytest.mark.parametrize('command, limits', [
    (VelocityCommand(0.5, 0.0, 0.0), {'max_step_length': 0.12}),
    (VelocityCommand(-0.5, 0.0, 0.0), {'max_step_length': 0.08}),
    (VelocityCommand(0.1, 0.4, 0.3), {'max_step_width': 0.18}),
    (VelocityCommand(0.3, -0.4, -0.4), {'max_step_length': 0.1, 'max_step_width': 0.2}),
])
def test_footsteps_stay_within_the_step_span_the_command_would_exceed(command, limits):
    # The command asks for longer (wider) steps than the limits: without them the footsteps
    # go beyond; with them every footstep stays within its predecessor's span, in that
    # footstep's frame.
    free, _ = _planner_after(12, command)
    limited, _ = _planner_after(12, command, **limits)
    length = limits.get('max_step_length', np.inf)
    width = limits.get('max_step_width', np.inf)

    def spans(planner):
        plan = planner.step(command)
        feet = [plan.support_foot] + list(plan.footsteps)
        along, across = [], []
        for before, after in zip(feet[:-1], feet[1:]):
            d = after.position - before.position
            c, s = np.cos(before.yaw), np.sin(before.yaw)
            along.append(c * d[0] + s * d[1])
            across.append(float(after.side) * (c * d[1] - s * d[0]))
        return np.abs(along), np.array(across), plan

    along, across, _ = spans(free)
    assert along.max() > length + 0.01 or across.max() > width + 0.01
    for _ in range(10):
        along, across, plan = spans(limited)
        assert plan.status is PlanStatus.OPTIMAL
        assert along.max() <= length + 1e-7
        assert across.max() <= width + 1e-7
        assert across.min() >= limited.config.foot_separation - 1e-7

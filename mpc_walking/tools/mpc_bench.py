"""
Benchmark of the MPC cycle, like the paper's Tables 1 and 2, against other solvers.

Usage: ``python -m mpc_walking.tools.mpc_bench [--iterations 1000]``. For each experiment, runs the
planner closed loop (the active-set solver, hot-started, as in the node) and records every
QP with its warm start; then solves the very same QP sequence with proxsuite from the same
warm starts, with daqp (the exact reference), CPLEX (the paper's solver, when installed:
``pip install -r requirements-bench.txt``), and times one dense KKT solve on the optimal
active set as a lower bound. Prints times {median, p99, max} in ms, the ratios, and the
accuracy of both solvers against the reference (objective gap, first jerk and first
footstep distances).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import sys
import time
from typing import Callable, Sequence

from mpc_walking.core.planning.config import MpcConfig, SolverConfig
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.qp_problem import QpProblem
from mpc_walking.core.planning.qp_solver import ProxQpSolver
from mpc_walking.core.planning.walking_qp import WalkingQp
from mpc_walking.tools.analysis import PAPER_EXPERIMENTS, standing_feet
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
Solve = Callable[[QpProblem], FloatArray | None]


@dataclass
class Recorded:
    """The QPs of one closed-loop run, their warm starts and the in-loop timings."""

    qps: list[WalkingQp]
    guesses: list[tuple[FloatArray | None, FloatArray | None]]
    solutions: list[FloatArray]
    setup: list[float]
    solve: list[float]
    iterations: list[int]
    fallbacks: int = 0


def record(config: MpcConfig, experiment_index: int, iterations: int) -> Recorded:
    """
    Run the planner closed loop and keep every QP it built with its warm start and solution.

    :param config: MPC configuration (its solver is the one timed in the loop).
    :param experiment_index: index in PAPER_EXPERIMENTS.
    :param iterations: MPC cycles.
    :return: the QPs and the in-loop setup and solve times [s].
    """
    command = PAPER_EXPERIMENTS[experiment_index].command
    planner = WalkPlanner(config, *standing_feet(config))
    recorded = Recorded([], [], [], [], [], [])
    build = planner.problems.walking.build  # (observed without changing the planner)
    solver = planner.solver
    solve = solver.solve

    def observed_build(inputs):  # type: ignore[no-untyped-def]
        qp = build(inputs)
        recorded.qps.append(qp)
        return qp

    def observed_solve(problem, x0=None, z0=None):  # type: ignore[no-untyped-def]
        if len(recorded.guesses) < len(recorded.qps) and problem is recorded.qps[-1].problem:
            recorded.guesses.append((x0, z0))
        return solve(problem, x0, z0)

    planner.problems.walking.build = observed_build  # type: ignore[method-assign]
    solver.solve = observed_solve  # type: ignore[method-assign]
    for _ in range(iterations):
        plan = planner.step(command)
        qp = recorded.qps[-1]
        recorded.solutions.append(qp.pack(plan.jerks, np.array([f.position
                                                                for f in plan.footsteps])))
        recorded.setup.append(plan.setup_time)
        recorded.solve.append(plan.solve_time)
        recorded.iterations.append(plan.iterations)
    recorded.fallbacks = int(getattr(solver, 'fallbacks', 0))
    return recorded


def warm_proxsuite(run: Recorded, settings: SolverConfig) -> tuple[list[float],
                                                                   list[FloatArray | None]]:
    """
    Solve a run's QPs with proxsuite from the warm starts the planner gave its own solver.

    :param run: the recorded run.
    :param settings: the solver settings of the run.
    :return: the solve times [s] and the solutions.
    """
    solver = ProxQpSolver(settings)
    times, solutions = [], []
    for qp, (x0, z0) in zip(run.qps, run.guesses):
        solution = solver.solve(qp.problem, x0, z0)
        times.append(solution.solve_time)
        solutions.append(solution.x)
    return times, solutions


def reference_solver() -> tuple[str, Solve]:
    """Return a high-accuracy solve: daqp's exact active set, or proxsuite at 1e-10."""
    exact = daqp_solver()
    if exact is not None:
        return 'daqp (reference)', exact
    solver = ProxQpSolver(SolverConfig(eps_abs=1e-10, max_iter=10_000, max_iter_in=1500))
    return 'proxsuite 1e-10 (ref)', lambda problem: solver.solve(problem).x


def daqp_solver() -> Solve | None:
    """Return a daqp solve, or None when daqp is not installed."""
    try:
        import daqp
    except ImportError:
        return None
    from ctypes import c_int

    def solve(problem: QpProblem) -> FloatArray | None:
        lower = np.full(problem.m, -1e30)
        # daqp's buffers must be writable; the builder shares a read-only C between QPs.
        x, _, exitflag, _ = daqp.solve(problem.H, problem.g, np.array(problem.C),
                                       problem.upper, lower,
                                       np.zeros(problem.m, dtype=c_int))
        return np.asarray(x) if exitflag >= 1 else None
    return solve


def cplex_solver() -> Solve | None:
    """Return a CPLEX solve (dual simplex, default tolerances), None if not installed."""
    try:
        import cplex
    except ImportError:
        return None

    def solve(problem: QpProblem) -> FloatArray | None:
        model = cplex.Cplex()
        for stream in ('set_log_stream', 'set_results_stream', 'set_warning_stream',
                       'set_error_stream'):
            getattr(model, stream)(None)
        model.parameters.threads.set(1)
        # The default (barrier) reports 16 % of these badly conditioned QPs unbounded or
        # non-optimal; dual simplex solves them all.
        model.parameters.qpmethod.set(model.parameters.qpmethod.values.dual)
        n = problem.n
        model.variables.add(obj=problem.g.tolist(), lb=[-cplex.infinity] * n,
                            ub=[cplex.infinity] * n)
        columns = list(range(n))
        model.objective.set_quadratic(
            [cplex.SparsePair(ind=columns, val=row.tolist()) for row in problem.H])
        rows = [cplex.SparsePair(ind=np.flatnonzero(r).tolist(), val=r[r != 0].tolist())
                for r in problem.C]
        model.linear_constraints.add(lin_expr=rows, senses='L' * problem.m,
                                     rhs=problem.upper.tolist())
        start = time.perf_counter()
        model.solve()
        solve.last_time = time.perf_counter() - start  # type: ignore[attr-defined]
        if model.solution.get_status() != 1:  # CPX_STAT_OPTIMAL
            return None
        return np.array(model.solution.get_values())
    solve.last_time = 0.0  # type: ignore[attr-defined]
    return solve


def kkt_lower_bound(problem: QpProblem, x: FloatArray) -> float:
    """
    Time one dense KKT solve on the active set of a solution [s].

    :param problem: the QP.
    :param x: its solution; rows within 1e-9 of their bound are taken as active.
    :return: the time of ``numpy.linalg.solve`` on the KKT system.
    """
    active = problem.C[problem.C @ x - problem.upper > -1e-9]
    active = active[np.any(active != 0.0, axis=1)]
    # A pinned footstep makes opposite rows both active: keep one of each pair.
    sign = np.sign(active[np.arange(active.shape[0]), np.argmax(active != 0.0, axis=1)])
    active = np.unique(active * sign[:, None], axis=0)
    size = problem.n + active.shape[0]
    kkt = np.zeros((size, size))
    kkt[:problem.n, :problem.n] = problem.H
    kkt[:problem.n, problem.n:] = active.T
    kkt[problem.n:, :problem.n] = active
    rhs = np.concatenate([-problem.g, np.zeros(active.shape[0])])
    start = time.perf_counter()
    np.linalg.solve(kkt, rhs)
    return time.perf_counter() - start


def _stats(seconds: list[float]) -> str:
    ms = np.asarray(seconds) * 1e3
    return f'{np.median(ms):7.3f} {np.percentile(ms, 99):7.3f} {np.max(ms):7.3f}'


def _timed(solve: Solve, problems: list[QpProblem]) -> tuple[list[float], list[FloatArray | None]]:
    times, solutions = [], []
    for problem in problems:
        start = time.perf_counter()
        x = solve(problem)
        elapsed = time.perf_counter() - start
        times.append(getattr(solve, 'last_time', elapsed))
        solutions.append(x)
    return times, solutions


def _accuracy(qps: list[WalkingQp], solutions: Sequence[FloatArray | None],
              references: Sequence[FloatArray | None]) -> str:
    gaps, jerk, foot = [], [], []
    for qp, x, ref in zip(qps, solutions, references):
        if ref is None or x is None:
            continue
        cost = qp.problem.objective(ref)
        gaps.append(abs(qp.problem.objective(x) - cost) / max(1.0, abs(cost)))
        jerk.append(float(np.max(np.abs(qp.jerks(x)[0] - qp.jerks(ref)[0]))))
        foot.append(float(np.linalg.norm(qp.footsteps(x)[0] - qp.footsteps(ref)[0])))
    return (f'objective gap (relative) max {max(gaps):.1e}, first jerk max {max(jerk):.1e} '
            f'm/s^3, first footstep max {max(foot):.1e} m')


def _ratio(numerator: list[float] | FloatArray, denominator: list[float]) -> str:
    median = float(np.median(numerator)) / float(np.median(denominator))
    p99 = float(np.percentile(numerator, 99)) / float(np.percentile(denominator, 99))
    return f'{median:.2f} x median, {p99:.2f} x p99'


def main(argv: list[str] | None = None) -> int:
    """
    Command-line entry point.

    :param argv: arguments (default: sys.argv).
    :return: process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--iterations', type=int, default=1000, help='MPC cycles per experiment')
    args = parser.parse_args(argv)
    print('times in ms as median p99 max; the active set and proxsuite are timed on the '
          "closed loop's QPs, warm-started as in the node; the others re-solve the same QP "
          'sequence cold')
    for index, experiment in enumerate(PAPER_EXPERIMENTS):
        config = MpcConfig(zmp_weight=experiment.zmp_weight, mean_velocity_window=0.0)
        run = record(config, index, args.iterations)
        problems = [qp.problem for qp in run.qps]
        ref_name, ref_solve = reference_solver()
        ref_times, refs = _timed(ref_solve, problems)
        prox_times, prox_solutions = warm_proxsuite(run, config.solver)
        kkt = [kkt_lower_bound(p, x) for p, x in zip(problems, refs) if x is not None]
        active_total = np.add(run.setup, run.solve)
        prox_total = np.add(run.setup, prox_times)
        print(f'\nexperiment {experiment.number} ({len(problems)} QPs, n = {problems[0].n}, '
              f'm = {problems[0].m})')
        print(f'  setup                  {_stats(run.setup)}')
        print(f'  active-set solve       {_stats(run.solve)}  (iterations median '
              f'{np.median(run.iterations):.0f}, max {max(run.iterations)}; '
              f'{run.fallbacks} handed to proxsuite)')
        print(f'  setup + active set     {_stats(list(active_total))}  '
              f'({_ratio(active_total, kkt)} the KKT bound)')
        print(f'  proxsuite solve        {_stats(prox_times)}')
        print(f'  setup + proxsuite      {_stats(list(prox_total))}  '
              f'({_ratio(prox_total, kkt)} the KKT bound)')
        print(f'  accuracy vs reference: active set {_accuracy(run.qps, run.solutions, refs)}')
        print(f'                         proxsuite  {_accuracy(run.qps, prox_solutions, refs)}')
        print(f'  {ref_name:<22} {_stats(ref_times)}')
        cplex = cplex_solver()
        if cplex is None:
            print(f'  {"cplex":<22} not installed')
        else:
            times, solutions = _timed(cplex, problems)
            failures = sum(x is None for x in solutions)
            print(f'  {"cplex":<22} {_stats(times)}  ({failures} failed; '
                  f'{float(np.median(times)) / float(np.median(active_total)):.1f} x setup + '
                  f'active set, {float(np.median(times)) / float(np.median(prox_total)):.1f} x '
                  'setup + proxsuite, medians)')
        print(f'  KKT lower bound        {_stats(kkt)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

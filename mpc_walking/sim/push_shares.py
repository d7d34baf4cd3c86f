"""
Pushes on a grid of sizes relative to the robot: how many it recovers, per direction and phase.

Usage: ``python -m mpc_walking.sim.push_shares [--robot NAME|FILE] [--at-com] [--quick]
[--set FIELD=VALUE ...] [--jobs N]``. Every push of the grid, 0.20 to 0.65 of
m sqrt(g h) in steps of 0.03 (16 pushes; the CoM velocity each gives, in units of
sqrt(g h): the same push for robots of any size), in 8 directions (``--quick``: 4),
standing and walking (``push_trials``' pushes, phases and recovery test). Prints per case
the pushes recovered (``o``), their count and the first share that fell.

Why a grid beside ``push_trials``' bisection: recovery is not monotonic in the impulse
(a robot that falls at one push may recover a larger one that makes it step sooner), and a
bisection reads one push per halving, so one robot's bisected figure may land above a gap
and another's below it; a count over a fixed grid compares two robots, or two settings,
on the same pushes (``docs/your_robot.md``).
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
import sys

from mpc_walking.core.errors import ConfigError
from mpc_walking.sim.push_trials import (
    capturability_scale,
    Controller,
    DIRECTIONS,
    MAIN_DIRECTIONS,
    PHASES,
    push_run,
    push_time,
    PushCase,
    robot_variant,
)
from mpc_walking.sim.robot_profile import load_robot, RobotProfile
from mpc_walking.sim.robustness import controller_setup, parse_overrides

SHARES = tuple(round(0.20 + 0.03 * k, 2) for k in range(16))
"""The pushes, as a share of m sqrt(g h): the CoM velocity given, in sqrt(g h) [-]."""


@dataclass(frozen=True)
class ShareRun:
    """
    One push of the grid.

    :param direction: a key of ``push_trials.DIRECTIONS``.
    :param phase: one of ``push_trials.PHASES``.
    :param share: its size over m sqrt(g h) [-].
    :param recovered: whether the robot recovered.
    :param unsafe_commands: joint commands NaN or out of the limits in the run (must be 0).
    """

    direction: str
    phase: str
    share: float
    recovered: bool
    unsafe_commands: int


@dataclass(frozen=True)
class _Job:
    case: PushCase
    share: float
    impulse: float
    at: float


def _run(job: _Job) -> ShareRun:
    ok, log = push_run(job.case, job.impulse, job.at)
    return ShareRun(job.case.direction, job.case.phase, job.share, ok,
                    log.non_finite_commands + log.out_of_limit_commands)


def share_grid(profile: RobotProfile, controller: Controller, directions: tuple[str, ...],
               at_com: bool, jobs: int, shares: tuple[float, ...] = SHARES,
               phases: tuple[str, ...] = PHASES) -> list[ShareRun]:
    """
    Push the robot with every share, in each direction and phase.

    :param profile: the robot (its URDF and nominal simulated servos).
    :param controller: its controller.
    :param directions: keys of ``push_trials.DIRECTIONS``.
    :param at_com: push through the whole robot's CoM rather than at the torso's.
    :param jobs: parallel processes.
    :param shares: the pushes over m sqrt(g h) [-].
    :param phases: some of ``push_trials.PHASES``.
    :return: one run per push, in the order direction, phase, share.
    """
    scale = capturability_scale(profile)
    at = {phase: push_time(phase, controller.setup, profile.sim, profile.urdf)
          for phase in phases}
    work = [_Job(PushCase(direction, phase, controller, profile.sim, profile.urdf,
                          at_com=at_com), share, share * scale, at[phase])
            for direction in directions for phase in phases for share in shares]
    with ProcessPoolExecutor(max(1, jobs)) as pool:
        return list(pool.map(_run, work))


def report(runs: list[ShareRun], directions: tuple[str, ...],
           phases: tuple[str, ...] = PHASES) -> list[str]:
    """
    Return the table's lines: per direction and phase the pushes recovered and how many.

    :param runs: the grid's runs.
    :param directions: the rows, in order.
    :param phases: the columns, in order.
    :return: the lines, the totals last.
    """
    lines = [f'{"direction":15s}' + ''.join(f'{p:>30s}' for p in phases)]
    for direction in directions:
        cells = []
        for phase in phases:
            mine = [r for r in runs if (r.direction, r.phase) == (direction, phase)]
            marks = ''.join('o' if r.recovered else '.' for r in mine)
            fell = next((f'{r.share:.2f}' for r in mine if not r.recovered), '-')
            cells.append(f'{marks} {sum(r.recovered for r in mine):2d} {fell:>4s}')
        lines.append(f'{direction:15s}' + ''.join(f'{c:>30s}' for c in cells))
    for phase in phases:
        mine = [r for r in runs if r.phase == phase]
        lines.append(f'{phase}: {sum(r.recovered for r in mine)} of {len(mine)} recovered')
    lines.append(f'all: {sum(r.recovered for r in runs)} of {len(runs)} recovered; '
                 f'runs with a NaN or out-of-limit joint command: '
                 f'{sum(r.unsafe_commands > 0 for r in runs)}')
    return lines


def main(argv: list[str] | None = None) -> int:
    """
    Run the grid and print it.

    :param argv: arguments (default: sys.argv).
    :return: 0 when no run produced a NaN or out-of-limit joint command.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--robot', default=None,
                        help='a params file or a name in config/robots (default: the OP3-like '
                        'robot, shipped defaults)')
    parser.add_argument('--at-com', action='store_true',
                        help="push through the whole robot's CoM, not at the torso's")
    parser.add_argument('--quick', action='store_true', help='the 4 main directions only')
    parser.add_argument('--set', action='append', default=[], metavar='FIELD=VALUE',
                        help='change a controller field, e.g. mpc.recovery_footstep_weight=2')
    parser.add_argument('--jobs', type=int, default=2, help='parallel processes')
    args = parser.parse_args(argv)
    try:
        profile = load_robot(args.robot)
        base = robot_variant(profile)
        setup = controller_setup(parse_overrides(args.set), base.setup)
    except (ConfigError, ValueError) as error:
        parser.error(str(error))
    directions = MAIN_DIRECTIONS if args.quick else tuple(DIRECTIONS)
    runs = share_grid(profile, Controller(base.name, setup), directions, args.at_com,
                      args.jobs)
    where = "through the robot's CoM" if args.at_com else "at the torso's CoM"
    print(f'robot {profile.name}: 0.1 s pushes {where}, {SHARES[0]:.2f} to {SHARES[-1]:.2f} '
          f'of m sqrt(g h) = {capturability_scale(profile):.2f} N s by '
          f'{SHARES[1] - SHARES[0]:.2f}; recovered o, fallen .; then the count and the first '
          f'share that fell' + (f'; {" ".join(args.set)}' if args.set else ''))
    print('\n'.join(report(runs, directions)))
    return 0 if all(r.unsafe_commands == 0 for r in runs) else 1


if __name__ == '__main__':
    sys.exit(main())

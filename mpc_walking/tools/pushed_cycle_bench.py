"""
The planner's cycle time on pushed states it cannot hold: shares of the correction tried.

Usage: ``python -m mpc_walking.tools.pushed_cycle_bench [--phases 15]``. Walks the shipped
gait at 0.1 m/s, and at each of ``--phases`` successive samples of a gait cycle gives a copy
of the planner a measured CoM moving 0.3, 0.6 or 1 m/s sideways off its own; times the
cycle that follows, once with the planner's correction shares (``CORRECTION_SHARES``) and
once softened at once (no shares), and prints the slowest and the median cycle of each, and
what the plans were. One core, the planner alone (no ROS).
"""

from __future__ import annotations

import argparse
from collections import Counter
import copy
import statistics
import sys
import time

from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.planning.planner import CORRECTION_SHARES, WalkPlanner
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.tools.analysis import standing_feet
import numpy as np

WALK = VelocityCommand(0.1)
PUSHES = (0.3, 0.6, 1.0)
"""The measured CoM velocity off the plan's, sideways [m/s]."""
WARM_UP = 15
"""MPC cycles walked before the first pushed state (the gait periodic by then)."""


def pushed_cycles(shares: tuple[float, ...], phases: int) -> tuple[list[float], Counter[str]]:
    """
    Return the times of the pushed cycles [s] and how many plans had each status.

    :param shares: the planner's correction shares (empty: softened at once).
    :param phases: the successive samples pushed at.
    :return: the cycle times and the plans' statuses, counted.
    """
    walker = WalkPlanner(ROBOT_GAIT, *standing_feet(ROBOT_GAIT), correction_shares=shares)
    for _ in range(WARM_UP):
        walker.step(WALK)
    times, statuses = [], Counter[str]()
    for _ in range(phases):
        for push in PUSHES:
            planner = copy.deepcopy(walker)
            state = planner.com_state
            planner.correct_com(state[0], 1.0, state[1] + np.array([0.0, -push]), 1.0)
            start = time.perf_counter()
            plan = planner.step(WALK)
            times.append(time.perf_counter() - start)
            statuses[plan.status.value] += 1
        walker.step(WALK)
    return times, statuses


def main(argv: list[str] | None = None) -> int:
    """
    Command-line entry point.

    :param argv: arguments (default: sys.argv).
    :return: process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--phases', type=int, default=15, help='samples pushed at')
    args = parser.parse_args(argv)
    for name, shares in (('shares ' + ', '.join(map(str, CORRECTION_SHARES)),
                          CORRECTION_SHARES), ('softened at once', ())):
        times, statuses = pushed_cycles(shares, args.phases)
        plans = ', '.join(f'{count} {status}' for status, count in sorted(statuses.items()))
        print(f'{name:22s} {len(times)} pushed cycles: slowest {1e3 * max(times):.1f} ms, '
              f'median {1e3 * statistics.median(times):.1f} ms ({plans})')
    return 0


if __name__ == '__main__':
    sys.exit(main())

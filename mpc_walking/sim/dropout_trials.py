"""
The plans stop mid-walk (a planner that died): leg_ik lands the step, closes its stance.

Usage: ``python -m mpc_walking.sim.dropout_trials [--set FIELD=VALUE]``. Walks on the
simulated robot under a few commands, the plans stop reaching the legs at several phases of
the gait, and for each run prints whether it fell, how far the final stance is from the
standing one (the feet's placement relative to each other), the largest foot slip and the
time until standing.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from functools import partial
import sys

from mpc_walking.core.geometry import rotate_planar, wrap_angle
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.metrics import max_slip
from mpc_walking.sim.robustness import controller_setup, parse_overrides
from mpc_walking.sim.schedule import constant
from mpc_walking.sim.walking_loop import WalkingLoop
import numpy as np

COMMANDS = {
    'forward 0.1': VelocityCommand(0.1, 0.0, 0.0),
    'backward 0.08': VelocityCommand(-0.08, 0.0, 0.0),
    'left 0.05': VelocityCommand(0.0, 0.05, 0.0),
    'turn 0.3': VelocityCommand(0.0, 0.0, 0.3),
    'mixed': VelocityCommand(0.08, -0.04, 0.2),
}
DROPOUTS = (6.0, 6.13, 6.27, 6.41)
"""Times the plans stop [s]: spread over one step of the shipped gait."""
RUN_TIME = 13.0


def run_dropout(case: tuple[str, float], overrides: tuple[tuple[str, float], ...] = ()
                ) -> tuple[str, float, float | None, float, float, float]:
    """
    Walk, stop the plans, and measure the return to standing.

    :param case: command name, dropout time [s].
    :param overrides: controller fields changed from the shipped ones (a sweep).
    :return: (command, dropout, fell at, stance error [m], max slip [m], standing after [s]).
    """
    name, dropout = case
    loop = WalkingLoop(controller_setup(overrides), SimConfig())
    schedule = constant(COMMANDS[name], RUN_TIME, settle=3.0)
    log = loop.run(schedule, plans_until=dropout)
    truth = loop.sim.ground_truth()
    left, right = truth.soles['left'][:2], truth.soles['right'][:2]
    yaw = truth.sole_yaws['left']
    relative = rotate_planar(-yaw, right - left)
    stance = loop.setup.stance_width
    error = float(np.hypot(relative[0], relative[1] + stance))
    error = max(error, abs(wrap_angle(truth.sole_yaws['right'] - yaw)) * stance)
    standing = [t for t, s in zip(log.time, log.states) if t > dropout and s == 'standing']
    return (name, dropout, log.fell_at, error, max_slip(log),
            standing[0] - dropout if standing else float('nan'))


def main(argv: list[str] | None = None) -> int:
    """
    Run every command and dropout time and print the table.

    :param argv: arguments (default: sys.argv).
    :return: 0 when none fell.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--jobs', type=int, default=2, help='parallel processes')
    parser.add_argument('--set', action='append', default=[], metavar='FIELD=VALUE',
                        help='change a controller field, e.g. legs.supervisor.plan_timeout=1.5')
    args = parser.parse_args(argv)
    try:
        overrides = parse_overrides(args.set)
    except ValueError as wrong:
        parser.error(str(wrong))
    cases = [(name, t) for name in COMMANDS for t in DROPOUTS]
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        results = list(pool.map(partial(run_dropout, overrides=overrides), cases))
    print(f'{"command":16s} {"plans stop":>10s} {"fell":>6s} {"stance err":>10s} '
          f'{"slip":>6s} {"standing":>9s}')
    print(f'{"":16s} {"[s]":>10s} {"[s]":>6s} {"[mm]":>10s} {"[mm]":>6s} {"after [s]":>9s}')
    for name, dropout, fell, error, slip, after in results:
        print(f'{name:16s} {dropout:10.2f} {"-" if fell is None else f"{fell:.1f}":>6s} '
              f'{1000 * error:10.1f} {1000 * slip:6.1f} {after:9.2f}')
    return 0 if all(r[2] is None for r in results) else 1


if __name__ == '__main__':
    sys.exit(main())

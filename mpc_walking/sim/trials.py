"""
The walking trials: the controller on the simulated robot, nominal and varied, one table.

Usage: ``python -m mpc_walking.sim.trials [--only NAME ...] [--held-out] [--jobs N]
[--set FIELD=VALUE]``
(``make trials``). Each scenario runs the in-process walking loop (the nodes' core objects
on their schedule, the physics at 1 kHz, faster than real time) and prints one row: fell or
not, the worst settled velocity error against the command, heading drift while walking
straight, max torso tilt, max foot slip, share of joint targets clipped by the limiter, the
estimator's CoM error against the ground truth, whether stops end standing still. Then each
segment of the nominal schedule. ``--held-out`` adds the schedules kept aside from all
tuning (random commands, fixed seeds).
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from functools import partial
import math
import random
import sys
from typing import Any

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.sim.metrics import evaluate, TrialResult
from mpc_walking.sim.plots import summary_lines
from mpc_walking.sim.robot_profile import load_robot
from mpc_walking.sim.robustness import controller_setup, parse_overrides
from mpc_walking.sim.schedule import constant, OMNIDIRECTIONAL, Schedule, Segment
from mpc_walking.sim.walking_loop import WalkingLoop


@dataclass(frozen=True)
class Scenario:
    """
    One trial.

    :param name: its name in the table.
    :param schedule: the commands.
    :param sim: simulator variations (SimConfig fields).
    """

    name: str
    schedule: Schedule
    sim: dict[str, Any] = field(default_factory=dict)


def random_schedule(seed: int, duration: float = 60.0) -> Schedule:
    """
    Return a schedule of random commands within the shipped limits, 4-8 s each.

    :param seed: the random seed.
    :param duration: total time [s].
    :return: the schedule (standing for its first 3 s).
    """
    rng = random.Random(seed)
    segments = [Segment(0.0, VelocityCommand(0.0, 0.0, 0.0), 'stand')]
    t = 3.0
    while t < duration - 4.0:
        kind = rng.choice(('forward', 'lateral', 'turn', 'mixed', 'stop'))
        forward = rng.uniform(-0.08, 0.1) if kind in ('forward', 'mixed') else 0.0
        lateral = rng.uniform(-0.05, 0.05) if kind in ('lateral', 'mixed') else 0.0
        yaw = rng.uniform(-0.3, 0.3) if kind in ('turn', 'mixed') else 0.0
        segments.append(Segment(round(t, 1), VelocityCommand(round(forward, 3),
                                                             round(lateral, 3),
                                                             round(yaw, 3)), kind))
        t += rng.uniform(4.0, 8.0)
    return Schedule(tuple(segments), duration)


VARIATIONS = (
    ('friction 0.6', {'friction': 0.6}),
    ('servo gain -30 %', {'servo_gain_scale': 0.7}),
    ('servo gain +30 %', {'servo_gain_scale': 1.3}),
    ('latency 10 ms', {'command_latency': 0.01}),
    ('gyro noise + bias', {'gyro_noise': 0.02, 'gyro_bias': 0.01}),
    ('payload 0.3 kg', {'payload_mass': 0.3}),
    ('floor tilt +2 deg', {'floor_tilt': math.radians(2.0)}),
    ('floor tilt -2 deg', {'floor_tilt': -math.radians(2.0)}),
)
SCENARIOS = (
    Scenario('omnidirectional', OMNIDIRECTIONAL),
    *(Scenario(f'omni, {name}', OMNIDIRECTIONAL, sim) for name, sim in VARIATIONS),
    Scenario('forward 0.1 m/s', constant(VelocityCommand(0.1, 0.0, 0.0), 15.0)),
    Scenario('backward 0.1 m/s', constant(VelocityCommand(-0.1, 0.0, 0.0), 15.0)),
)
HELD_OUT = (
    Scenario('held out: random 1', random_schedule(101)),
    Scenario('held out: random 2', random_schedule(202)),
    Scenario('held out: random, friction 0.6, gain -30 %', random_schedule(303),
             {'friction': 0.6, 'servo_gain_scale': 0.7}),
    Scenario('held out: random 4', random_schedule(404)),
    Scenario('held out: random 5, latency, payload', random_schedule(505),
             {'command_latency': 0.01, 'payload_mass': 0.3}),
)


def run_scenario(scenario: Scenario, overrides: tuple[tuple[str, float], ...] = (),
                 robot: str | None = None) -> TrialResult:
    """
    Run one trial.

    :param scenario: the trial.
    :param overrides: controller fields changed from the shipped ones (a sweep; see
        :func:`mpc_walking.sim.robustness.controller_setup`).
    :param robot: the robot's params file or name (None: the OP3-like robot as shipped).
    :return: its metrics.
    """
    profile = load_robot(robot)
    loop = WalkingLoop(controller_setup(overrides, profile.controller_setup()),
                       profile.sim.with_changes(**scenario.sim), profile.urdf)
    return evaluate(loop.run(scenario.schedule), scenario.schedule)


HEADER = (f'{"scenario":44s} {"fell":>6s} {"v err":>6s} {"drift":>6s} {"tilt":>5s} '
          f'{"slip":>5s} {"clip":>5s} {"est":>5s} {"still":>5s}\n'
          f'{"":44s} {"[s]":>6s} {"[%]":>6s} {"[°/10s]":>6s} {"[°]":>5s} {"[mm]":>5s} '
          f'{"[%]":>5s} {"[mm]":>5s}')


def row(name: str, result: TrialResult) -> str:
    """
    Return one table row.

    :param name: the scenario.
    :param result: its metrics.
    :return: the row.
    """
    fell = '-' if result.fell_at is None else f'{result.fell_at:.1f}'
    estimate = 1000.0 * float(max(result.estimate_error))
    return (f'{name:44s} {fell:>6s} {100 * result.worst_velocity_error():6.1f} '
            f'{result.heading_drift:6.2f} {result.max_tilt:5.1f} {1000 * result.max_slip:5.1f} '
            f'{100 * result.clipped_share:5.2f} {estimate:5.2f} '
            f'{str(result.stops_end_still):>5s}')


def main(argv: list[str] | None = None) -> int:
    """
    Run the trials and print the table.

    :param argv: arguments (default: sys.argv).
    :return: 0 when no scenario fell, 1 otherwise.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--only', nargs='*', default=None,
                        help='run the scenarios whose name contains one of these')
    parser.add_argument('--held-out', action='store_true',
                        help='also run the held-out schedules')
    parser.add_argument('--jobs', type=int, default=2, help='parallel processes')
    parser.add_argument('--robot', default=None,
                        help='a robot params file, or a name in config/robots (default: the '
                             'OP3-like robot as shipped)')
    parser.add_argument('--set', action='append', default=[], metavar='FIELD=VALUE',
                        help='change a controller field, e.g. legs.com_gain=0.1 (a sweep)')
    args = parser.parse_args(argv)
    try:
        overrides = parse_overrides(args.set)
        robot = load_robot(args.robot)
    except (ValueError, ConfigError) as error:
        parser.error(str(error))
    print(f'robot: {robot.name} ({robot.urdf.name})')
    scenarios = list(SCENARIOS) + (list(HELD_OUT) if args.held_out else [])
    if args.only:
        scenarios = [s for s in scenarios if any(word in s.name for word in args.only)]
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        run = partial(run_scenario, overrides=overrides, robot=args.robot)
        results = list(pool.map(run, scenarios))
    print(HEADER)
    for scenario, result in zip(scenarios, results):
        print(row(scenario.name, result))
    for scenario, result in zip(scenarios, results):
        if scenario.name == 'omnidirectional':
            print('\nnominal schedule, per segment (forward, lateral, yaw rate):')
            print('\n'.join(summary_lines(result)))
    return 0 if all(r.fell_at is None for r in results) else 1


if __name__ == '__main__':
    sys.exit(main())

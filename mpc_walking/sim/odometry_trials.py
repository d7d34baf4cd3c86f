"""
The walking odometry against the simulator's ground truth.

Usage: ``python -m mpc_walking.sim.odometry_trials [--jobs N] [--bias-seeds SEED...]``.
Runs the 60 s
omnidirectional schedule and 5 minutes of random commands (also with a gyro bias) on the
simulated robot, feeds
:class:`~mpc_walking.core.estimation.leg_odometry.LegOdometry` (with and without the IMU
yaw) the state estimate every servo period, and prints the final drift: position error
per metre walked and heading error per radian turned, against the torso's true pose in
the same start frame. ``--bias-seeds`` instead walks the 300 s random schedule of each
seed with a gyro bias of +2 and -2 mrad/s and prints whether and when it fell.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
import sys

from mpc_walking.core.estimation.leg_odometry import LegOdometry, OdometryPose
from mpc_walking.core.estimation.state_estimator import StateEstimator
from mpc_walking.core.geometry import rotate_planar, wrap_angle
from mpc_walking.core.walk_types import Side
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.schedule import OMNIDIRECTIONAL, Schedule
from mpc_walking.sim.simulator import SensorReading
from mpc_walking.sim.trials import random_schedule
from mpc_walking.sim.walking_loop import ControllerSetup, rpy_of, WalkingLoop
import numpy as np

RANDOM = random_schedule(7, 300.0)
SCHEDULES: dict[str, tuple[Schedule, SimConfig]] = {
    'omnidirectional 60 s': (OMNIDIRECTIONAL, SimConfig()),
    'random commands 300 s': (RANDOM, SimConfig()),
    # A calibrated MEMS gyro's residual bias: the IMU's heading drifts with it.
    'random, gyro bias 2 mrad/s': (RANDOM, SimConfig(gyro_bias=0.002)),
}


Drift = dict[bool, tuple[float, float, float, float]]
"""IMU yaw or not -> (distance walked [m], position error [m], turned [rad], yaw error
[rad])."""

SLIP = 0.02
"""A stance foot turning more than this on the floor during its stance slipped [rad]."""


def run(name: str) -> tuple[str, Drift, bool, list[float]]:
    """
    Walk one schedule and return the odometry's drift with and without the IMU yaw.

    :param name: a key of :data:`SCHEDULES`.
    :return: the name, the drift, whether the robot fell, and the true yaw slip of every
        stance [rad].
    """
    drift, fell, slips = drift_over(*SCHEDULES[name])
    return name, drift, fell, slips


def drift_over(schedule: Schedule, sim: SimConfig | None = None
               ) -> tuple[Drift, bool, list[float]]:
    """
    Walk a schedule on the simulated robot and return the odometry's drift.

    The ground truth also says how far each stance foot turned on the floor during its
    stance (from the odometry's support change to the next): what the legs cannot see.

    :param schedule: the commands.
    :param sim: the simulated robot (default: nominal).
    :return: the drift, whether the robot fell, the true yaw slip of every stance [rad].
    """
    loop = WalkingLoop(ControllerSetup(), sim or SimConfig())
    estimator = StateEstimator(loop.model)
    odometries = {True: LegOdometry(True), False: LegOdometry(False)}
    last: dict[bool, OdometryPose] = {}
    start: list[tuple[np.ndarray, float]] = []
    slips: list[float] = []
    stance: list[tuple[Side, float]] = []

    def on_tick(now: float, reading: SensorReading) -> None:
        estimate = estimator.estimate(dict(zip(reading.joint_names, reading.positions)),
                                      dict(zip(reading.joint_names, reading.velocities)),
                                      reading.orientation, reading.angular_velocity)
        if estimate is None:
            return
        if not start:
            truth = loop.sim.ground_truth()
            start.append((truth.base_position[:2].copy(),
                          float(rpy_of(truth.base_orientation)[2])))
        for use_imu, odometry in odometries.items():
            last[use_imu] = odometry.update(now, estimate)
        if not stance or estimate.support is not stance[-1][0]:
            yaws = loop.sim.ground_truth().sole_yaws
            if stance:
                side = stance[-1][0]
                slips.append(wrap_angle(yaws[side.name.lower()] - stance[-1][1]))
            stance.append((estimate.support, yaws[estimate.support.name.lower()]))

    log = loop.run(schedule, on_tick=on_tick)
    truth = loop.sim.ground_truth()
    origin, heading = start[0]
    true_position = rotate_planar(-heading, truth.base_position[:2] - origin)
    true_yaw = wrap_angle(float(rpy_of(truth.base_orientation)[2]) - heading)
    result = {}
    for use_imu, pose in last.items():
        error = float(np.hypot(*(pose.position[:2] - true_position)))
        result[use_imu] = (pose.distance, error, pose.turned,
                           abs(wrap_angle(pose.yaw - true_yaw)))
    return result, log.fell_at is not None, slips


GYRO_BIAS = 0.002
"""The calibrated MEMS gyro's residual bias of the bias rows [rad/s]."""


def walk_with_bias(job: tuple[int, float]) -> tuple[int, float, float | None]:
    """
    Walk one seed's 300 s random schedule with a gyro bias.

    :param job: the schedule's seed and the bias [rad/s].
    :return: the seed, the bias and when the robot fell (None: it did not).
    """
    seed, bias = job
    log = WalkingLoop(ControllerSetup(), SimConfig(gyro_bias=bias)).run(
        random_schedule(seed, 300.0))
    return seed, bias, log.fell_at


def main(argv: list[str] | None = None) -> int:
    """
    Run the schedules and print the drift table.

    :param argv: arguments (default: sys.argv).
    :return: 0 when no run fell.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--jobs', type=int, default=2, help='parallel processes')
    parser.add_argument('--bias-seeds', type=int, nargs='+', metavar='SEED',
                        help="only walk these seeds' 300 s random schedules with a gyro bias "
                        f'of +-{GYRO_BIAS} rad/s')
    args = parser.parse_args(argv)
    if args.bias_seeds:
        jobs = [(seed, sign * GYRO_BIAS) for seed in args.bias_seeds for sign in (1.0, -1.0)]
        with ProcessPoolExecutor(max(1, args.jobs)) as pool:
            walks = list(pool.map(walk_with_bias, jobs))
        print('300 s random schedules with a gyro bias (x, y and z) [rad/s]')
        for seed, bias, fell_at in walks:
            outcome = 'walks' if fell_at is None else f'falls at {fell_at:.1f} s'
            print(f'seed {seed:4d}  bias {bias:+.3f}  {outcome}')
        return 0 if all(fell_at is None for _, _, fell_at in walks) else 1
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        rows = list(pool.map(run, SCHEDULES))
    print(f'{"schedule":26s} {"yaw from":>9s} {"walked":>7s} {"pos err":>8s} {"drift":>7s} '
          f'{"turned":>7s} {"yaw err":>8s} {"drift":>7s}')
    print(f'{"":26s} {"":>9s} {"[m]":>7s} {"[m]":>8s} {"[%]":>7s} {"[rad]":>7s} '
          f'{"[rad]":>8s} {"[%]":>7s}')
    for name, result, fell, _ in rows:
        for use_imu in (True, False):
            distance, error, turned, yaw_error = result[use_imu]
            print(f'{name:26s} {"IMU" if use_imu else "steps":>9s} {distance:7.2f} '
                  f'{error:8.3f} {100 * error / max(distance, 1e-9):7.1f} {turned:7.2f} '
                  f'{yaw_error:8.3f} {100 * yaw_error / max(turned, 1e-9):7.1f}'
                  + ('  FELL' if fell else ''))
    print(f'\nstance feet turning on the floor (ground truth; the legs cannot see it), '
          f'slipped = more than {SLIP} rad in one stance')
    print(f'{"schedule":26s} {"stances":>8s} {"slipped":>8s} {"their sum":>10s} '
          f'{"all stances":>12s}')
    for name, _, _, slips in rows:
        slipped = [slip for slip in slips if abs(slip) > SLIP]
        print(f'{name:26s} {len(slips):8d} {len(slipped):8d} {sum(slipped):10.3f} '
              f'{sum(slips):12.3f}')
    return 0 if not any(fell for _, _, fell, _ in rows) else 1


if __name__ == '__main__':
    sys.exit(main())

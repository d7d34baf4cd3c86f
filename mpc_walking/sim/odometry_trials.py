"""
The walking odometry against the simulator's ground truth.

Usage: ``python -m mpc_walking.sim.odometry_trials [--jobs N]``. Runs the 60 s
omnidirectional schedule and 5 minutes of random commands on the simulated robot, feeds
:class:`~mpc_walking.core.estimation.leg_odometry.LegOdometry` (with and without the IMU
yaw) the state estimate every servo period, and prints the final drift: position error
per metre walked and heading error per radian turned, against the torso's true pose in
the same start frame.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
import sys

from mpc_walking.core.estimation.leg_odometry import LegOdometry, OdometryPose
from mpc_walking.core.estimation.state_estimator import StateEstimator
from mpc_walking.core.geometry import rotate_planar, wrap_angle
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.schedule import OMNIDIRECTIONAL, Schedule
from mpc_walking.sim.simulator import SensorReading
from mpc_walking.sim.trials import random_schedule
from mpc_walking.sim.walking_loop import ControllerSetup, rpy_of, WalkingLoop
import numpy as np

SCHEDULES = {'omnidirectional 60 s': OMNIDIRECTIONAL,
             'random commands 300 s': random_schedule(7, 300.0)}


Drift = dict[bool, tuple[float, float, float, float]]
"""IMU yaw or not -> (distance walked [m], position error [m], turned [rad], yaw error
[rad])."""


def run(name: str) -> tuple[str, Drift, bool]:
    """
    Walk one schedule and return the odometry's drift with and without the IMU yaw.

    :param name: a key of :data:`SCHEDULES`.
    :return: the name, the drift, and whether the robot fell.
    """
    drift, fell = drift_over(SCHEDULES[name])
    return name, drift, fell


def drift_over(schedule: Schedule) -> tuple[Drift, bool]:
    """
    Walk a schedule on the simulated robot and return the odometry's drift.

    :param schedule: the commands.
    :return: the drift, and whether the robot fell.
    """
    loop = WalkingLoop(ControllerSetup(), SimConfig())
    estimator = StateEstimator(loop.model)
    odometries = {True: LegOdometry(True), False: LegOdometry(False)}
    last: dict[bool, OdometryPose] = {}
    start: list[tuple[np.ndarray, float]] = []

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
    return result, log.fell_at is not None


def main(argv: list[str] | None = None) -> int:
    """
    Run the schedules and print the drift table.

    :param argv: arguments (default: sys.argv).
    :return: 0 when no run fell.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--jobs', type=int, default=2, help='parallel processes')
    args = parser.parse_args(argv)
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        rows = list(pool.map(run, SCHEDULES))
    print(f'{"schedule":24s} {"yaw from":>9s} {"walked":>7s} {"pos err":>8s} {"drift":>7s} '
          f'{"turned":>7s} {"yaw err":>8s} {"drift":>7s}')
    print(f'{"":24s} {"":>9s} {"[m]":>7s} {"[m]":>8s} {"[%]":>7s} {"[rad]":>7s} '
          f'{"[rad]":>8s} {"[%]":>7s}')
    for name, result, fell in rows:
        for use_imu in (True, False):
            distance, error, turned, yaw_error = result[use_imu]
            print(f'{name:24s} {"IMU" if use_imu else "steps":>9s} {distance:7.2f} '
                  f'{error:8.3f} {100 * error / max(distance, 1e-9):7.1f} {turned:7.2f} '
                  f'{yaw_error:8.3f} {100 * yaw_error / max(turned, 1e-9):7.1f}'
                  + ('  FELL' if fell else ''))
    return 0 if not any(fell for _, _, fell in rows) else 1


if __name__ == '__main__':
    sys.exit(main())

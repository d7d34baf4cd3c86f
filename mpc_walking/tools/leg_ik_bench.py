"""
Benchmark of the leg_ik path (figures for docs/timing.md, not a test).

Usage: ``python -m mpc_walking.tools.leg_ik_bench [--seconds 5]``. Prints:

- plan sampling + pelvis-from-CoM + both legs' IK per servo cycle {median, p99} [us], on
  plans of the core planner walking forward, sideways and turning;
- the leg_ik node's command period error {p50, p99} at 200 Hz and 500 Hz on the wall clock
  (commands timed where a subscriber in the same process receives them);
- the process's peak resident memory.
"""

from __future__ import annotations

import argparse
import random
import resource
import sys
import time

from mpc_walking.core.legs.sampler import SamplerConfig, TrajectorySampler
from mpc_walking.core.legs.whole_body import WholeBodyIk
from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.trajectory import WalkTrajectory
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.ros import qos
from mpc_walking.ros.lean_executor import LeanExecutor
from mpc_walking.ros.leg_ik_node import LegIkNode
from mpc_walking.ros.node_settings import RobotSettings
from mpc_walking.ros.robot_description import robot_description_path, robot_model
from mpc_walking.tools.analysis import standing_feet
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.utilities import try_shutdown
from trajectory_msgs.msg import JointTrajectory


def _trajectories(cycles: int) -> list[WalkTrajectory]:
    config = ROBOT_GAIT
    planner = WalkPlanner(config, *standing_feet(config))
    commands = (VelocityCommand(0.2, 0.0, 0.0), VelocityCommand(0.0, 0.15, 0.0),
                VelocityCommand(0.1, 0.0, 0.4))
    return [planner.step(commands[(k // 30) % len(commands)]).trajectory
            for k in range(cycles)]


def ik_cycle_times(servo_rate: float = 200.0) -> list[float]:
    """
    Time sampling + whole-body IK per servo cycle on recorded plans.

    :param servo_rate: servo rate [Hz].
    :return: per-cycle times [s].

    The trajectories come straight from the core planner: the same objects leg_ik gets
    from the plan messages.
    """
    model = robot_model(RobotSettings())
    solver, sampler = WholeBodyIk(model), TrajectorySampler(SamplerConfig())
    times = []
    dt = 1.0 / servo_rate
    for trajectory in _trajectories(90):
        sampler.set_trajectory(trajectory, trajectory.start)
        for k in range(round(0.1 / dt)):
            start = time.perf_counter()
            targets = sampler.sample(trajectory.start + k * dt)
            if targets is None:
                raise RuntimeError('the sampler has no trajectory')
            solver.solve(targets)
            times.append(time.perf_counter() - start)
    return times


def period_errors(rate: float, seconds: float) -> list[float]:
    """
    Run the node on the wall clock and measure its command periods' error.

    :param rate: servo rate [Hz].
    :param seconds: measuring time [s].
    :return: |period - 1/rate| per command [s].
    """
    context = Context()
    rclpy.init(context=context, domain_id=random.randint(1, 101))
    node = LegIkNode(context=context, parameter_overrides=[
        Parameter('servo_rate_hz', value=rate), Parameter('startup_wait', value=0.0),
        Parameter('robot_description_file', value=str(robot_description_path('')))])
    helper = rclpy.create_node('bench_helper', context=context)
    arrivals: list[float] = []
    helper.create_subscription(JointTrajectory, 'joint_trajectory',
                               lambda _: arrivals.append(time.perf_counter()), qos.JOINT_COMMAND)
    executor = LeanExecutor(context=context)   # the one the node runs on
    executor.add_node(node)
    executor.add_node(helper)
    end = time.perf_counter() + seconds + 0.5
    while time.perf_counter() < end:
        executor.spin_once(timeout_sec=0.01)
    executor.shutdown()
    node.destroy_node()
    helper.destroy_node()
    try_shutdown(context=context)
    periods = np.diff(np.array(arrivals)[round(0.5 * rate):])
    return list(np.abs(periods - 1.0 / rate))


def main(argv: list[str] | None = None) -> int:
    """
    Command-line entry point.

    :param argv: arguments (default: sys.argv).
    :return: process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=5.0, help='per servo rate')
    args = parser.parse_args(argv)
    cycle = np.array(ik_cycle_times()) * 1e6
    print(f'sampling + pelvis-from-CoM + both legs IK per cycle [us] ({len(cycle)} cycles): '
          f'median {np.median(cycle):.1f}, p99 {np.percentile(cycle, 99):.1f}')
    for rate in (200.0, 500.0):
        errors = np.array(period_errors(rate, args.seconds)) * 1e3
        print(f'leg_ik at {rate:g} Hz: command period error [ms] p50 '
              f'{np.percentile(errors, 50):.3f}, p99 {np.percentile(errors, 99):.3f} '
              f'({len(errors)} periods)')
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f'peak resident memory: {peak:.0f} MiB (this process: node, helper, executor)')
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""
Benchmark of the walk_planner node (figures for docs/timing.md, not a test).

Usage: ``python -m mpc_walking.tools.planner_node_bench [--minutes 10]``. Prints:

- cmd_vel-to-first-plan latency on the wall clock (the node on real time, a Twist sent at a
  random phase of its 10 Hz timer, until the first walking plan arrives);
- the node's cycle time {median, p99}: its timer callback from the clock read to the last
  publish, conversions and publishing included;
- deadline misses over the given minutes of simulated walking (sim time, as fast as it goes,
  an omnidirectional command changing every 5 s), without and with a subscriber to the
  markers (built only for one);
- the process's peak resident memory.
"""

from __future__ import annotations

import argparse
import random
import resource
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, Vector3
from mpc_walking.harness.ros_graph import RosHarness
from mpc_walking.ros import qos
from mpc_walking.ros.robot_description import robot_description_path
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.utilities import try_shutdown
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

_COMMANDS = ((0.2, 0.0, 0.0), (0.0, 0.15, 0.0), (0.1, 0.0, 0.4), (-0.1, 0.0, 0.0),
             (0.15, -0.1, -0.3), (0.0, 0.0, 0.0))


def _twist(x: float, y: float, yaw: float) -> Twist:
    return Twist(linear=Vector3(x=x, y=y), angular=Vector3(z=yaw))


def latency(trials: int) -> list[float]:
    """
    Measure cmd_vel-to-first-walking-plan latency on the wall clock.

    :param trials: number of start-ups measured.
    :return: latencies [s].
    """
    results = []
    for _ in range(trials):
        context = Context()
        rclpy.init(context=context, domain_id=random.randint(1, 101))
        node = WalkPlannerNode(context=context, parameter_overrides=[Parameter(
            'robot_description_file', value=str(robot_description_path('')))])
        helper = rclpy.create_node('bench_helper', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        executor.add_node(helper)
        arrivals: list[tuple[float, MultiDOFJointTrajectory]] = []

        def arrived(msg: MultiDOFJointTrajectory,
                    into: list[tuple[float, MultiDOFJointTrajectory]] = arrivals) -> None:
            into.append((time.perf_counter(), msg))

        helper.create_subscription(MultiDOFJointTrajectory, 'walk/footsteps', arrived,
                                   qos.PLAN)
        publisher = helper.create_publisher(Twist, 'cmd_vel', qos.COMMAND)
        end = time.perf_counter() + 0.5 + random.random() * 0.1
        while time.perf_counter() < end:
            executor.spin_once(timeout_sec=0.001)
        sent = time.perf_counter()
        publisher.publish(_twist(0.2, 0.0, 0.0))
        while time.perf_counter() < sent + 1.0:
            executor.spin_once(timeout_sec=0.001)
            walking = [t for t, m in arrivals if t > sent and len(m.points) > 1]
            if walking:
                results.append(walking[0] - sent)
                break
        executor.shutdown()
        node.destroy_node()
        helper.destroy_node()
        try_shutdown(context=context)
    return results


def simulated_walk(minutes: float, markers: bool) -> tuple[WalkPlannerNode, float]:
    """
    Walk for ``minutes`` of sim time as fast as possible.

    :param minutes: simulated duration.
    :param markers: subscribe to walk/markers (RViz open): the node builds them.
    :return: the node (its counters hold the figures) and the wall time taken [s].
    """
    ros = RosHarness(WalkPlannerNode)
    ros.listen('walk/com_trajectory', MultiDOFJointTrajectory)
    ros.listen('walk/footsteps', MultiDOFJointTrajectory)
    ros.listen('/diagnostics', DiagnosticArray, qos.DIAGNOSTICS)
    ros.listen('walk/markers', MarkerArray) if markers else ros.received.setdefault(
        'walk/markers', [])
    ros.wait_for_subscribers('walk/com_trajectory')
    cycles = round(minutes * 600)
    start = time.perf_counter()
    try:
        for k in range(cycles):
            if k % 2 == 0:  # a 5 Hz teleop
                ros.cmd_pub.publish(_twist(*_COMMANDS[(k // 50) % len(_COMMANDS)]))
            ros.tick()
            ros.received['walk/com_trajectory'].clear()
            for topic in ('walk/footsteps', 'walk/markers', '/diagnostics'):
                ros.received[topic].clear()
    finally:
        node = ros.node
        wall = time.perf_counter() - start
        ros.close()
    assert isinstance(node, WalkPlannerNode)
    return node, wall


def main(argv: list[str] | None = None) -> int:
    """
    Command-line entry point.

    :param argv: arguments (default: sys.argv).
    :return: process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--minutes', type=float, default=10.0, help='simulated walking time')
    parser.add_argument('--trials', type=int, default=20, help='latency measurements')
    args = parser.parse_args(argv)
    lat = np.array(latency(args.trials)) * 1e3
    print(f'cmd_vel -> first walking plan latency [ms] ({len(lat)} trials): median '
          f'{np.median(lat):.1f}, max {np.max(lat):.1f} (the timer period is 100 ms)')
    for markers, who in ((False, 'no walk/markers subscriber (a robot)'),
                         (True, 'a walk/markers subscriber (RViz open)')):
        node, wall = simulated_walk(args.minutes, markers)
        counters = node.counters
        cycles = np.array(counters.cycle_history) * 1e3
        print(f'simulated walking, {who}: {args.minutes:g} min ({counters.cycles} cycles) in '
              f'{wall:.1f} s wall, {counters.fallback_plans} fallback plans, '
              f'{counters.deadline_misses} deadline misses')
        print(f'  node cycle time [ms]: median {np.median(cycles):.3f}, p99 '
              f'{np.percentile(cycles, 99):.3f}, max {np.max(cycles):.3f}')
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f'peak resident memory: {peak:.0f} MiB (this process: node, helper, executor)')
    return 0


if __name__ == '__main__':
    sys.exit(main())

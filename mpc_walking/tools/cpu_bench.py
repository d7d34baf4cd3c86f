"""
CPU load of the two nodes walking, each in its own process (figures for docs/timing.md).

Usage: ``python -m mpc_walking.tools.cpu_bench [--seconds 20]``. Starts walk_planner and
leg_ik as processes (``python -m``, the shipped defaults but the URDF file), drives them from
this process with a kinematic robot (joint commands echoed as joint states, an upright IMU,
100 Hz; leg_ik without servo compensation, as for any ideal robot) and, once leg_ik stands,
a 10 Hz cmd_vel walking forward, sideways and turning, and prints each node's CPU time over
the wall time of the measurement (one core = 100 %), read from ``/proc/<pid>/stat``
(Linux), with whether the run was nominal (no fallback plans, no plan refused by leg_ik).
Then, in a walk of its own beside the nodes, two idle lifecycle nodes subscribe to the same
joint states and IMU and run a timer at leg_ik's rate with empty callbacks, one spun by
the nodes' executor, one by rclpy's: what rclpy costs in Python before any work is done.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import os
from pathlib import Path
import random
import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, Vector3
from mpc_walking.harness.kinematic_robot import KinematicRobot
from mpc_walking.ros import qos
from mpc_walking.ros.lean_executor import LeanExecutor
from mpc_walking.ros.robot_description import robot_description_path
from mpc_walking.ros.run import run_node
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import LifecycleNode
from rclpy.utilities import try_shutdown
from sensor_msgs.msg import Imu, JointState

_COMMANDS = ((0.1, 0.0, 0.0), (0.0, 0.05, 0.0), (0.05, 0.0, 0.3))


def _cpu_seconds(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    # utime and stime, fields 14 and 15 of stat(5), after the command name.
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def _stopped(process: subprocess.Popen[bytes]) -> int | None:
    """Return the exit code after SIGINT, or None (killed) when it did not exit in 10 s."""
    try:
        return process.wait(timeout=10.0)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
        return None


def _start(module: str, domain: int, *parameters: str,
           options: tuple[str, ...] = ()) -> subprocess.Popen[bytes]:
    environment = {**os.environ, 'ROS_DOMAIN_ID': str(domain),
                   'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    arguments = ['--ros-args']
    for parameter in parameters:
        arguments += ['-p', parameter]
    return subprocess.Popen([sys.executable, '-m', module, *options, *arguments],
                            env=environment, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)


def _idle_node(rate: float, executor_name: str, args: list[str]) -> None:
    """Spin an idle lifecycle node: leg_ik's sensor subscriptions and timer, no work."""

    def make() -> LifecycleNode:
        node = LifecycleNode(f'idle_{executor_name}')
        node.create_subscription(JointState, 'joint_states', lambda _: None, qos.SENSOR)
        node.create_subscription(Imu, 'imu/data', lambda _: None, qos.SENSOR)
        node.create_timer(1.0 / rate, lambda: None)
        return node

    # Run and stopped as the nodes are, so it exits as cleanly on SIGINT (the bench checks).
    run_node(make, f'idle_{executor_name}', args,
             LeanExecutor if executor_name == 'nodes' else SingleThreadedExecutor)


@dataclass(frozen=True)
class CpuLoad:
    """
    The two nodes' CPU loads over a walk, and whether the walk went as it should.

    :param planner: walk_planner's CPU [% of one core].
    :param legs: leg_ik's.
    :param idle: the idle nodes', by executor (``nodes``: the nodes' LeanExecutor,
        ``rclpy``: rclpy's single-threaded executor).
    :param fallback_plans: walk_planner's plans that were not the QP's optimum (its count).
    :param plans_not_continuous: plans leg_ik refused as not continuing its tracked one.
    """

    planner: float
    legs: float
    idle: dict[str, float]
    fallback_plans: int
    plans_not_continuous: int


def measure(seconds: float, servo_rate: float, odometry_rate: float = 100.0,
            idle: bool = False, compensation: bool = False) -> CpuLoad:
    """
    Walk the two node processes and return their CPU loads.

    :param seconds: measuring time after a 5 s warm-up [s].
    :param servo_rate: leg_ik's servo rate [Hz].
    :param odometry_rate: walk_planner's odometry rate (0: off) [Hz].
    :param idle: also run the two idle nodes (their timers at ``servo_rate``); they take
        CPU from the nodes on a small machine, so the nodes' figures come from other runs.
    :param compensation: leg_ik's servo compensation on, as shipped (see below).
    :return: the loads and the run's health (from the nodes' last diagnostics).
    """
    domain = random.randint(1, 101)
    description = f'robot_description_file:={robot_description_path("")}'
    planner = _start('mpc_walking.ros.walk_planner_node', domain, description,
                     f'odometry_rate:={odometry_rate}')
    # The kinematic robot's joints are where commanded: no servo sag to compensate. With
    # the compensation on (--compensation), it reads the compensation back as joint
    # motion, the planner's state feedback chases it and its plans fall back (every one of
    # 5 runs, docs/timing.md).
    legs = _start('mpc_walking.ros.leg_ik_node', domain, description,
                  f'servo_rate_hz:={servo_rate}',
                  f'servo_compensation:={str(compensation).lower()}')
    idlers = {name: _start('mpc_walking.tools.cpu_bench', domain,
                           options=('--idle-node', name, '--idle-rate', str(servo_rate)))
              for name in (('nodes', 'rclpy') if idle else ())}
    processes = [planner, legs, *idlers.values()]
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    robot = KinematicRobot(context=context)
    commands = robot.create_publisher(Twist, 'cmd_vel', qos.COMMAND)
    start = time.monotonic()

    legs_ready: list[float] = []

    def send() -> None:
        # Walk once leg_ik stands (after its start-up ramp), as an operator would.
        if not legs_ready:
            commands.publish(Twist())
            return
        x, y, yaw = _COMMANDS[int((time.monotonic() - legs_ready[0]) / 5.0) % len(_COMMANDS)]
        commands.publish(Twist(linear=Vector3(x=x, y=y), angular=Vector3(z=yaw)))

    robot.create_timer(0.1, send)
    counts: dict[str, int] = {}

    def read(msg: DiagnosticArray) -> None:
        for status in msg.status:
            for value in status.values:
                if value.key in ('fallback_plans', 'plans_not_continuous'):
                    counts[value.key] = int(value.value)
                if (value.key == 'state' and value.value in ('standing', 'tracking')
                        and not legs_ready):
                    legs_ready.append(time.monotonic())

    robot.create_subscription(DiagnosticArray, '/diagnostics', read, qos.DIAGNOSTICS)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(robot)
    try:
        while time.monotonic() < start + 5.0:
            executor.spin_once(timeout_sec=0.01)
        before = {p.pid: _cpu_seconds(p.pid) for p in processes}
        wall = time.monotonic()
        while time.monotonic() < wall + seconds:
            executor.spin_once(timeout_sec=0.01)
        wall = time.monotonic() - wall
        used = {p.pid: _cpu_seconds(p.pid) - before[p.pid] for p in processes}
    finally:
        for process in processes:
            process.send_signal(signal.SIGINT)
        codes = [_stopped(process) for process in processes]
        executor.shutdown()
        robot.destroy_node()
        try_shutdown(context=context)
    if any(code != 0 for code in codes):
        raise RuntimeError(f'a node exited with {codes} (walk_planner, leg_ik, the idle '
                           'nodes; None: it did not stop within 10 s of SIGINT and was '
                           'killed)')
    return CpuLoad(100.0 * used[planner.pid] / wall, 100.0 * used[legs.pid] / wall,
                   {name: 100.0 * used[p.pid] / wall for name, p in idlers.items()},
                   counts.get('fallback_plans', 0), counts.get('plans_not_continuous', 0))


def main(argv: list[str] | None = None) -> int:
    """
    Command-line entry point.

    :param argv: arguments (default: sys.argv).
    :return: process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=20.0, help='measuring time [s]')
    parser.add_argument('--idle-node', choices=('nodes', 'rclpy'),
                        help='run as the idle node, spun by this executor (the bench does)')
    parser.add_argument('--idle-rate', type=float, default=200.0,
                        help="the idle node's timer rate [Hz]")
    parser.add_argument('--compensation', action='store_true',
                        help="leg_ik's servo compensation on, as shipped (the kinematic robot "
                        'reads it back as joint motion)')
    args, ros_args = parser.parse_known_args(argv)
    if args.idle_node:
        _idle_node(args.idle_rate, args.idle_node, ros_args)
        return 0
    for rate, odometry in ((200.0, 100.0), (200.0, 0.0), (500.0, 100.0)):
        load = measure(args.seconds, rate, odometry, compensation=args.compensation)
        # A run where leg_ik stopped following the plans is not the nominal load: said.
        health = ('' if not (load.fallback_plans or load.plans_not_continuous) else
                  f' (not nominal: {load.fallback_plans} fallback plans, '
                  f'{load.plans_not_continuous} plans refused by leg_ik as discontinuous)')
        print(f'CPU walking, leg_ik at {rate:g} Hz, odometry at {odometry:g} Hz (one core = '
              f'100 %): walk_planner {load.planner:.1f} %, leg_ik {load.legs:.1f} %{health}')
    floor = measure(args.seconds, 200.0, 100.0, idle=True).idle
    print(f'CPU of an idle node beside them (the same sensor subscriptions, a 200 Hz timer, '
          f'empty callbacks): {floor["nodes"]:.1f} % spun by the nodes\' executor, '
          f'{floor["rclpy"]:.1f} % by rclpy\'s single-threaded one')
    return 0


if __name__ == '__main__':
    sys.exit(main())

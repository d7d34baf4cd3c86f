"""
Signal the nodes at random points of their cycle: every exit must be clean (code 0).

Starts each executable of :data:`NODES` (``python -m``, this source tree) again and again,
waits until it runs, sends SIGINT or SIGTERM after a random delay and records the exit code
and whether a traceback was printed. Meanwhile this process runs the kinematic test robot
at 1 kHz (IMU samples, leg_ik's commands echoed as joint states), so the signal also lands
while a message is being taken (a robot's sensors do not stop for a shutdown)::

    python -m mpc_walking.tools.signal_stress --count 100
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import os
import random
import signal
import subprocess
import sys
import tempfile
import threading
import time

from mpc_walking.harness.kinematic_robot import KinematicRobot
from mpc_walking.ros.robot_description import robot_description_path
import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.utilities import try_shutdown

NODES = {
    'walk_planner': ('mpc_walking.ros.walk_planner_node', 'standing until cmd_vel',
                     ['-p', 'horizon_samples:=100']),
    'leg_ik': ('mpc_walking.ros.leg_ik_node', 'leg_ik:', ['-p', 'startup_wait:=0.0']),
    # Four publishers at 200 Hz: SIGINT once crashed its teardown (docs/faults.md).
    'mujoco_sim': ('mpc_walking.sim.mujoco_sim_node', 'mujoco_sim:',
                   ['-p', 'lockstep:=false', '-p', 'real_time_factor:=1.0']),
    # No timer at all: a stop signal must still end its wait.
    'robot_description_publisher': ('mpc_walking.ros.robot_description_publisher_node',
                                    ' on /robot_description', []),
}
"""node -> (module, the log line that says it runs, extra ROS arguments: a long cycle)."""


@dataclass(frozen=True)
class SignalRun:
    """
    One start-and-signal.

    :param node: which node.
    :param signal_name: SIGINT or SIGTERM.
    :param delay: time from running to the signal [s].
    :param exit_code: the process's exit code (None: it had to be killed).
    :param traceback: True when it printed a Python traceback.
    """

    node: str
    signal_name: str
    delay: float
    exit_code: int | None
    traceback: bool

    @property
    def clean(self) -> bool:
        """Return True for exit code 0 without a traceback."""
        return self.exit_code == 0 and not self.traceback


def signal_once(node: str, signum: int, delay: float, env: dict[str, str]) -> SignalRun:
    """
    Start a node, signal it ``delay`` after it runs, and wait for it.

    :param node: a key of :data:`NODES`.
    :param signum: the signal.
    :param delay: [s].
    :param env: the process environment.
    :return: what happened.
    """
    module, ready, extra = NODES[node]
    # The package's URDF file: no robot_description topic to wait for here.
    extra = [*extra, '-p', f'robot_description_file:={robot_description_path("")}']
    process = subprocess.Popen([sys.executable, '-m', module, '--ros-args', *extra], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert process.stdout is not None
    output = []
    try:
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            line = process.stdout.readline()
            output.append(line)
            if ready in line or process.poll() is not None:
                break
        time.sleep(delay)
        process.send_signal(signum)
        try:
            code: int | None = process.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            process.kill()
            code = None
        output.append(process.stdout.read())
    finally:
        if process.poll() is None:
            process.kill()
    text = ''.join(output)
    return SignalRun(node, signal.Signals(signum).name, delay, code, 'Traceback' in text)


class SensorFeed:
    """
    The kinematic test robot at 1 kHz, spun by a thread of this process.

    An upright IMU, and leg_ik's joint commands echoed as joint states.

    :param domain: the ROS domain of the nodes under test.
    """

    def __init__(self, domain: int) -> None:
        self._context = Context()
        rclpy.init(context=self._context, domain_id=domain)
        self._node = KinematicRobot(rate_hz=1000.0, context=self._context)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        try:
            while self._context.ok():
                self._executor.spin_once(timeout_sec=0.1)
        except ExternalShutdownException:
            pass   # stop() shut the context down during a wait

    def stop(self) -> None:
        """Stop publishing and release the context."""
        try_shutdown(context=self._context)
        self._thread.join()
        self._executor.shutdown()
        self._node.destroy_node()


def stress(nodes: list[str], count: int, seed: int = 0) -> list[SignalRun]:
    """
    Signal each node ``count`` times at random delays, alternating SIGINT and SIGTERM.

    :param nodes: keys of :data:`NODES`.
    :param count: runs per node.
    :param seed: random seed of the delays.
    :return: every run.
    """
    rng = random.Random(seed)
    home = tempfile.mkdtemp(prefix='signal_stress_')
    domain = int(os.environ.get('ROS_DOMAIN_ID', 77))
    env = dict(os.environ, ROS_HOME=home, ROS_LOG_DIR=os.path.join(home, 'log'),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1',
               ROS_DOMAIN_ID=str(domain))
    runs = []
    feed = SensorFeed(domain)
    try:
        for node in nodes:
            for i in range(count):
                signum = signal.SIGINT if i % 2 == 0 else signal.SIGTERM
                runs.append(signal_once(node, signum, rng.uniform(0.0, 1.0), env))
    finally:
        feed.stop()
    return runs


def main() -> None:
    """Print the exit codes per node and signal."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--count', type=int, default=100, help='runs per node')
    parser.add_argument('--nodes', nargs='+', default=list(NODES), choices=list(NODES))
    parser.add_argument('--seed', type=int, default=0)
    args = parser.parse_args()
    # The sensor feed in this process must find the nodes, which discover on localhost.
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    runs = stress(args.nodes, args.count, args.seed)
    print(f'{"node":14s} {"signal":8s} {"runs":>5s} {"exit 0":>7s} {"other":>6s} '
          f'{"traceback":>9s}')
    for node in args.nodes:
        for name in ('SIGINT', 'SIGTERM'):
            subset = [r for r in runs if r.node == node and r.signal_name == name]
            clean = sum(r.exit_code == 0 for r in subset)
            tracebacks = sum(r.traceback for r in subset)
            print(f'{node:14s} {name:8s} {len(subset):5d} {clean:7d} {len(subset) - clean:6d} '
                  f'{tracebacks:9d}')
    failed = [r for r in runs if not r.clean]
    for run in failed:
        print(f'  not clean: {run}')
    sys.exit(1 if failed else 0)


if __name__ == '__main__':
    main()

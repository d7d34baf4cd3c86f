"""
Start-ups with the robot description already latched: the robot the nodes run.

Usage: ``python -m mpc_walking.tools.description_startup [--count N] [--busy] [--wait S]``.

Each start-up runs ``robot_description_publisher`` (latching a URDF whose torso link is
renamed, so that only the topic can give that name) as its own process, then
``walk_planner`` and ``leg_ik`` as their own processes with the shipped parameter files and
no ``robot_description_file``, as ``ros2 run`` starts them. A node uses the topic when it
logs the description's source within the run's time; a node that loaded the package's URDF
instead says so. ``--busy`` keeps both CPU cores busy with two spinning processes. Prints
one line per start-up and the counts.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import threading
import time

from mpc_walking.ros.robot_description import robot_description_path

CONFIG = Path(__file__).resolve().parents[2] / 'config'
NODES = {'walk_planner': ('mpc_walking.ros.walk_planner_node', 'walk_planner.yaml'),
         'leg_ik': ('mpc_walking.ros.leg_ik_node', 'leg_ik.yaml')}
FROM_TOPIC = 'robot description from'
FALLBACK = 'no robot description on'


class _Process:
    """A node process whose output a thread collects while it runs."""

    def __init__(self, module: str, arguments: list[str], env: dict[str, str]) -> None:
        self.process = subprocess.Popen(
            [sys.executable, '-m', module, '--ros-args', *arguments], env=env,
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self.lines.append(line)

    @property
    def output(self) -> str:
        """Return what it printed so far."""
        return ''.join(self.lines)

    def stop(self) -> None:
        """Interrupt it (kill it when it does not stop)."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                self.process.kill()
        self._reader.join(timeout=5.0)


def start_up(urdf: Path, env: dict[str, str], timeout: float, wait: float | None = None
             ) -> dict[str, str]:
    """
    Run one start-up and return, per node, where its robot came from.

    :param urdf: the URDF the publisher latches.
    :param env: the processes' environment.
    :param timeout: how long the nodes are given [s].
    :param wait: ``robot_description_wait`` given to the nodes, or None (the shipped one).
    :return: node -> 'topic', 'package URDF' or 'nothing yet'.
    """
    publisher = _Process('mpc_walking.ros.robot_description_publisher_node',
                         ['-p', f'robot_description_file:={urdf}'], env)
    time.sleep(1.0)   # latched before the nodes start, as robot_state_publisher would be
    extra = [] if wait is None else ['-p', f'robot_description_wait:={wait}']
    nodes = {name: _Process(module, ['--params-file', str(CONFIG / params), *extra], env)
             for name, (module, params) in NODES.items()}
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not all(
            FROM_TOPIC in p.output or FALLBACK in p.output or p.process.poll() is not None
            for p in nodes.values()):
        time.sleep(0.1)
    for process in (*nodes.values(), publisher):
        process.stop()
    return {name: 'topic' if FROM_TOPIC in p.output else 'package URDF' if FALLBACK in p.output
            else 'nothing yet' for name, p in nodes.items()}


def main(argv: list[str] | None = None) -> int:
    """
    Run the start-ups and print where each node's robot came from.

    :param argv: arguments (default: sys.argv).
    :return: 0 when every node used the topic every time.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--count', type=int, default=10, help='start-ups')
    parser.add_argument('--busy', action='store_true', help='keep both CPU cores busy')
    parser.add_argument('--timeout', type=float, default=30.0, help='per start-up [s]')
    parser.add_argument('--wait', type=float, default=None,
                        help='robot_description_wait for the nodes (default: the shipped one)')
    args = parser.parse_args(argv)
    home = tempfile.mkdtemp(prefix='description_startup_')
    env = dict(os.environ, ROS_HOME=home, ROS_LOG_DIR=os.path.join(home, 'log'),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1',
               ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', str(os.getpid() % 90 + 5)))
    urdf = Path(home) / 'renamed.urdf'
    urdf.write_text(robot_description_path('').read_text().replace('"body_link"',
                                                                   '"pelvis_link"'))
    hogs = [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
            for _ in range(2 if args.busy else 0)]
    counts: dict[str, dict[str, int]] = {name: {} for name in NODES}
    try:
        for index in range(args.count):
            sources = start_up(urdf, env, args.timeout, args.wait)
            print(f'start-up {index + 1:2d}: ' + ', '.join(f'{n} {s}' for n, s in sources.items()),
                  flush=True)
            for name, source in sources.items():
                counts[name][source] = counts[name].get(source, 0) + 1
    finally:
        for hog in hogs:
            hog.kill()
    for name, by_source in counts.items():
        print(f'{name}: ' + ', '.join(f'{s} {c} of {args.count}' for s, c in by_source.items()))
    return 0 if all(c.get('topic', 0) == args.count for c in counts.values()) else 1


if __name__ == '__main__':
    sys.exit(main())

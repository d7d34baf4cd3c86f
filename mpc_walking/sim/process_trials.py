"""
Randomized trials through the node processes: mujoco_sim, walk_planner and leg_ik.

Usage: ``python -m mpc_walking.sim.process_trials [--count N] [--first I] [--repeat R]
[--nominal] [--scenarios] [--duration S] [--param NODE:NAME:=VALUE]``.

Each trial is a draw of :mod:`mpc_walking.sim.robustness` (the same robot, the same
schedule), run with ``mujoco_sim`` (the drawn robot as its parameters, lockstep on sim time),
``walk_planner`` and ``leg_ik`` as processes of their own with the shipped parameter files
and sim time, and this process playing the schedule on ``cmd_vel`` at 10 Hz of sim time and
watching ``sim/ground_truth`` for a fall (the simulator's own test: torso below 0.15 m or
tilted beyond 50 deg). The processes' timing varies from run to run: ``--repeat`` runs each
trial again. ``--scenarios`` runs the trial table's nominal omnidirectional scenario and
its four hardest variations (:data:`SCENARIOS`) instead. Prints one row per run (with the
worst settled velocity error of the segments before any fall, from the torso's true motion,
and whether every stop ended standing still) and the falls.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time
from typing import Any

from geometry_msgs.msg import Twist
from mpc_walking.core.errors import ConfigError
from mpc_walking.ros import qos
from mpc_walking.ros.conversions import seconds_of
from mpc_walking.ros.parameters import parse_override
from mpc_walking.ros.robot_description import robot_description_path
from mpc_walking.sim import robustness
from mpc_walking.sim import trials as trial_table
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.metrics import settled_segments, worst_velocity_error
from mpc_walking.sim.simulator import FALL_HEIGHT, FALL_TILT
from mpc_walking.sim.walking_loop import rpy_of
from nav_msgs.msg import Odometry
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.utilities import try_shutdown
from rosgraph_msgs.msg import Clock

CONFIG = Path(__file__).resolve().parents[2] / 'config'
_NOT_NODE_PARAMETERS = ('timestep', 'servo_kp', 'servo_damping')
SCENARIOS: tuple[trial_table.Scenario, ...] = tuple(
    s for s in trial_table.SCENARIOS if s.name in (
        'omnidirectional', 'omni, servo gain -30 %', 'omni, servo gain +30 %',
        'omni, latency 10 ms', 'omni, payload 0.3 kg'))
"""The trial table's nominal scenario and its four hardest variations (``--scenarios``)."""


@dataclass(frozen=True)
class ProcessRun:
    """
    One run through the processes.

    :param seed: the draw's seed.
    :param fell_at: sim time of the fall [s], or None.
    :param reached: the last sim time seen [s].
    :param exit_codes: each process's exit code after SIGINT (None: killed).
    :param wall_time: how long it took [s].
    :param velocity_error: the worst settled velocity error of the segments before any
        fall [-] (the trial table's figure, from the torso's true motion).
    :param stops_still: whether every stop before any fall ended standing still.
    :param worst_segment: the segment of that error ('' without one).
    """

    seed: int
    fell_at: float | None
    reached: float
    exit_codes: dict[str, int | None]
    wall_time: float
    velocity_error: float = math.nan
    stops_still: bool = True
    worst_segment: str = ''


def _value(value: Any) -> str:
    if isinstance(value, tuple):
        return '[' + ','.join(repr(float(v)) for v in value) + ']'
    if isinstance(value, bool):
        return 'true' if value else 'false'
    return repr(value)


def sim_arguments(sim: SimConfig) -> list[str]:
    """
    Return mujoco_sim's ROS arguments for a simulated robot.

    :param sim: the robot.
    :return: ``-p name:=value`` pairs, flattened.
    """
    arguments = []
    for name, value in vars(sim).items():
        if name not in _NOT_NODE_PARAMETERS:
            arguments += ['-p', f'{name}:={_value(value)}']
    return arguments


def tilt_of(orientation: Any) -> float:
    """Return the angle between the torso's z axis and the world's [rad]."""
    x, y = orientation.x, orientation.y
    return math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (x * x + y * y))))


def node_commands(sim: SimConfig, overrides: dict[str, list[str]] | None = None
                  ) -> dict[str, list[str]]:
    """
    Return each node's module and ROS arguments: the shipped files, sim time.

    :param sim: the simulated robot (mujoco_sim's parameters).
    :param overrides: node name -> ``name:=value`` parameters given after its shipped
        file (a sweep through the processes).
    :return: node name -> [module, arguments after ``--ros-args``].
    """
    urdf = f'robot_description_file:={robot_description_path("")}'
    common = ['-p', 'use_sim_time:=true', '-p', urdf]
    commands = {
        'mujoco_sim': ['mpc_walking.sim.mujoco_sim_node', '-p', urdf, *sim_arguments(sim)],
        'walk_planner': ['mpc_walking.ros.walk_planner_node', '--params-file',
                         str(CONFIG / 'walk_planner.yaml'), *common],
        'leg_ik': ['mpc_walking.ros.leg_ik_node', '--params-file', str(CONFIG / 'leg_ik.yaml'),
                   *common],
    }
    for name, assignments in (overrides or {}).items():
        for assignment in assignments:
            commands[name] += ['-p', assignment]
    return commands


def stop_process(process: subprocess.Popen[bytes], timeout: float = 10.0) -> int | None:
    """
    Stop a node's process as a user does (SIGINT), killing it if it does not exit.

    :param process: the process.
    :param timeout: how long it may take to exit [s].
    :return: its exit code, or None when it had to be killed.
    """
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
    try:
        return process.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
        return None


def run_trial(trial: robustness.Draw, env: dict[str, str], wall_limit: float,
              overrides: dict[str, list[str]] | None = None) -> ProcessRun:
    """
    Run one trial through the three node processes.

    :param trial: the draw.
    :param env: the processes' environment (their ROS domain).
    :param wall_limit: the longest wall time it may take [s].
    :param overrides: node name -> ``name:=value`` parameters given after its shipped
        file (a sweep through the processes).
    :return: what happened.
    """
    commands = node_commands(trial.sim, overrides)
    start = time.monotonic()
    processes = {name: subprocess.Popen([sys.executable, '-m', module, '--ros-args', *args],
                                        env=env, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL)
                 for name, (module, *args) in commands.items()}
    context = Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('trial_commander', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    state: dict[str, float | None] = {'now': 0.0, 'fell': None, 'sent': -1.0}
    truth: list[tuple[float, float, float, float]] = []   # (t, x, y, yaw)
    command = node.create_publisher(Twist, 'cmd_vel', qos.COMMAND)

    def on_clock(msg: Clock) -> None:
        now = seconds_of(msg.clock)
        state['now'] = now
        sent = state['sent']
        assert sent is not None
        if now - sent >= 0.1:
            state['sent'] = now
            wanted = trial.schedule.command_at(now)
            twist = Twist()
            twist.linear.x, twist.linear.y = wanted.forward, wanted.lateral
            twist.angular.z = wanted.yaw_rate
            command.publish(twist)

    def on_truth(msg: Odometry) -> None:
        pose = msg.pose.pose
        stamp = seconds_of(msg.header.stamp)
        if state['fell'] is None and stamp > 1.0 and (
                pose.position.z < FALL_HEIGHT or tilt_of(pose.orientation) > FALL_TILT):
            state['fell'] = stamp
        q = pose.orientation
        truth.append((stamp, pose.position.x, pose.position.y,
                      float(rpy_of(np.array([q.x, q.y, q.z, q.w]))[2])))

    node.create_subscription(Clock, '/clock', on_clock, 10)
    node.create_subscription(Odometry, 'sim/ground_truth', on_truth, qos.SENSOR)
    try:
        while (time.monotonic() - start < wall_limit and state['fell'] is None
               and (state['now'] or 0.0) < trial.schedule.duration
               and all(p.poll() is None for p in processes.values())):
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.remove_node(node)
        node.destroy_node()
        try_shutdown(context=context)
        codes = {name: stop_process(process) for name, process in processes.items()}
    samples = np.array(truth) if truth else np.zeros((0, 4))
    segments, _drift = settled_segments(samples[:, 0], samples[:, 1:3], samples[:, 3],
                                        trial.schedule, state['fell'])
    return ProcessRun(trial.seed, state['fell'], float(state['now'] or 0.0), codes,
                      time.monotonic() - start, worst_velocity_error(segments),
                      all(s.still for s in segments if s.still is not None),
                      max(segments, key=lambda s: worst_velocity_error([s])).name
                      if segments else '')


def main(argv: list[str] | None = None) -> int:
    """
    Run the trials through the processes and print one row per run.

    :param argv: arguments (default: sys.argv).
    :return: 0 when nothing fell, 1 otherwise.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--count', type=int, default=30, help='trials, from the first seed')
    parser.add_argument('--first', type=int, default=0, help='index of the first seed')
    parser.add_argument('--repeat', type=int, default=1, help='runs of each trial')
    parser.add_argument('--nominal', action='store_true',
                        help="the nominal robot on the seeds' schedules")
    parser.add_argument('--scenarios', action='store_true',
                        help="the trial table's nominal scenario and its four hardest "
                        'variations instead of the draws')
    parser.add_argument('--duration', type=float, default=60.0, help='schedule length [s]')
    parser.add_argument('--param', action='append', default=[], metavar='NODE:NAME:=VALUE',
                        help='a parameter of walk_planner or leg_ik over its shipped file, '
                        'e.g. leg_ik:com_gain:=0.1 (a sweep)')
    args = parser.parse_args(argv)
    overrides: dict[str, list[str]] = {}
    for text in args.param:
        try:
            node_name, _, _ = parse_override(text)   # checked here, not in every run
        except ConfigError as error:
            parser.error(f'--param: {error}')
        overrides.setdefault(node_name, []).append(text.partition(':')[2])
    home = tempfile.mkdtemp(prefix='process_trials_')
    env = dict(os.environ, ROS_HOME=home, ROS_LOG_DIR=os.path.join(home, 'log'),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', str(os.getpid() % 90 + 5)))
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    trials: list[tuple[str, robustness.Draw]] = []
    if args.scenarios:
        trials = [(s.name, robustness.Draw(0, dict(s.sim), SimConfig(**s.sim), s.schedule))
                  for s in SCENARIOS]
    for seed in robustness.TRIAL_SEEDS[args.first:args.first + args.count]:
        if args.scenarios:
            break
        trial = robustness.draw(seed, args.duration)
        if args.nominal:
            trial = robustness.Draw(seed, {}, SimConfig(seed=seed), trial.schedule)
        trials.append((str(seed), trial))
    print(f'{"trial":>24s} {"run":>4s} {"fell":>6s} {"reached":>8s} {"v err":>6s} '
          f'{"still":>5s} {"wall":>6s}  exit codes, worst segment')
    falls = runs = 0
    for name, trial in trials:
        for index in range(args.repeat):
            run = run_trial(trial, env, 20.0 * trial.schedule.duration, overrides)
            runs += 1
            falls += run.fell_at is not None
            fell = '-' if run.fell_at is None else f'{run.fell_at:.1f}'
            print(f'{name:>24s} {index + 1:4d} {fell:>6s} {run.reached:8.1f} '
                  f'{100 * run.velocity_error:6.1f} {str(run.stops_still):>5s} '
                  f'{run.wall_time:6.0f}  {run.exit_codes}, {run.worst_segment}', flush=True)
    print(f'falls: {falls} of {runs} runs')
    return 0 if falls == 0 else 1


if __name__ == '__main__':
    sys.exit(main())

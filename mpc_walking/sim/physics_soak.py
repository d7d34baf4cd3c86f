"""
The physics soak: mujoco_sim and the installed nodes as processes, for a long sim-time run.

Usage: ``python -m mpc_walking.tools.soak --physics [--duration 3600] [--report 300]
[--seed N]`` (or ``python -m mpc_walking.sim.physics_soak``).

``mujoco_sim`` (the nominal robot, lockstep on sim time, at most at real time:
``--real-time-factor``), ``walk_planner`` and ``leg_ik`` run as processes of their own
with the shipped parameter files; this process plays random commands over the shipped
limits on ``cmd_vel`` (the randomized trials' schedule:
:func:`mpc_walking.sim.robustness.transition_schedule`, every kind of transition) and
injects, at fixed shares of the run, a planner restart, a leg_ik restart, a plan outage
(the planner's process stopped for ``outage`` seconds of sim time: SIGSTOP, SIGCONT) and
walking pushes on ``sim/push``. Around each fault the command is held at 0.1 m/s forward,
and the report says how long after the fault ended the robot was not walking: the last time
within the hold that the torso's forward speed over one step (``sim/ground_truth``, 0.5 s)
was below half the held speed. A restart ends when the new process is heard from (its
first plan, its first joint command), and the report says how long that took. Every
``--report`` seconds of sim time it prints a row: the wall time, each process's resident
memory, falls (``sim/ground_truth``: torso below 0.15 m or tilted beyond 50 deg), joint
commands NaN or outside the URDF's limits, the planner's fallback plans and re-stands,
leg_ik's refused plans (not continuing the tracked one / not from its stance / while it
closes its stance), pushes detected. The sim owns the clock here:
the kinematic soak (``python -m mpc_walking.tools.soak``) is where the clock jumps.
"""

from __future__ import annotations

import argparse
from collections import deque
from dataclasses import dataclass, field
import math
import os
import signal
import subprocess
import sys
import tempfile
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, Wrench
from mpc_walking.core.legs.leg_controller import LEFT_LEG, RIGHT_LEG
from mpc_walking.core.robot.leg_chain import LegSpec
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.ros import qos
from mpc_walking.ros.conversions import seconds_of
from mpc_walking.ros.robot_description import robot_description_path
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.process_trials import node_commands, stop_process, tilt_of
from mpc_walking.sim.robustness import transition_schedule
from mpc_walking.sim.simulator import FALL_HEIGHT, FALL_TILT
from mpc_walking.sim.walking_loop import rpy_of
from nav_msgs.msg import Odometry
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.utilities import try_shutdown
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import JointTrajectory, MultiDOFJointTrajectory

FAULTS = (('planner restart', 0.2), ('push', 0.35), ('leg_ik restart', 0.5), ('push', 0.65),
          ('plan outage', 0.8))
"""The injected faults and the share of the run at which each comes."""
HOLD = VelocityCommand(0.1, 0.0, 0.0)
"""The command held around a fault, so that walking has to resume after it."""
HOLD_BEFORE, HOLD_AFTER = 4.0, 6.0
"""How long the command is held before a fault and after it [s]."""
PUSH_IMPULSE = 1.0
"""The pushes, forward while walking, as impulses over mujoco_sim's push_duration (0.1 s)
[N s]."""
SPEED_WINDOW = 0.5
"""The forward speed is averaged over this, about a step [s]."""
REAL_TIME_FACTOR = 1.0
"""mujoco_sim at most at real time, as the robot: a restarted node's start-up and discovery
take wall time, which a lockstep sim running ahead while the node is missing (three times
real time, with one node fewer to wait for) multiplies in sim time."""
RESTART_MARGIN = 0.01
"""A restarted node's first message is stamped at least this after the restart [s] (the
stopped process's last ones, still queued, are not)."""


@dataclass
class SoakWatch:
    """What the soak has seen so far (updated by the subscriptions)."""

    now: float = 0.0
    falls: list[float] = field(default_factory=list)
    commands: int = 0
    unsafe_commands: int = 0
    planner: dict[str, str] = field(default_factory=dict)
    legs: dict[str, str] = field(default_factory=dict)
    fallen: bool = False
    speeds: deque[tuple[float, float]] = field(default_factory=deque)
    fault_ends: dict[str, float] = field(default_factory=dict)
    hold_ends: dict[str, float] = field(default_factory=dict)
    """When the command held around each fault ends: the watch ends with it [s]."""
    last_slow: dict[str, float] = field(default_factory=dict)
    restarted_at: dict[str, float] = field(default_factory=dict)

    def restarted(self, name: str, stamp: float) -> None:
        """
        Note a node's restart; the fault ends when the new process is heard from.

        :param name: the fault's name.
        :param stamp: sim time of the restart [s].
        """
        self.restarted_at[name] = stamp
        self.fault_ends.pop(name, None)

    def heard_from(self, name: str, stamp: float) -> None:
        """
        Take a restarted node's message: its first one after the restart ends the fault.

        :param name: the fault's name.
        :param stamp: the message's stamp [s] (the old process's are stamped before).
        """
        at = self.restarted_at.get(name)
        if at is not None and name not in self.fault_ends and stamp > at + RESTART_MARGIN:
            self.fault_ends[name] = stamp

    def back_after(self, name: str) -> float | None:
        """Return how long a restarted node took to be heard from [s] (None: not yet)."""
        if name not in self.restarted_at or name not in self.fault_ends:
            return None
        return self.fault_ends[name] - self.restarted_at[name]

    def record_speed(self, stamp: float, forward: float) -> None:
        """
        Take the torso's forward speed and note, after a fault, when the robot is slow.

        :param stamp: sim time [s].
        :param forward: speed along the torso's heading [m/s].
        """
        self.speeds.append((stamp, forward))
        while self.speeds and self.speeds[0][0] < stamp - SPEED_WINDOW:
            self.speeds.popleft()
        mean = sum(v for _, v in self.speeds) / len(self.speeds)
        for name, end in self.fault_ends.items():
            if end <= stamp <= self.hold_ends.get(name, end + HOLD_AFTER) \
                    and mean < 0.5 * HOLD.forward:
                self.last_slow[name] = stamp

    def not_walking(self, name: str) -> float | None:
        """Return how long the robot did not walk after a fault ended [s] (None: no fault)."""
        if name not in self.fault_ends:
            return None
        return self.last_slow.get(name, self.fault_ends[name]) - self.fault_ends[name]


def _rss(pid: int) -> float:
    """Return a process's resident set size [MiB], or NaN once it is gone."""
    try:
        with open(f'/proc/{pid}/status') as status:
            for line in status:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float('nan')


REFUSALS = ('not_continuous', 'not_at_stance', 'closing_stance')
"""leg_ik's plan decisions that refuse a plan, as its diagnostics name them."""


def refused_plans(legs: dict[str, str]) -> str:
    """Return leg_ik's refused plans by kind, ``REFUSALS`` in order (0 before any)."""
    return '/'.join(legs.get(f'plans_{name}', '0') for name in REFUSALS)


class PhysicsSoak:
    """
    The three processes, the commander and the watch.

    :param duration: sim time [s].
    :param seed: the schedule's seed.
    :param env: the processes' environment (their ROS domain).
    :param outage: how long the planner is stopped [s of sim time].
    :param real_time_factor: mujoco_sim's pace, at most this multiple of real time (0: as
        fast as the nodes keep up).
    """

    def __init__(self, duration: float, seed: int, env: dict[str, str],
                 outage: float = 1.0, real_time_factor: float = REAL_TIME_FACTOR) -> None:
        self.duration = duration
        self.env = env
        self.outage = outage
        self.schedule = transition_schedule(seed, duration)
        self.faults = [(name, round(share * duration, 1)) for name, share in FAULTS]
        model = RobotModel(str(robot_description_path('')), LegSpec(LEFT_LEG, 'l_sole'),
                           LegSpec(RIGHT_LEG, 'r_sole'))
        self._joints = (*LEFT_LEG, *RIGHT_LEG)
        self._lower, self._upper, _ = model.joint_limits(self._joints)
        self.watch = SoakWatch()
        self.commands = node_commands(
            SimConfig(seed=seed), {'mujoco_sim': [f'real_time_factor:={real_time_factor}']})
        self.processes: dict[str, subprocess.Popen[bytes]] = {}

    def start(self) -> None:
        """Start the three processes."""
        self.processes = {name: self._start(name) for name in self.commands}

    def _start(self, name: str) -> subprocess.Popen[bytes]:
        module, *args = self.commands[name]
        return subprocess.Popen([sys.executable, '-m', module, '--ros-args', *args],
                                env=self.env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)

    def restart(self, name: str) -> None:
        """Stop a node's process (SIGINT) and start it again."""
        stop_process(self.processes[name])
        self.processes[name] = self._start(name)

    def command_at(self, now: float) -> VelocityCommand:
        """Return the command: the schedule's, or the one held around a fault."""
        for _name, at in self.faults:
            if at - HOLD_BEFORE <= now < at + HOLD_AFTER:
                return HOLD
        return self.schedule.command_at(now)

    def on_command(self, msg: JointTrajectory) -> None:
        """Count the joint commands NaN or outside the URDF's limits."""
        self.watch.heard_from('leg_ik restart', seconds_of(msg.header.stamp))
        if not msg.points:
            return
        by_name = dict(zip(msg.joint_names, msg.points[0].positions))
        values = np.array([by_name.get(n, 0.0) for n in self._joints])
        self.watch.commands += 1
        if not (np.all(np.isfinite(values)) and np.all(values >= self._lower - 1e-9)
                and np.all(values <= self._upper + 1e-9)):
            self.watch.unsafe_commands += 1

    def on_plan(self, msg: MultiDOFJointTrajectory) -> None:
        """Take a plan: after the planner's restart, the new one is back."""
        self.watch.heard_from('planner restart', seconds_of(msg.header.stamp))

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        """Keep the latest values of each node's status."""
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if 'walk_planner' in status.name:
                self.watch.planner = values
            elif 'leg_ik' in status.name:
                self.watch.legs = values

    def on_truth(self, msg: Odometry) -> None:
        """Record a fall (once per fall: the robot is set up again by nobody)."""
        pose = msg.pose.pose
        stamp = seconds_of(msg.header.stamp)
        down = pose.position.z < FALL_HEIGHT or tilt_of(pose.orientation) > FALL_TILT
        if down and not self.watch.fallen and stamp > 1.0:
            self.watch.falls.append(stamp)
            print(f'fell at {stamp:.1f} s (command {self.command_at(stamp)})', flush=True)
        self.watch.fallen = down
        q, v = pose.orientation, msg.twist.twist.linear
        yaw = float(rpy_of(np.array([q.x, q.y, q.z, q.w]))[2])
        self.watch.record_speed(stamp, v.x * math.cos(yaw) + v.y * math.sin(yaw))

    def row(self, wall: float) -> str:
        """Return the report row of now."""
        w, planner, legs = self.watch, self.watch.planner, self.watch.legs
        memory = ' '.join(f'{_rss(p.pid):6.1f}' for p in self.processes.values())
        return (f'{w.now:7.0f} {wall:6.0f} {memory} {len(w.falls):5d} {w.commands:8d} '
                f'{w.unsafe_commands:6d} {planner.get("fallback_plans", "-"):>8s} '
                f'{planner.get("restands", "-"):>8s} {refused_plans(legs):>8s} '
                f'{planner.get("pushes_detected", "-"):>6s} {legs.get("state", "-"):>14s}')


def run(duration: float, report: float, seed: int = 0,
        real_time_factor: float = REAL_TIME_FACTOR) -> bool:
    """
    Run the physics soak and print a row per report window.

    :param duration: sim time [s].
    :param report: sim time between rows [s].
    :param seed: the schedule's seed.
    :param real_time_factor: mujoco_sim's pace (see :data:`REAL_TIME_FACTOR`).
    :return: True when nothing fell, no command was unsafe and the robot walked again
        within 1 s after every fault.
    """
    home = tempfile.mkdtemp(prefix='physics_soak_')
    env = dict(os.environ, ROS_HOME=home, ROS_LOG_DIR=os.path.join(home, 'log'),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=os.environ.get('ROS_DOMAIN_ID', str(os.getpid() % 90 + 5)))
    soak = PhysicsSoak(duration, seed, env, real_time_factor=real_time_factor)
    soak.start()
    context = Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('soak_commander', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    command = node.create_publisher(Twist, 'cmd_vel', qos.COMMAND)
    push = node.create_publisher(Wrench, 'sim/push', qos.COMMAND)
    sent = -1.0

    def on_clock(msg: Clock) -> None:
        nonlocal sent
        now = soak.watch.now = seconds_of(msg.clock)
        if now - sent >= 0.1:
            sent = now
            wanted = soak.command_at(now)
            twist = Twist()
            twist.linear.x, twist.linear.y = wanted.forward, wanted.lateral
            twist.angular.z = wanted.yaw_rate
            command.publish(twist)

    node.create_subscription(Clock, '/clock', on_clock, 10)
    node.create_subscription(Odometry, 'sim/ground_truth', soak.on_truth, qos.SENSOR)
    node.create_subscription(JointTrajectory, 'joint_trajectory', soak.on_command,
                             qos.JOINT_COMMAND)
    node.create_subscription(MultiDOFJointTrajectory, 'walk/footsteps', soak.on_plan, qos.PLAN)
    node.create_subscription(DiagnosticArray, '/diagnostics', soak.on_diagnostics,
                             qos.DIAGNOSTICS)
    print(f'{"sim":>7s} {"wall":>6s} {"RSS sim / planner / leg_ik [MiB]":>20s} {"falls":>5s} '
          f'{"commands":>8s} {"unsafe":>6s} {"fallback":>8s} {"restands":>8s} {"refused":>8s} '
          f'{"pushes":>6s} {"leg_ik":>14s}', flush=True)
    start = time.monotonic()
    next_row = report
    pending = list(soak.faults)
    stopped_until: float | None = None
    try:
        while soak.watch.now < duration and time.monotonic() - start < 20.0 * duration:
            executor.spin_once(timeout_sec=0.05)
            now = soak.watch.now
            if stopped_until is not None and now >= stopped_until:
                soak.processes['walk_planner'].send_signal(signal.SIGCONT)
                soak.watch.fault_ends['plan outage'] = now
                stopped_until = None
            if pending and now >= pending[0][1]:
                name, at = pending.pop(0)
                # (the command after the hold is the schedule's: no longer the fault's)
                soak.watch.hold_ends[name] = at + HOLD_AFTER
                if name == 'plan outage':
                    soak.processes['walk_planner'].send_signal(signal.SIGSTOP)
                    stopped_until = now + soak.outage
                elif name == 'push':
                    force = Wrench()
                    force.force.x = PUSH_IMPULSE / 0.1
                    push.publish(force)
                else:
                    soak.restart('walk_planner' if name == 'planner restart' else 'leg_ik')
                    soak.watch.restarted(name, soak.watch.now)
            if now >= next_row:
                print(soak.row(time.monotonic() - start), flush=True)
                next_row += report
    finally:
        if stopped_until is not None:
            soak.processes['walk_planner'].send_signal(signal.SIGCONT)
        executor.remove_node(node)
        node.destroy_node()   # type: ignore[no-untyped-call]
        try_shutdown(context=context)
        codes = {name: stop_process(process) for name, process in soak.processes.items()}
    print(soak.row(time.monotonic() - start))
    resumed = True
    for name, at in soak.faults:
        if name != 'push':
            stood, back = soak.watch.not_walking(name), soak.watch.back_after(name)
            heard = '' if back is None else f' (the new process heard from {back:.2f} s after)'
            print(f'{name} at {at:.0f} s: ' + ('not reached' if stood is None
                                               else f'not walking for {stood:.2f} s after it')
                  + heard)
            resumed = resumed and stood is not None and stood <= 1.0
    print(f'falls at {[round(t, 1) for t in soak.watch.falls]} s; pushes of {PUSH_IMPULSE} '
          f'N s at {[at for n, at in soak.faults if n == "push"]} s; exit codes {codes}')
    return not soak.watch.falls and soak.watch.unsafe_commands == 0 and resumed


def main(argv: list[str] | None = None) -> int:
    """
    Run the physics soak.

    :param argv: arguments (default: sys.argv).
    :return: 0 when it passed, 1 otherwise.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--duration', type=float, default=3600.0, help='sim time [s]')
    parser.add_argument('--report', type=float, default=300.0, help='sim time per row [s]')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--real-time-factor', type=float, default=REAL_TIME_FACTOR,
                        help='mujoco_sim at most this multiple of real time (0: no cap)')
    args = parser.parse_args(argv)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    return 0 if run(args.duration, args.report, args.seed, args.real_time_factor) else 1


if __name__ == '__main__':
    sys.exit(main())

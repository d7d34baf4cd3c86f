"""
The shipped nodes on the simulated robot, through ROS: mujoco_sim + walk_planner + leg_ik.

One process, one executor, the nodes as they run on a robot: walk_planner and leg_ik on
sim time with their shipped parameters (overrides possible), mujoco_sim owning the clock in
lockstep, and a command node playing a schedule on ``cmd_vel`` at 10 Hz of sim time.
Every topic can be recorded to an MCAP bag. The simulator's ground truth is sampled beside
(evaluation only) so that the run can be judged like the in-process trials.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import itertools
import os
from pathlib import Path
import time
from typing import Any, Callable

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, Vector3
from mpc_walking.bag.mcap_bag import BagWriter
from mpc_walking.ros import qos
from mpc_walking.ros.conversions import trajectory_from_msgs
from mpc_walking.ros.lean_executor import LeanExecutor
from mpc_walking.ros.leg_ik_node import LegIkNode
from mpc_walking.ros.robot_description import robot_description_path
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
from mpc_walking.sim.mujoco_sim_node import MujocoSimNode
from mpc_walking.sim.schedule import Schedule
from mpc_walking.sim.simulator import GroundTruth
from mpc_walking.sim.walking_loop import rpy_of, WalkLog
from nav_msgs.msg import Odometry
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu, JointState
from trajectory_msgs.msg import JointTrajectory, MultiDOFJointTrajectory

_DOMAINS = itertools.count(os.getpid() % 50)
RECORDED: dict[str, tuple[type, Any]] = {
    'cmd_vel': (Twist, qos.COMMAND), 'joint_states': (JointState, qos.SENSOR),
    'imu/data': (Imu, qos.SENSOR), 'walk/com_trajectory': (MultiDOFJointTrajectory, qos.PLAN),
    'walk/footsteps': (MultiDOFJointTrajectory, qos.PLAN),
    'joint_trajectory': (JointTrajectory, qos.JOINT_COMMAND),
    'sim/ground_truth': (Odometry, qos.SENSOR),
    '/diagnostics': (DiagnosticArray, qos.DIAGNOSTICS),
}


@dataclass
class PhysicsRun:
    """
    What a run through ROS produced.

    :param truth: (sim time, ground truth) every servo period.
    :param plans: (sim time, trajectory) for each walk plan received.
    :param diagnostics: (sim time, key -> value) of walk_planner's status.
    :param fell_at: time of the fall [s], or None.
    :param wall_time: how long it took [s].
    """

    truth: list[tuple[float, GroundTruth]] = field(default_factory=list)
    plans: list[tuple[float, Any]] = field(default_factory=list)
    diagnostics: list[tuple[float, dict[str, str]]] = field(default_factory=list)
    fell_at: float | None = None
    wall_time: float = 0.0


def walk_log(run: PhysicsRun, schedule: Schedule) -> WalkLog:
    """
    Return the run as a :class:`~mpc_walking.sim.walking_loop.WalkLog` (for the metrics).

    The plan at each instant is the latest one received; the joint-level fields (errors,
    limiter) are not seen through ROS and stay empty.

    :param run: the run.
    :param schedule: its commands.
    :return: the log.
    """
    log = WalkLog(fell_at=run.fell_at)
    plans = iter(run.plans)
    current, upcoming = None, next(plans, None)
    for t, truth in run.truth:
        while upcoming is not None and upcoming[0] <= t:
            current, upcoming = upcoming[1], next(plans, None)
        c = schedule.command_at(t)
        log.time.append(t)
        log.command.append((c.forward, c.lateral, c.yaw_rate))
        log.reference.append((c.forward, c.lateral, c.yaw_rate))
        log.true_com.append(truth.com)
        log.planned_com.append(current.com(t)[0] if current is not None else np.full(3, np.nan))
        log.planned_zmp.append(current.zmp_at(t) if current is not None else np.full(2, np.nan))
        log.cop.append(truth.cop)
        log.base_rpy.append(rpy_of(truth.base_orientation))
        log.soles.append(np.array([truth.soles['left'], truth.soles['right']]))
        log.contact_force.append(np.array([truth.feet['left'].normal_force,
                                           truth.feet['right'].normal_force]))
        log.states.append('')
        log.modes.append('')
        if current is not None and current.steps:
            step = current.steps[0]
            if not log.footsteps or log.footsteps[-1][0] != step.touchdown:
                log.footsteps.append((step.touchdown, step.target))
    return log


def _overrides(values: dict[str, Any], sim_time: bool) -> list[Parameter]:
    extra = [Parameter('use_sim_time', value=True)] if sim_time else []
    # The file, not the robot_description topic nothing publishes here: no wait.
    values = {'robot_description_file': str(robot_description_path('')), **values}
    return extra + [Parameter(k, value=v) for k, v in values.items()]


def run_physics_loop(schedule: Schedule, bag: Path | None = None,
                     sim_parameters: dict[str, Any] | None = None,
                     planner_parameters: dict[str, Any] | None = None,
                     leg_ik_parameters: dict[str, Any] | None = None,
                     progress: Callable[[float], None] | None = None,
                     stop_on_fall: bool = True) -> PhysicsRun:
    """
    Run the three nodes on the schedule and return what was seen.

    :param schedule: the commands.
    :param bag: MCAP file to record every topic to, or None.
    :param sim_parameters: mujoco_sim parameter overrides (variations, video_file...).
    :param planner_parameters: walk_planner parameter overrides.
    :param leg_ik_parameters: leg_ik parameter overrides.
    :param progress: called about every simulated second with the sim time.
    :param stop_on_fall: end the run at a fall.
    :return: the run.
    """
    context = Context()
    rclpy.init(context=context, domain_id=next(_DOMAINS) % 50 + 150)
    sim = MujocoSimNode(context=context, parameter_overrides=_overrides(
        sim_parameters or {}, sim_time=False))
    planner = WalkPlannerNode(context=context, parameter_overrides=_overrides(
        planner_parameters or {}, sim_time=True))
    leg_ik = LegIkNode(context=context, parameter_overrides=_overrides(
        leg_ik_parameters or {}, sim_time=True))
    helper = rclpy.create_node('schedule', context=context,
                               parameter_overrides=_overrides({}, sim_time=True))
    nodes = [sim, planner, leg_ik, helper]
    executor = LeanExecutor(context=context)
    for node in nodes:
        executor.add_node(node)
    run = PhysicsRun()
    writer = BagWriter(bag) if bag is not None else None

    def recorder(topic: str) -> Callable[[Any], None]:
        def store(msg: Any) -> None:
            if writer is not None:
                writer.write(topic, msg, round(sim.sim.time * 1e9), RECORDED[topic][1])
            # The planner's status (leg_ik publishes its own on the same topic).
            if topic == '/diagnostics' and msg.status and msg.status[0].name.endswith(': MPC'):
                run.diagnostics.append((sim.sim.time, {kv.key: kv.value
                                                       for kv in msg.status[0].values}))
        return store

    for topic, (msg_type, profile) in RECORDED.items():
        helper.create_subscription(msg_type, topic, recorder(topic), profile)
    halves: dict[str, Any] = {}

    def keep_plan(name: str) -> Callable[[Any], None]:
        def store(msg: Any) -> None:
            halves[name] = msg
            com, steps = halves.get('com'), halves.get('steps')
            if com is not None and steps is not None and com.header.stamp == steps.header.stamp:
                run.plans.append((sim.sim.time, trajectory_from_msgs(com, steps)))
                halves.clear()
        return store

    helper.create_subscription(MultiDOFJointTrajectory, 'walk/com_trajectory',
                               keep_plan('com'), qos.PLAN)
    helper.create_subscription(MultiDOFJointTrajectory, 'walk/footsteps', keep_plan('steps'),
                               qos.PLAN)
    command_pub = helper.create_publisher(Twist, 'cmd_vel', qos.COMMAND)

    def send_command() -> None:
        c = schedule.command_at(sim.sim.time)
        command_pub.publish(Twist(linear=Vector3(x=c.forward, y=c.lateral),
                                  angular=Vector3(z=c.yaw_rate)))

    helper.create_timer(0.1, send_command)
    start = time.monotonic()
    last_step, next_progress = -1, 0.0
    try:
        while sim.sim.time < schedule.duration and context.ok():
            executor.spin_once(timeout_sec=0.05)
            if sim.steps != last_step:
                last_step = sim.steps
                run.truth.append((sim.sim.time, sim.sim.ground_truth()))
                if sim.fallen and run.fell_at is None:
                    run.fell_at = sim.sim.time
                    if stop_on_fall:
                        break
            if progress is not None and sim.sim.time >= next_progress:
                progress(sim.sim.time)
                next_progress += 1.0
    finally:
        run.wall_time = time.monotonic() - start
        if writer is not None:
            writer.close()
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        rclpy.shutdown(context=context)
    return run

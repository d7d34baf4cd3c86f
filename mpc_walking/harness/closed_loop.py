"""
The walking nodes in the ROS closed loop, in one process, on simulated time.

walk_planner -> leg_ik -> kinematic robot -> joint_states / imu/data -> walk_planner, with a
scripted cmd_vel sequence. Time advances one servo period at a time, as fast as the nodes
compute. Everything published can be recorded to an MCAP bag.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, Vector3
from mpc_walking.bag.mcap_bag import BagWriter
from mpc_walking.harness.kinematic_robot import KinematicRobot
from mpc_walking.harness.plan_checks import diagnostic_values
from mpc_walking.harness.ros_graph import RosHarness, sim_time_override
from mpc_walking.ros import qos
from mpc_walking.ros.conversions import trajectory_from_msgs
from mpc_walking.ros.leg_ik_node import LegIkNode
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from trajectory_msgs.msg import JointTrajectory, MultiDOFJointTrajectory

# (start [s], forward [m/s], lateral [m/s], yaw rate [rad/s]): about 30 s in all directions.
DEMO_SCRIPT = (
    (0.0, 0.0, 0.0, 0.0), (2.0, 0.1, 0.0, 0.0), (7.0, 0.0, 0.0, 0.0), (8.0, 0.0, 0.05, 0.0),
    (12.0, 0.1, 0.0, 0.4), (17.0, -0.1, 0.0, 0.0), (21.0, 0.1, -0.05, -0.3),
    (25.0, 0.0, 0.0, 0.0),
)
DEMO_DURATION = 30.0
RECORDED = {
    'cmd_vel': (Twist, qos.COMMAND), 'joint_states': (JointState, qos.SENSOR),
    'imu/data': (Imu, qos.SENSOR), 'walk/com_trajectory': (MultiDOFJointTrajectory, qos.PLAN),
    'walk/footsteps': (MultiDOFJointTrajectory, qos.PLAN),
    'joint_trajectory': (JointTrajectory, qos.JOINT_COMMAND),
    '/diagnostics': (DiagnosticArray, qos.DIAGNOSTICS),
}


def command_at(script: tuple[tuple[float, float, float, float], ...], t: float) -> Twist:
    """
    Return the scripted command at time t.

    :param script: (start, forward, lateral, yaw rate) rows, sorted by start.
    :param t: time from the start [s].
    :return: the Twist.
    """
    _, x, y, yaw = [row for row in script if row[0] <= t + 1e-9][-1]
    return Twist(linear=Vector3(x=float(x), y=float(y)), angular=Vector3(z=float(yaw)))


@dataclass
class ClosedLoopRun:
    """
    What a closed-loop run kept, by topic: (sim time [s], item) pairs.

    Plans are kept as their first point only (CoM, ZMP and feet now), joint commands as
    position lists, diagnostics as key/value dicts: holding every message would make the
    garbage collector pause the nodes sharing this process (the bag has them all).
    """

    messages: dict[str, list[tuple[float, Any]]] = field(default_factory=dict)


def _first_com_point(msg: MultiDOFJointTrajectory) -> tuple[Any, Any, Any]:
    point = msg.points[0]
    c, z = point.transforms[0].translation, point.transforms[1].translation
    v = point.velocities[0].linear
    return (c.x, c.y), (v.x, v.y), (z.x, z.y)


class _FeetNow:
    """Both feet's ground poses at each plan's time, from its pair of plan messages."""

    def __init__(self) -> None:
        self.com: MultiDOFJointTrajectory | None = None

    def keep_com(self, msg: MultiDOFJointTrajectory) -> Any:
        self.com = msg
        return _first_com_point(msg)

    def __call__(self, msg: MultiDOFJointTrajectory) -> Any:
        assert self.com is not None, 'the CoM trajectory comes first'
        trajectory = trajectory_from_msgs(self.com, msg)
        return trajectory.feet_on_ground(trajectory.start)


def _keepers() -> dict[str, Callable[[Any], Any]]:
    feet = _FeetNow()
    return {
        'walk/com_trajectory': feet.keep_com,
        'walk/footsteps': feet,
        'joint_trajectory': lambda msg: list(msg.points[0].positions),
        # The planner's status (leg_ik publishes its own on the same topic).
        '/diagnostics': lambda msg: (diagnostic_values(msg)
                                     if msg.status[0].name.endswith(': MPC') else None),
    }


def run_closed_loop(duration: float, script: tuple[tuple[float, float, float, float], ...],
                    bag: Path | None = None, servo_period: float = 0.005,
                    progress: Callable[[float], None] | None = None,
                    planner_parameters: dict[str, Any] | None = None) -> ClosedLoopRun:
    """
    Run the closed loop on sim time and return (and optionally record) what was published.

    :param duration: simulated time [s].
    :param script: the cmd_vel script (sent at 10 Hz).
    :param bag: MCAP file to record every topic to, or None.
    :param servo_period: the clock step, leg_ik's period [s].
    :param progress: called about every simulated second with the sim time.
    :param planner_parameters: walk_planner parameter overrides.
    :return: the recorded messages.
    """
    ros = RosHarness(WalkPlannerNode, **(planner_parameters or {'state_feedback': True}))
    # The kinematic robot's joints are exactly where commanded: no servo to compensate.
    extra: list[Node] = [
        LegIkNode(context=ros.context, parameter_overrides=sim_time_override(
            servo_rate_hz=1.0 / servo_period, startup_ramp_time=1.0, startup_wait=0.0,
            servo_compensation=False)),
        KinematicRobot(context=ros.context, parameter_overrides=sim_time_override())]
    for node in extra:
        ros.executor.add_node(node)
    run = ClosedLoopRun()
    writer = BagWriter(bag) if bag is not None else None
    start = ros.sim_time
    keep = _keepers()

    def recorder(topic: str) -> Callable[[Any], None]:
        def store(msg: Any) -> None:
            t = ros.sim_time - start
            kept = keep[topic](msg) if topic in keep else None
            if kept is not None:
                run.messages.setdefault(topic, []).append((t, kept))
            if writer is not None:
                writer.write(topic, msg, round(ros.sim_time * 1e9), RECORDED[topic][1])
        return store

    for topic, (msg_type, profile) in RECORDED.items():
        ros.helper.create_subscription(msg_type, topic, recorder(topic), profile)
    ros.listen('joint_trajectory', JointTrajectory, qos.JOINT_COMMAND)
    ros.wait_for_subscribers('joint_trajectory')
    try:
        steps = round(duration / servo_period)
        per_command = round(0.1 / servo_period)
        for k in range(steps):
            t = k * servo_period
            if k % per_command == 0:
                ros.cmd_pub.publish(command_at(script, t))
            ros.tick(period=servo_period, topic='joint_trajectory')
            ros.received['joint_trajectory'].clear()
            if progress is not None and k % round(1.0 / servo_period) == 0:
                progress(t)
        ros.spin_for(0.05)
    finally:
        if writer is not None:
            writer.close()
        for node in extra:
            ros.executor.remove_node(node)
            node.destroy_node()
        ros.close()
    return run

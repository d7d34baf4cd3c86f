"""
walk_planner, leg_ik and the kinematic robot in one process on one sim clock.

For the fault battery and the soak: nodes can be started, stopped and restarted mid-run,
the clock moved back, and every joint command leg_ik publishes is checked (finite, within
the joint limits).
"""

from __future__ import annotations

from collections import deque
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Twist, Vector3
from mpc_walking.harness.kinematic_robot import KinematicRobot
from mpc_walking.harness.ros_graph import RosHarness, sim_time_override
from mpc_walking.ros import qos
from mpc_walking.ros.leg_ik_node import LegIkNode
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
import numpy as np
import rclpy
from rclpy.node import Node
from trajectory_msgs.msg import JointTrajectory, MultiDOFJointTrajectory

SERVO_PERIOD = 0.005
"""The clock step: leg_ik's period [s]."""


def twist(x: float = 0.0, y: float = 0.0, yaw: float = 0.0) -> Twist:
    """Return a velocity command [m/s, m/s, rad/s]."""
    return Twist(linear=Vector3(x=float(x), y=float(y)), angular=Vector3(z=float(yaw)))


class Graph:
    """
    walk_planner, leg_ik and the kinematic robot on one sim clock, commands checked.

    :param start: sim time at start [s] (large enough for a clock to jump back).
    :param history: keep every joint command and status (a case's analysis); else only the
        last few (a long soak must not grow the process itself).
    :param compensation: leg_ik's servo compensation (as shipped; off by default here: the
        kinematic robot's joints are where commanded, it reads the compensation's lead back).
    :param leg_ik: leg_ik parameter overrides (a restarted leg_ik gets them too).
    :param planner: walk_planner parameter overrides (a restarted planner gets them too).
    """

    def __init__(self, start: float = 200.0, history: bool = True, compensation: bool = False,
                 leg_ik: dict[str, Any] | None = None, **planner: Any) -> None:
        self._compensation = compensation
        self._leg_ik_parameters = leg_ik or {}
        self._planner_parameters = planner
        self.ros = RosHarness(WalkPlannerNode, **planner)
        self.ros.sim_time = start
        assert isinstance(self.ros.node, WalkPlannerNode)
        self.planner: WalkPlannerNode | None = self.ros.node
        self.leg_ik: LegIkNode | None = None
        self.start_leg_ik()
        self.robot = KinematicRobot(context=self.ros.context,
                                    parameter_overrides=sim_time_override())
        self.ros.executor.add_node(self.robot)
        keep = None if history else 1000
        self.commands: deque[np.ndarray] = deque(maxlen=keep)
        self.statuses: deque[DiagnosticStatus] = deque(maxlen=keep)
        self.command_count = 0
        self._history = history
        self.ros.helper.create_subscription(JointTrajectory, 'joint_trajectory', self._command,
                                            qos.JOINT_COMMAND)
        self.ros.helper.create_subscription(DiagnosticArray, '/diagnostics', self._status,
                                            qos.DIAGNOSTICS)
        self.ros.listen('walk/com_trajectory', MultiDOFJointTrajectory)
        self.ros.wait_for_subscribers('walk/com_trajectory')
        self.non_finite = self.out_of_limits = 0

    def start_leg_ik(self) -> None:
        """Start (or restart) leg_ik as the kinematic robot needs it."""
        if self.leg_ik is not None:
            self.ros.executor.remove_node(self.leg_ik)
            self.leg_ik.destroy_node()
        self.leg_ik = LegIkNode(context=self.ros.context, parameter_overrides=sim_time_override(
            startup_ramp_time=1.0, startup_wait=0.0, servo_compensation=self._compensation,
            **self._leg_ik_parameters))
        self.ros.executor.add_node(self.leg_ik)

    def start_planner(self, name: str = 'walk_planner', **parameters: Any) -> WalkPlannerNode:
        """
        Start a walk_planner (another one, or a restarted one).

        :param name: its node name.
        :param parameters: parameter overrides.
        :return: the node.
        """
        node = WalkPlannerNode(context=self.ros.context, parameter_overrides=sim_time_override(
                                   **{**self._planner_parameters, **parameters}),
                               cli_args=['--ros-args', '-r', f'__node:={name}'])
        self.ros.executor.add_node(node)
        return node

    def stop_planner(self, node: Node) -> None:
        """
        Stop a walk_planner (killed).

        :param node: the node.
        """
        self.ros.executor.remove_node(node)
        node.destroy_node()
        if node is self.planner:
            self.planner = None

    def _status(self, msg: DiagnosticArray) -> None:
        self.statuses.extend(msg.status)

    def _command(self, msg: JointTrajectory) -> None:
        q = np.array(msg.points[0].positions)
        self.commands.append(q)
        self.command_count += 1
        if not np.all(np.isfinite(q)):
            self.non_finite += 1
        elif self.leg_ik is not None:
            limiter = self.leg_ik.supervisor.limiter
            if np.any(q < limiter.lower - 1e-9) or np.any(q > limiter.upper + 1e-9):
                self.out_of_limits += 1

    def run(self, seconds: float, command: Twist | None = None) -> None:
        """
        Advance sim time servo period by servo period, commanding at 10 Hz.

        :param seconds: how long [s].
        :param command: cmd_vel sent every 0.1 s, or None for none.
        """
        for k in range(round(seconds / SERVO_PERIOD)):
            if command is not None and k % round(0.1 / SERVO_PERIOD) == 0:
                self.ros.cmd_pub.publish(command)
            before = self.command_count
            self.ros.sim_time += SERVO_PERIOD
            self.ros.publish_clock()

            def commanded(n: int = before) -> bool:
                return self.command_count > n

            self.ros.spin_until(commanded, timeout=0.3)
            # The other nodes' callbacks due at this instant run before the clock moves on
            # (waiting for leg_ik alone could starve the planner on a loaded machine).
            for _ in range(8):
                self.ros.executor.spin_once(timeout_sec=0.0)
        if not self._history:
            self.ros.received['walk/com_trajectory'].clear()

    def jump_clock(self, seconds: float) -> None:
        """
        Move the sim clock by ``seconds`` (negative: back).

        :param seconds: [s].
        """
        self.ros.sim_time += seconds
        self.ros.publish_clock()
        self.ros.spin_for(0.1)

    def last_status(self, suffix: str) -> DiagnosticStatus | None:
        """Return the last /diagnostics status whose name ends with ``suffix``."""
        return next((s for s in reversed(self.statuses) if s.name.endswith(suffix)), None)

    def largest_step(self, since: int = 0) -> float:
        """Return the largest change between consecutive joint commands from ``since`` [rad]."""
        q = np.array(list(self.commands)[since:])
        return float(np.abs(np.diff(q, axis=0)).max()) if len(q) > 1 else 0.0

    def alive(self) -> bool:
        """Return True when leg_ik still commands on a clock tick."""
        before = self.command_count
        self.run(0.05)
        return self.command_count > before

    def close(self) -> None:
        """Tear everything down."""
        for node in (self.leg_ik, self.robot):
            if node is not None:
                self.ros.executor.remove_node(node)
                node.destroy_node()
        if self.planner is None:
            # The harness destroys its node under test: give it one to destroy.
            self.ros.node = rclpy.create_node('placeholder', context=self.ros.context)
        self.ros.close()

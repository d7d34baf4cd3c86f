"""
An embedded default robot: joint commands in, joint states and an IMU out.

A kinematic stand-in for the real robot or a simulator: every joint is exactly where it was
last commanded and the torso is upright (which is what leg_ik commands), so the walking
nodes can run closed loop with no hardware.
"""

from __future__ import annotations

from typing import Any

from mpc_walking.ros import qos
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from trajectory_msgs.msg import JointTrajectory


class KinematicRobot(Node):
    """
    Echo joint commands as joint states and publish an upright IMU.

    :param rate_hz: state publishing rate [Hz].
    :param kwargs: passed to :class:`rclpy.node.Node`.
    """

    def __init__(self, rate_hz: float = 100.0, **kwargs: Any) -> None:
        super().__init__('kinematic_robot', **kwargs)
        self._names: list[str] = []
        self._positions: list[float] = []
        self._velocities: list[float] = []
        self.create_subscription(JointTrajectory, 'joint_trajectory', self._on_command,
                                 qos.JOINT_COMMAND)
        self._states = self.create_publisher(JointState, 'joint_states', qos.SENSOR)
        self._imu = self.create_publisher(Imu, 'imu/data', qos.SENSOR)
        self.create_timer(1.0 / rate_hz, self._on_timer)

    def _on_command(self, msg: JointTrajectory) -> None:
        if msg.points:
            self._names = list(msg.joint_names)
            self._positions = list(msg.points[0].positions)
            self._velocities = list(msg.points[0].velocities)

    def _on_timer(self) -> None:
        stamp = self.get_clock().now().to_msg()
        if self._names:
            state = JointState(name=self._names, position=self._positions,
                               velocity=self._velocities)
            state.header.stamp = stamp
            self._states.publish(state)
        imu = Imu()
        imu.header.stamp = stamp
        imu.header.frame_id = 'body_link'
        imu.orientation.w = 1.0
        imu.linear_acceleration.z = 9.81
        self._imu.publish(imu)

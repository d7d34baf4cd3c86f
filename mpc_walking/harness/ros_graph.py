"""
An in-process ROS graph: a private context and domain, and a simulated clock.

Used by the tests, the node benchmark and the demo. The nodes run with ``use_sim_time``;
:meth:`RosHarness.tick` advances /clock by one period and spins until a node has published,
so runs are faster than real time and deterministic.
"""

from __future__ import annotations

import itertools
import os
import time
from typing import Any, Callable

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from mpc_walking.core.trajectory import WalkTrajectory
from mpc_walking.ros import qos
from mpc_walking.ros.conversions import trajectory_from_msgs
from mpc_walking.ros.lean_executor import LeanExecutor
from mpc_walking.ros.robot_description import robot_description_path
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.utilities import try_shutdown
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

# Domain IDs 1..101 (higher ones can collide with ephemeral ports), spread by process.
_DOMAINS = itertools.count(os.getpid() % 101)


def sim_time_override(**values: Any) -> list[Parameter]:
    """
    Return parameter overrides with sim time on and the package's URDF file.

    The file, not the ``robot_description`` topic no test graph publishes: no wait.

    :param values: more parameters, name -> value.
    :return: the overrides.
    """
    values = {'robot_description_file': str(robot_description_path('')), **values}
    return [Parameter('use_sim_time', value=True)] + [Parameter(k, value=v)
                                                      for k, v in values.items()]


class RosHarness:
    """
    Own a context, the node under test, a helper node and a single-threaded executor.

    :param make_node: builds the node under test from a context and parameter overrides.
    :param cmd_vel_type: message type published on cmd_vel.
    :param parameters: parameter overrides for the node (sim time is always on).
    """

    def __init__(self, make_node: Callable[..., Node], cmd_vel_type: type = Twist,
                 **parameters: Any) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=next(_DOMAINS) % 101 + 1)
        self.node = make_node(context=self.context,
                              parameter_overrides=sim_time_override(**parameters))
        self.helper = rclpy.create_node('test_helper', context=self.context)
        self.executor = LeanExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.helper)
        self.clock_pub = self.helper.create_publisher(Clock, '/clock', 10)
        self.cmd_pub = self.helper.create_publisher(cmd_vel_type, 'cmd_vel', qos.COMMAND)
        self.received: dict[str, list[Any]] = {}
        # The first /clock goes out once the graph is connected (see sync_clock): one
        # published before discovery may or may not arrive, and runs would then differ.
        self.sim_time = 1.0
        self._synced = False

    def listen(self, topic: str, msg_type: type, qos_profile: Any = qos.PLAN) -> list[Any]:
        """
        Record every message on a topic.

        :param topic: topic name.
        :param msg_type: message class.
        :param qos_profile: subscription QoS.
        :return: the list the messages are appended to.
        """
        messages: list[Any] = self.received.setdefault(topic, [])
        self.helper.create_subscription(msg_type, topic, messages.append, qos_profile)
        return messages

    def listen_to_plans(self) -> None:
        """Record the walk planner's outputs."""
        self.listen('walk/com_trajectory', MultiDOFJointTrajectory)
        self.listen('walk/footsteps', MultiDOFJointTrajectory)
        self.listen('walk/markers', MarkerArray)
        self.listen('/diagnostics', DiagnosticArray, qos.DIAGNOSTICS)
        self.wait_for_subscribers('walk/com_trajectory')

    def wait_for_subscribers(self, topic: str, timeout: float = 5.0) -> None:
        """
        Spin until the node under test's publisher on ``topic`` is matched.

        :param topic: topic name.
        :param timeout: wall-time limit [s].
        """
        deadline = time.monotonic() + timeout
        while self.helper.count_publishers(topic) == 0 and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)
        self.spin_for(0.2)
        if not self._synced:
            self.sync_clock()

    def sync_clock(self, timeout: float = 5.0) -> None:
        """
        Publish the start time and spin until the node under test's clock shows it.

        :param timeout: wall-time limit [s].
        """
        target = round(self.sim_time * 1e9)
        deadline = time.monotonic() + timeout
        while (self.node.get_clock().now().nanoseconds != target
               and time.monotonic() < deadline):
            self.publish_clock()
            self.spin_for(0.02)
        self.spin_for(0.1)  # whatever the first time jump triggers runs now
        self._synced = True

    def publish_clock(self) -> None:
        """Publish the current simulated time on /clock."""
        nanoseconds = round(self.sim_time * 1e9)
        self.clock_pub.publish(Clock(clock=Time(sec=nanoseconds // 10**9,
                                                nanosec=nanoseconds % 10**9)))

    def spin_for(self, seconds: float) -> None:
        """
        Spin the executor for a wall-time duration.

        :param seconds: how long [s].
        """
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.005)

    def spin_until(self, condition: Callable[[], bool], timeout: float = 5.0) -> bool:
        """
        Spin until a condition holds.

        :param condition: checked after every spin.
        :param timeout: wall-time limit [s].
        :return: whether the condition held.
        """
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.005)
        return True

    def tick(self, count: int = 1, period: float = 0.1,
             topic: str = 'walk/com_trajectory') -> None:
        """
        Advance the simulated clock one period at a time, each time until ``topic`` grows.

        :param count: number of periods.
        :param period: clock step [s].
        :param topic: a recorded topic the node publishes once per period.
        """
        if not self._synced:
            self.sync_clock()
        messages = self.received[topic]
        for _ in range(count):
            before = len(messages)
            self.sim_time += period
            self.publish_clock()

            def arrived(n: int = before) -> bool:
                return len(messages) > n

            if not self.spin_until(arrived):
                raise TimeoutError(f'no message on {topic} at sim time {self.sim_time:.2f} s')

    def trajectory(self, index: int = -1) -> WalkTrajectory:
        """
        Return a recorded plan as a trajectory, waiting for its second half if needed.

        :param index: which recorded ``walk/com_trajectory`` (``listen_to_plans`` first).
        :return: that cycle's trajectory.
        :raises TimeoutError: when its ``walk/footsteps`` does not arrive.
        """
        com = self.received['walk/com_trajectory'][index]
        feet = self.received['walk/footsteps']

        def partner() -> Any:
            return next((f for f in reversed(feet) if f.header.stamp == com.header.stamp), None)

        if not self.spin_until(lambda: partner() is not None):
            raise TimeoutError('no walk/footsteps with the stamp of walk/com_trajectory')
        return trajectory_from_msgs(com, partner())

    def call(self, service_type: type, name: str, request: Any, timeout: float = 5.0) -> Any:
        """
        Call a service of the node under test from the helper and return the response.

        :param service_type: the service class.
        :param name: the service name.
        :param request: the request.
        :param timeout: wall-time limit for the service to appear, then for the response [s].
        :return: the response.
        :raises TimeoutError: when the service does not appear or does not answer.
        """
        client = self.helper.create_client(service_type, name)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise TimeoutError(f'no service {name}')
            future = client.call_async(request)
            if not self.spin_until(future.done, timeout):
                raise TimeoutError(f'no response from {name}')
            return future.result()
        finally:
            self.helper.destroy_client(client)

    def send(self, msg: Any) -> None:
        """
        Publish a command and let it reach the node.

        :param msg: a Twist (or any message for ``cmd_pub``).
        """
        if not self._synced:
            self.sync_clock()
        self.cmd_pub.publish(msg)
        self.spin_for(0.03)

    def close(self) -> None:
        """Tear everything down."""
        self.executor.shutdown()
        self.node.destroy_node()
        self.helper.destroy_node()
        try_shutdown(context=self.context)

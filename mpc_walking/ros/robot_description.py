"""
Find the robot description and build the robot model from ROS parameters.

The URDF comes from ``robot_description_file`` when it is set, else from the latched
``robot_description`` topic (robot_state_publisher's, or the launch file's
``robot_description_publisher``), so the nodes, robot_state_publisher and RViz see the same
robot. Nothing there within ``robot_description_wait``: the package's own URDF, with a warning.
"""

from __future__ import annotations

from pathlib import Path
import time
from typing import Any

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from mpc_walking.core.legs.robot_model import LegSpec, RobotModel
from mpc_walking.ros import qos
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import String

DEFAULT_URDF = 'op3_like.urdf'
TOPIC = 'robot_description'


def robot_description_path(configured: str) -> Path:
    """
    Return the URDF to load: the configured file, else the package's default.

    :param configured: a path, or '' for the default.
    :return: the path (installed share directory first, then the source tree).
    """
    if configured:
        return Path(configured).expanduser()
    try:
        return Path(get_package_share_directory('mpc_walking')) / 'urdf' / DEFAULT_URDF
    except (PackageNotFoundError, OSError):  # not installed, or no ament environment
        return Path(__file__).resolve().parents[2] / 'urdf' / DEFAULT_URDF


def receive_robot_description(node: Node, wait: float) -> str | None:
    """
    Return the URDF on the latched ``robot_description`` topic, waiting for it.

    Called while the node is built, before an executor spins it: it spins the node itself.

    :param node: the node (not yet added to an executor).
    :param wait: the longest wait, wall time [s].
    :return: the URDF (XML text), or None when nothing came.
    """
    received: list[str] = []

    def store(msg: String) -> None:
        received.append(msg.data)

    subscription = node.create_subscription(String, TOPIC, store, qos.DESCRIPTION)
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    deadline = time.monotonic() + wait
    try:
        while not received and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=min(0.05, wait))
    finally:
        executor.remove_node(node)
        node.destroy_subscription(subscription)
    return received[-1] if received else None


def robot_model(values: dict[str, Any], node: Node | None = None) -> RobotModel:
    """
    Build the robot model from leg_ik-style parameter values.

    :param values: name -> value (robot_description_file, robot_description_wait, leg joints,
        sole frames).
    :param node: the node building it: with no file configured, it reads the
        ``robot_description`` topic (without a node, the package's URDF).
    :return: the model.
    :raises ModelError: when the URDF is missing or its legs do not fit.
    """
    configured = str(values.get('robot_description_file', ''))
    left = LegSpec(tuple(values['left_leg_joints']), str(values['left_sole_frame']))
    right = LegSpec(tuple(values['right_leg_joints']), str(values['right_sole_frame']))
    if not configured and node is not None:
        wait = float(values.get('robot_description_wait', 0.0))
        description = receive_robot_description(node, wait) if wait > 0.0 else None
        if description is not None:
            node.get_logger().info(f'robot description from {node.resolve_topic_name(TOPIC)}')
            return RobotModel(description, left, right)
        node.get_logger().warning(
            f'no robot description on {node.resolve_topic_name(TOPIC)} within {wait:g} s: '
            f'using {robot_description_path("")} (set robot_description_file, or publish '
            'the URDF there)')
    return RobotModel(str(robot_description_path(configured)), left, right)

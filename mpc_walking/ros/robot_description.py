"""
Find the robot description and build the robot model from ROS parameters.

The URDF comes from ``robot_description_file`` when it is set, else from the latched
``robot_description`` topic (robot_state_publisher's, or the launch file's
``robot_description_publisher``), so the nodes, robot_state_publisher and RViz see the same
robot. With no file the nodes wait for the topic as long as it takes, logging every
:data:`WAIT_LOG_PERIOD` that they wait (as ros2_control's controller manager does): on a
loaded machine discovery alone took 1.5 s, and a node that gave up after 1 s ran the
package's URDF on someone else's robot. Only a positive ``robot_description_wait`` falls
back to the package's URDF after that long, with a warning.
"""

from __future__ import annotations

import math
from pathlib import Path
import time

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from mpc_walking.core.errors import ConfigError
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.ros import qos
from mpc_walking.ros.node_settings import RobotSettings
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import String

DEFAULT_URDF = 'op3_like.urdf'
PACKAGE = 'mpc_walking'
PACKAGE_URI = 'package://'
TOPIC = 'robot_description'
WAIT_LOG_PERIOD = 5.0
"""How often a node waiting for the robot description says so [s]."""


def robot_description_path(configured: str) -> Path:
    """
    Return the URDF to load: the configured file, else the package's default.

    :param configured: a path, a ``package://PACKAGE/PATH`` in a package's share directory
        (how a params file names a URDF it ships with), or '' for the default.
    :return: the path (installed share directory first, then, for this package, the
        source tree).
    :raises ConfigError: naming a package that is not installed.
    """
    package, path = PACKAGE, f'urdf/{DEFAULT_URDF}'
    if configured.startswith(PACKAGE_URI):
        package, _, path = configured[len(PACKAGE_URI):].partition('/')
    elif configured:
        return Path(configured).expanduser()
    try:
        return Path(get_package_share_directory(package)) / path
    except (PackageNotFoundError, OSError) as error:  # not installed, or no ament index
        if package != PACKAGE:
            raise ConfigError('robot_description_file', configured,
                              'a file, or package://PACKAGE/PATH of an installed package'
                              ) from error
        return Path(__file__).resolve().parents[2] / path


def receive_robot_description(node: Node, wait: float,
                              log_period: float = WAIT_LOG_PERIOD) -> str | None:
    """
    Return the URDF on the latched ``robot_description`` topic, waiting for it.

    Called while the node is built, before an executor spins it: it spins the node itself.

    :param node: the node (not yet added to an executor).
    :param wait: the longest wait, wall time (0: as long as it takes) [s].
    :param log_period: how often the wait is logged [s].
    :return: the URDF (XML text), or None when nothing came (or the context shut down).
    """
    received: list[str] = []

    def store(msg: String) -> None:
        received.append(msg.data)

    topic = node.resolve_topic_name(TOPIC)
    subscription = node.create_subscription(String, TOPIC, store, qos.DESCRIPTION)
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    start = time.monotonic()
    deadline = start + wait if wait > 0.0 else math.inf
    next_log = start + log_period
    try:
        while not received and time.monotonic() < deadline and node.context.ok():
            executor.spin_once(timeout_sec=0.05)
            if time.monotonic() >= next_log and not received:
                next_log += log_period
                node.get_logger().info(
                    f'waiting for the robot description on {topic} '
                    f'({time.monotonic() - start:.0f} s; set robot_description_file to read '
                    'a URDF file instead)')
    finally:
        executor.remove_node(node)
        node.destroy_subscription(subscription)
    return received[-1] if received else None


def robot_model(settings: RobotSettings, node: Node | None = None) -> RobotModel:
    """
    Build the robot model the robot settings name.

    :param settings: the description file or wait, the leg joints and sole frames.
    :param node: the node building it: with no file configured, it reads the
        ``robot_description`` topic (without a node, the package's URDF).
    :return: the model.
    :raises ModelError: when the URDF is missing or its legs do not fit.
    :raises RuntimeError: when the node was shut down while it waited.
    """
    configured = settings.robot_description_file
    if not configured and node is not None:
        wait = settings.robot_description_wait
        description = receive_robot_description(node, wait)
        if not node.context.ok():
            raise RuntimeError('shut down while waiting for the robot description')
        if description is not None:
            node.get_logger().info(f'robot description from {node.resolve_topic_name(TOPIC)}')
            return RobotModel(description, settings.left, settings.right)
        node.get_logger().warning(
            f'no robot description on {node.resolve_topic_name(TOPIC)} within {wait:g} s: '
            f'using {robot_description_path("")} (set robot_description_file, or publish '
            'the URDF there)')
    return RobotModel(str(robot_description_path(configured)), settings.left, settings.right)

"""
The ``robot_description_publisher`` node: a URDF file on the latched ``robot_description``.

What robot_state_publisher publishes, for a machine without it (the launch file starts this
node when robot_state_publisher is not installed). ``ros2 run mpc_walking
robot_description_publisher --ros-args -p robot_description_file:=robot.urdf``.
"""

from __future__ import annotations

from typing import Any

from mpc_walking.core.errors import ConfigError
from mpc_walking.ros import qos
from mpc_walking.ros.node_settings import RobotSettings
from mpc_walking.ros.parameters import build, declare, ParameterSpec
from mpc_walking.ros.robot_description import robot_description_path, TOPIC
from mpc_walking.ros.run import run_node
from rclpy.node import Node
from std_msgs.msg import String

PARAMETERS = (
    ParameterSpec('robot_description_file', '', 'URDF to publish (empty: the package default)',
                  owner=RobotSettings, field='robot_description_file'),
)


class RobotDescriptionPublisherNode(Node):
    """
    Publish a URDF file once, latched.

    :param kwargs: passed to :class:`rclpy.node.Node`.
    :raises ConfigError: when the file cannot be read.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('robot_description_publisher', **kwargs)
        settings = build(RobotSettings, PARAMETERS, declare(self, PARAMETERS))
        path = robot_description_path(settings.robot_description_file)
        try:
            self.description = path.read_text()
        except OSError as error:
            raise ConfigError('robot_description_file', str(path),
                              f'a readable URDF ({error.strerror})') from error
        publisher = self.create_publisher(String, TOPIC, qos.DESCRIPTION)
        publisher.publish(String(data=self.description))
        self.get_logger().info(f'{path} on {publisher.topic_name}')


def main(args: list[str] | None = None) -> None:
    """
    Run the node until shutdown (``ros2 run mpc_walking robot_description_publisher``).

    :param args: command-line arguments (ROS arguments included).
    """
    run_node(RobotDescriptionPublisherNode, 'robot_description_publisher', args)


if __name__ == '__main__':
    main()

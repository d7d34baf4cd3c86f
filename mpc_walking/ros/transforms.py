"""
TF: ``odom -> base`` from the leg odometry and, optionally, the base to the soles.

A thin optional layer: ``tf2_msgs`` comes with every Jazzy install but has no PyPI wheel
(``interfaces/build_tf2_msgs.py`` generates it here); without it the node logs once and
publishes no TF, everything else unchanged.
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TransformStamped
from mpc_walking.core.geometry import rotation_quaternion
from mpc_walking.ros import qos
from nav_msgs.msg import Odometry
import numpy as np
from numpy.typing import NDArray
from rclpy.node import Node

try:
    from tf2_msgs.msg import TFMessage
except ImportError:  # a machine without tf2_msgs: the layer stays off
    TFMessage = None

FloatArray = NDArray[np.float64]


def transform_msg(stamp: Time, parent: str, child: str, position: FloatArray,
                  rotation: FloatArray) -> TransformStamped:
    """
    Return one transform.

    :param stamp: its time.
    :param parent: the parent frame.
    :param child: the child frame.
    :param position: the child's origin in the parent [m].
    :param rotation: the child's orientation in the parent (3x3).
    :return: the message.
    """
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = parent
    msg.child_frame_id = child
    msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = (
        float(v) for v in position)
    q = msg.transform.rotation
    q.x, q.y, q.z, q.w = (float(v) for v in rotation_quaternion(rotation))
    return msg


def odometry_transform(odometry: Odometry) -> TransformStamped:
    """
    Return the odometry's pose as the transform ``header.frame_id -> child_frame_id``.

    :param odometry: the odometry message.
    :return: the transform, same stamp and pose.
    """
    msg = TransformStamped()
    msg.header = odometry.header
    msg.child_frame_id = odometry.child_frame_id
    position, orientation = odometry.pose.pose.position, odometry.pose.pose.orientation
    msg.transform.translation.x = position.x
    msg.transform.translation.y = position.y
    msg.transform.translation.z = position.z
    msg.transform.rotation = orientation
    return msg


class TfPublisher:
    """
    Publish transforms on ``/tf`` where ``tf2_msgs`` is installed.

    :param node: the node publishing.
    """

    def __init__(self, node: Node) -> None:
        if TFMessage is None:
            node.get_logger().warning('tf2_msgs is not installed: no TF published (odom and '
                                      'everything else are)')
            self._publisher = None
        else:
            self._publisher = node.create_publisher(TFMessage, '/tf', qos.TF)

    @property
    def available(self) -> bool:
        """Return whether TF is published."""
        return self._publisher is not None

    def publish(self, transforms: list[TransformStamped]) -> None:
        """
        Publish transforms in one message.

        :param transforms: the transforms.
        """
        if self._publisher is not None and transforms:
            self._publisher.publish(TFMessage(transforms=transforms))

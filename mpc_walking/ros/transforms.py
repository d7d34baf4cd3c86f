"""
TF: ``odom -> base`` from the leg odometry and, optionally, the base to the soles.

A thin optional layer: ``tf2_msgs`` comes with every Jazzy install but has no PyPI wheel
(``interfaces/build_tf2_msgs.py`` generates it here); without it the node logs once and
publishes no TF, everything else unchanged.
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from mpc_walking.ros import qos
from mpc_walking.ros.plan_serialization import transforms_bytes
import numpy as np
from numpy.typing import NDArray
from rclpy.node import Node

try:
    from tf2_msgs.msg import TFMessage
except ImportError:  # a machine without tf2_msgs: the layer stays off
    TFMessage = None

FloatArray = NDArray[np.float64]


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

    def publish_poses(self, stamp: Time, transforms: list[tuple[str, str, list[float]]]
                      ) -> None:
        """
        Publish transforms sharing a stamp in one message, written as CDR bytes (100 Hz).

        :param stamp: their stamp.
        :param transforms: (parent, child, ``[x, y, z, qx, qy, qz, qw]``) each.
        """
        if self._publisher is not None and transforms:
            self._publisher.publish(transforms_bytes(stamp, transforms))

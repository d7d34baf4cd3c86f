"""
leg_ik's joint commands written as CDR bytes, for ``Publisher.publish(bytes)``.

At 200 Hz, building a JointTrajectory message object and rclpy's conversion of it at
publish cost 0.3 ms a command, 6 % of a core. The joint names and the command period never
change: their bytes are written once, and a command is the stamp, that prefix and the
numbers. The bytes are what rclpy makes of the objects (a test deserialises them).
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from mpc_walking.ros.cdr_writer import CdrWriter
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class JointTrajectoryBytes:
    """
    One-point trajectory_msgs/JointTrajectory commands in a fixed joint order.

    :param joint_names: the commanded joints, in order.
    :param time_from_start: the point's time from the stamp (the servo period) [s].
    """

    def __init__(self, joint_names: tuple[str, ...], time_from_start: float) -> None:
        self.joint_names = joint_names
        prefix = CdrWriter()
        prefix.time(0, 0)
        prefix.string('')
        prefix.strings(list(joint_names))
        prefix.uint32(1)    # one point
        # What follows the stamp: its bytes do not depend on the stamp (8 bytes, aligned).
        self._prefix = prefix.serialized()[12:]
        nanoseconds = round(time_from_start * 1e9)
        self._time_from_start = divmod(nanoseconds, 1_000_000_000)

    def __call__(self, stamp: Time, positions: FloatArray, velocities: FloatArray) -> bytes:
        """
        Return a command's bytes.

        :param stamp: the header stamp.
        :param positions: joint positions, the configured order [rad].
        :param velocities: joint velocities [rad/s].
        :return: the serialised JointTrajectory.
        """
        writer = CdrWriter()
        writer.time(stamp.sec, stamp.nanosec)
        writer.append_unaligned(self._prefix)
        for values in (positions, velocities):
            writer.uint32(len(values))
            writer.doubles(np.ascontiguousarray(values, dtype='<f8'))
        writer.uint32(0)    # no accelerations
        writer.uint32(0)    # no efforts
        writer.time(*self._time_from_start)
        return writer.serialized()


def float64_array_bytes(values: FloatArray) -> bytes:
    """
    Return a std_msgs/Float64MultiArray of the values (no layout dimensions) as CDR bytes.

    :param values: the data.
    :return: the serialised message.
    """
    writer = CdrWriter()
    writer.uint32(0)    # layout.dim: empty
    writer.uint32(0)    # layout.data_offset
    writer.uint32(len(values))
    writer.doubles(np.ascontiguousarray(values, dtype='<f8'))
    return writer.serialized()

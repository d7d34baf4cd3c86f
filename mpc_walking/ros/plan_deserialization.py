"""
Plan messages read straight from their CDR bytes (a raw subscription), into plain arrays.

rclpy turns a received 31-point ``walk/com_trajectory`` into some 400 Python message objects
(1 ms, a fifth of leg_ik's load); leg_ik needs a dozen numbers per point. The reader walks
the bytes as CDR lays them out (:mod:`mpc_walking.ros.cdr_writer`), checks every count
against the bytes left, and yields the same :class:`DecodedTrajectory` that
:func:`decoded_from_msg` makes of a message object, so both are validated by the same code.
"""

from __future__ import annotations

from dataclasses import dataclass
import struct

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

_TRANSFORM, _TWIST = 7, 6
"""Doubles per geometry_msgs Transform (translation, quaternion) and Twist."""
_MAX_STRING = 1 << 16
"""Longer strings (a joint or frame name) are not read: the message is malformed [bytes]."""


class CdrError(ValueError):
    """
    The bytes are not a CDR message of the expected type.

    :param reason: what is wrong.
    """


@dataclass(frozen=True)
class DecodedPoint:
    """
    A trajectory_msgs/MultiDOFJointTrajectoryPoint as arrays.

    :param transforms: one row per joint, ``[x, y, z, qx, qy, qz, qw]``, (k, 7).
    :param velocities: one row per joint, ``[linear xyz, angular xyz]``, (k, 6).
    :param accelerations: the same for the accelerations.
    :param time_from_start: [s].
    """

    transforms: FloatArray
    velocities: FloatArray
    accelerations: FloatArray
    time_from_start: float


@dataclass(frozen=True)
class DecodedTrajectory:
    """
    A trajectory_msgs/MultiDOFJointTrajectory as arrays.

    :param stamp: the header stamp [s].
    :param joint_names: the joints.
    :param points: the points.
    :param frame_id: the header's frame.
    """

    stamp: float
    joint_names: tuple[str, ...]
    points: tuple[DecodedPoint, ...]
    frame_id: str = ''


class _Reader:
    """Read CDR values in order, aligned from the start of the payload."""

    def __init__(self, data: bytes) -> None:
        if len(data) < 4:
            raise CdrError(f'{len(data)} bytes: shorter than the CDR encapsulation header')
        if data[:2] != b'\x00\x01':
            raise CdrError(f'unsupported CDR encapsulation 0x{data[:2].hex()} (plain '
                           'little-endian CDR, 0x0001, expected)')
        self.data = data
        self.offset = 4

    def _align(self, size: int) -> None:
        self.offset += -(self.offset - 4) % size

    def _take(self, size: int) -> int:
        start = self.offset
        if start + size > len(self.data):
            raise CdrError('truncated')
        self.offset = start + size
        return start

    def uint32(self) -> int:
        self._align(4)
        return int(struct.unpack_from('<I', self.data, self._take(4))[0])

    def time(self) -> float:
        self._align(4)
        seconds, nanoseconds = struct.unpack_from('<iI', self.data, self._take(8))
        return float(seconds + nanoseconds * 1e-9)

    def string(self) -> str:
        length = self.uint32()
        if not 1 <= length <= _MAX_STRING:
            raise CdrError('bad string length')
        start = self._take(length)
        raw = self.data[start:start + length]
        if raw[-1:] != b'\x00':
            raise CdrError('string without its terminating NUL')
        return raw[:-1].decode('utf-8', errors='replace')

    def count(self, least_size: int) -> int:
        count = self.uint32()
        if count * least_size > len(self.data) - self.offset:
            raise CdrError('a sequence longer than the bytes left')
        return count

    def doubles(self, rows: int, width: int) -> FloatArray:
        if rows == 0:
            return np.zeros((0, width))
        self._align(8)
        size = rows * width * 8
        start = self._take(size)
        return np.frombuffer(self.data, '<f8', rows * width, start).reshape(rows, width)


def read_multi_dof_trajectory(data: bytes) -> DecodedTrajectory:
    """
    Read a serialised trajectory_msgs/MultiDOFJointTrajectory.

    :param data: the CDR bytes, as a raw subscription receives them.
    :return: the message as arrays.
    :raises CdrError: when the bytes are not such a message (truncated, inconsistent).
    """
    reader = _Reader(data)
    stamp = reader.time()
    frame_id = reader.string()
    names = tuple(reader.string() for _ in range(reader.count(5)))
    points = []
    for _ in range(reader.count(20)):
        transforms = reader.doubles(reader.count(_TRANSFORM * 8), _TRANSFORM)
        velocities = reader.doubles(reader.count(_TWIST * 8), _TWIST)
        accelerations = reader.doubles(reader.count(_TWIST * 8), _TWIST)
        points.append(DecodedPoint(transforms, velocities, accelerations, reader.time()))
    return DecodedTrajectory(stamp, names, tuple(points), frame_id)

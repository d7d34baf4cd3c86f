"""
The plan messages written straight as CDR bytes, for ``Publisher.publish(bytes)``.

Built as Python message objects, a 31-point ``walk/com_trajectory`` costs 1.2 ms and rclpy's
conversion of those objects at publish 0.9 ms: most of the walk_planner's cycle. The same
bytes written from the trajectory's arrays take a fraction of that, and rclpy publishes
bytes as they are. They are what rclpy's own serialisation makes of
:func:`~mpc_walking.ros.conversions.com_trajectory_msg` and
:func:`~mpc_walking.ros.conversions.footsteps_msg` (a test deserialises them and compares),
so a subscriber sees no difference.

CDR as DDS sends it (XCDR1, little endian): a 4-byte encapsulation header, then each value
aligned to its size from the start of the payload, strings as a length (terminating NUL
included) and the bytes, sequences as a count and the elements.
"""

from __future__ import annotations

import math
import struct

from builtin_interfaces.msg import Time
from mpc_walking.core.trajectory import WalkTrajectory
from mpc_walking.core.walk_types import Side
from mpc_walking.ros.conversions import COM_JOINTS, FOOT_JOINTS
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

_ENCAPSULATION = b'\x00\x01\x00\x00'
"""CDR, little endian."""
_NANOSECONDS = 1_000_000_000


class CdrWriter:
    """Append CDR values to a buffer."""

    def __init__(self) -> None:
        self._buffer = bytearray(_ENCAPSULATION)

    def _align(self, size: int) -> None:
        padding = -(len(self._buffer) - len(_ENCAPSULATION)) % size
        if padding:
            self._buffer += bytes(padding)

    def uint32(self, value: int) -> None:
        """
        Append an unsigned 32-bit integer.

        :param value: the value.
        """
        self._align(4)
        self._buffer += struct.pack('<I', value)

    def time(self, seconds: int, nanoseconds: int) -> None:
        """
        Append a builtin_interfaces Time or Duration.

        :param seconds: int32 seconds.
        :param nanoseconds: uint32 nanoseconds.
        """
        self._align(4)
        self._buffer += struct.pack('<iI', seconds, nanoseconds)

    def string(self, text: str) -> None:
        """
        Append a string.

        :param text: the string.
        """
        data = text.encode() + b'\x00'
        self.uint32(len(data))
        self._buffer += data

    def header(self, stamp: Time, frame: str) -> None:
        """
        Append a std_msgs Header.

        :param stamp: its time.
        :param frame: its frame id.
        """
        self.time(stamp.sec, stamp.nanosec)
        self.string(frame)

    def strings(self, texts: tuple[str, ...] | list[str]) -> None:
        """
        Append a sequence of strings.

        :param texts: the strings.
        """
        self.uint32(len(texts))
        for text in texts:
            self.string(text)

    def doubles(self, values: FloatArray) -> None:
        """
        Append 64-bit floats: one or more nested messages made of doubles only.

        :param values: the values, in field order.
        """
        self._align(8)
        self._buffer += values.tobytes()

    def append(self, data: bytes) -> None:
        """
        Append bytes laid out by the caller (aligned as CDR asks from here).

        :param data: the bytes.
        """
        self._align(8)
        self._buffer += data

    def serialized(self) -> bytes:
        """Return the serialised message."""
        return bytes(self._buffer)


def _durations(seconds: FloatArray) -> list[tuple[int, int]]:
    # As conversions.duration(): rounded to the nanosecond, nanosec in [0, 1e9).
    return [divmod(round(at * 1e9), _NANOSECONDS) for at in seconds.tolist()]


# A CoM trajectory point starting 8-aligned: counts padded to the doubles that follow.
_COM_POINT = np.dtype({
    'names': ['transforms_count', 'transforms', 'velocities_count', 'velocities',
              'accelerations_count', 'accelerations', 'sec', 'nanosec'],
    'formats': ['<u4', ('<f8', 14), '<u4', ('<f8', 12), '<u4', ('<f8', 12), '<i4', '<u4'],
    'offsets': [0, 8, 120, 128, 224, 232, 328, 332],
    'itemsize': 336})


def com_trajectory_bytes(trajectory: WalkTrajectory, stamp: Time, frame: str) -> bytes:
    """
    Return ``com_trajectory_msg(trajectory, stamp, frame)`` serialised.

    :param trajectory: the trajectory.
    :param stamp: its start time (the cycle's).
    :param frame: the world frame id.
    :return: the CDR bytes of the MultiDOFJointTrajectory.
    """
    n = len(trajectory.sample_times)
    # Per point: two Transforms (CoM, ZMP: translation then unit quaternion), two Twists
    # of velocities (the CoM's linear one, the ZMP's zero) and two of accelerations.
    points = np.zeros(n, dtype=_COM_POINT)
    points['transforms_count'] = points['velocities_count'] = 2
    points['accelerations_count'] = 2
    transforms = points['transforms']
    transforms[:, 0:3] = trajectory.com_position
    transforms[:, 7:9] = trajectory.zmp
    transforms[:, 6] = transforms[:, 13] = 1.0
    points['velocities'][:, 0:3] = trajectory.com_velocity
    points['accelerations'][:, 0:3] = trajectory.com_acceleration
    points['sec'], points['nanosec'] = np.array(_durations(trajectory.sample_times)).T
    writer = CdrWriter()
    writer.header(stamp, frame)
    writer.strings(COM_JOINTS)
    writer.uint32(n)
    # The first point follows the count: written field by field, it ends 8-aligned (a
    # point is a multiple of 8 long), and from there every point has the layout above.
    first = points[0]
    for count, values in (('transforms_count', 'transforms'),
                          ('velocities_count', 'velocities'),
                          ('accelerations_count', 'accelerations')):
        writer.uint32(int(first[count]))
        writer.doubles(first[values])
    writer.time(int(first['sec']), int(first['nanosec']))
    writer.append(points[1:].tobytes())
    return writer.serialized()


def _foot(values: FloatArray, x: float, y: float, yaw: float) -> None:
    values[:] = (x, y, 0.0, 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def footsteps_bytes(trajectory: WalkTrajectory, stamp: Time, frame: str) -> bytes:
    """
    Return ``footsteps_msg(trajectory, stamp, frame)`` serialised.

    :param trajectory: the trajectory.
    :param stamp: its start time (the cycle's).
    :param frame: the world frame id.
    :return: the CDR bytes of the MultiDOFJointTrajectory.
    """
    steps = trajectory.steps
    order = (Side.LEFT, Side.RIGHT) if not steps else (steps[0].side.other, steps[0].side)
    feet = {Side.LEFT: trajectory.feet[0], Side.RIGHT: trajectory.feet[1]}
    points: list[tuple[float, FloatArray]] = []

    def point(at: float) -> None:
        values = np.empty(14)
        for k, side in enumerate(order):
            foot = feet[side]
            _foot(values[7 * k:7 * k + 7], foot.x, foot.y, foot.yaw)
        points.append((at, values))

    if not steps:
        point(0.0)
    for step in steps:
        point(step.lift_off - trajectory.start)
        feet[step.side] = step.target
        point(step.touchdown - trajectory.start)
    writer = CdrWriter()
    writer.header(stamp, frame)
    writer.strings([FOOT_JOINTS[side] for side in order])
    writer.uint32(len(points))
    durations = _durations(np.array([at for at, _ in points]))
    for (_, values), (sec, nanosec) in zip(points, durations):
        writer.uint32(2)
        writer.doubles(values)
        writer.uint32(0)    # no velocities
        writer.uint32(0)    # no accelerations
        writer.time(sec, nanosec)
    return writer.serialized()

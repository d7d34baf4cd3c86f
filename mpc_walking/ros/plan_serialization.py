"""
The plan and odometry messages written straight as CDR bytes, for ``Publisher.publish(bytes)``.

Built as Python message objects, a 31-point ``walk/com_trajectory`` costs 1.2 ms and rclpy's
conversion of those objects at publish 0.9 ms: most of the walk_planner's cycle. The same
bytes written from the trajectory's arrays take a fraction of that, and rclpy publishes
bytes as they are. They are what rclpy's own serialisation makes of
:func:`~mpc_walking.ros.conversions.com_trajectory_msg` and
:func:`~mpc_walking.ros.conversions.footsteps_msg` (a test deserialises them and compares),
so a subscriber sees no difference.

The layout is CDR's (:mod:`mpc_walking.ros.cdr_writer`).
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from mpc_walking.core.estimation.leg_odometry import OdometryPose
from mpc_walking.core.trajectory import WalkTrajectory
from mpc_walking.core.walk_types import Side
from mpc_walking.ros.cdr_writer import CdrWriter
from mpc_walking.ros.conversions import COM_JOINTS, FOOT_JOINTS, odometry_values
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

_NANOSECONDS = 1_000_000_000


def _durations(seconds: FloatArray) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    # As conversions.duration(): rounded (half to even, as round()) to the nanosecond,
    # nanosec in [0, 1e9).
    nanoseconds = np.rint(seconds * 1e9).astype(np.int64)
    return nanoseconds // _NANOSECONDS, nanoseconds % _NANOSECONDS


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
    points['sec'], points['nanosec'] = _durations(trajectory.sample_times)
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


# A footstep plan point starting 8-aligned: both soles' transforms, no velocities, no
# accelerations, the time from the start.
_FOOTSTEP_POINT = np.dtype({
    'names': ['transforms_count', 'transforms', 'velocities_count', 'accelerations_count',
              'sec', 'nanosec'],
    'formats': ['<u4', ('<f8', 14), '<u4', '<u4', '<i4', '<u4'],
    'offsets': [0, 8, 120, 124, 128, 132],
    'itemsize': 136})


def _foot(x: float, y: float, yaw: float) -> tuple[float, ...]:
    return (x, y, 0.0, 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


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
    first, second = (0, 1) if order[0] is Side.LEFT else (1, 0)
    feet = [_foot(f.x, f.y, f.yaw) for f in trajectory.feet]
    times, transforms = [], []
    if not steps:
        times.append(0.0)
        transforms.append(feet[first] + feet[second])
    for step in steps:
        times.append(step.lift_off - trajectory.start)
        transforms.append(feet[first] + feet[second])
        target = step.target
        feet[0 if step.side is Side.LEFT else 1] = _foot(target.x, target.y, target.yaw)
        times.append(step.touchdown - trajectory.start)
        transforms.append(feet[first] + feet[second])
    points = np.zeros(len(times), dtype=_FOOTSTEP_POINT)
    points['transforms_count'] = 2
    points['transforms'] = transforms
    points['sec'], points['nanosec'] = _durations(np.array(times))
    writer = CdrWriter()
    writer.header(stamp, frame)
    writer.strings([FOOT_JOINTS[side] for side in order])
    writer.uint32(len(times))
    # As in com_trajectory_bytes: the first point field by field, then the layout.
    head = points[0]
    writer.uint32(2)
    writer.doubles(head['transforms'])
    writer.uint32(0)    # no velocities
    writer.uint32(0)    # no accelerations
    writer.time(int(head['sec']), int(head['nanosec']))
    writer.append(points[1:].tobytes())
    return writer.serialized()


def odometry_bytes(pose: OdometryPose, stamp: Time, frame: str, child: str) -> bytes:
    """
    Return ``odometry_msg(pose, stamp, frame, child)`` serialised (100 Hz: 0.3 ms as objects).

    :param pose: the odometry's pose and twist.
    :param stamp: header stamp.
    :param frame: the odometry frame.
    :param child: the torso frame.
    :return: the CDR bytes of the nav_msgs/Odometry.
    """
    values, pose_covariance, twist, twist_covariance = odometry_values(pose)
    writer = CdrWriter()
    writer.header(stamp, frame)
    writer.string(child)
    # PoseWithCovariance and TwistWithCovariance are doubles only: one run each.
    writer.doubles(np.array(values + pose_covariance))
    writer.doubles(np.array(twist + twist_covariance))
    return writer.serialized()


def transforms_bytes(stamp: Time, transforms: list[tuple[str, str, list[float]]]) -> bytes:
    """
    Return a tf2_msgs/TFMessage of transforms sharing a stamp, serialised.

    :param stamp: the transforms' stamp.
    :param transforms: (parent frame, child frame, ``[x, y, z, qx, qy, qz, qw]``) each.
    :return: the CDR bytes.
    """
    writer = CdrWriter()
    writer.uint32(len(transforms))
    for parent, child, values in transforms:
        writer.header(stamp, parent)
        writer.string(child)
        writer.doubles(np.array(values, dtype=np.float64))
    return writer.serialized()

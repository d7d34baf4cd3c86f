"""
Conversions between ROS messages and core types (both directions).

Plans are published as standard trajectory_msgs/MultiDOFJointTrajectory messages:

- ``walk/com_trajectory``: joint names ``[com, zmp]``, N+1 points at ``i T``; the CoM
  transform (z = h), its velocity and acceleration, and the planned ZMP (z = 0). With the
  jerk constant over each sample this is enough to evaluate the CoM exactly in between.
- ``walk/footsteps``: joint names ``[left_foot, right_foot]``; point 0 at time 0 holds the
  support foot and the swing foot where it lifted off, then one point per real touchdown (the
  pinned weight-shift "step" is omitted) holding both feet after it.
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Quaternion, Transform, Twist, TwistStamped, Vector3
from mpc_walking.core.errors import MpcWalkingError
from mpc_walking.core.footsteps import Footstep, Side
from mpc_walking.core.plan_sampling import ComPlan, FootstepPlan
from mpc_walking.core.walk_plan import VelocityCommand, WalkPlan
import numpy as np
from numpy.typing import NDArray
from std_msgs.msg import Header
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

FloatArray = NDArray[np.float64]

COM_JOINTS = ('com', 'zmp')
FOOT_JOINTS = ('left_foot', 'right_foot')


class PlanMessageError(MpcWalkingError, ValueError):
    """
    A received plan message is malformed.

    :param topic: what was being read.
    :param reason: what is wrong with it.
    """

    def __init__(self, topic: str, reason: str) -> None:
        self.topic = topic
        self.reason = reason
        super().__init__(f'{topic}: {reason}')


def twist_to_command(msg: Twist | TwistStamped) -> VelocityCommand:
    """
    Return the robot-frame velocity command of a Twist (or TwistStamped).

    :param msg: linear.x forward, linear.y left [m/s], angular.z yaw rate [rad/s].
    :return: the command (possibly non-finite: the command filter rejects those).
    """
    twist = msg.twist if isinstance(msg, TwistStamped) else msg
    return VelocityCommand(float(twist.linear.x), float(twist.linear.y), float(twist.angular.z))


def duration(seconds: float) -> Duration:
    """
    Return a Duration message.

    :param seconds: a non-negative duration [s].
    :return: the message.
    """
    nanoseconds = max(0, round(seconds * 1e9))
    return Duration(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def seconds_of(stamp: Time | Duration) -> float:
    """
    Return a Time or Duration message in seconds.

    :param stamp: the message.
    :return: seconds.
    """
    return stamp.sec + stamp.nanosec * 1e-9


def yaw_quaternion(yaw: float) -> Quaternion:
    """
    Return the quaternion of a rotation about z.

    :param yaw: angle [rad].
    :return: the quaternion message.
    """
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def quaternion_yaw(q: Quaternion) -> float:
    """
    Return the yaw of a quaternion [rad].

    :param q: the quaternion message.
    :return: the rotation about z, ZYX convention.
    """
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _vector(x: float, y: float, z: float = 0.0) -> Vector3:
    return Vector3(x=float(x), y=float(y), z=float(z))


def com_trajectory_msg(plan: WalkPlan, stamp: Time, frame: str,
                       com_height: float) -> MultiDOFJointTrajectory:
    """
    Return the CoM and ZMP trajectory of a plan.

    :param plan: the plan.
    :param stamp: the cycle's time.
    :param frame: the world frame id.
    :param com_height: h, the CoM's z [m].
    :return: the message.
    """
    msg = MultiDOFJointTrajectory(header=Header(stamp=stamp, frame_id=frame),
                                  joint_names=list(COM_JOINTS))
    still = Twist()
    for i in range(plan.com_position.shape[0]):
        com, zmp = plan.com_position[i], plan.zmp[i]
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[Transform(translation=_vector(com[0], com[1], com_height)),
                        Transform(translation=_vector(zmp[0], zmp[1]))],
            velocities=[Twist(linear=_vector(*plan.com_velocity[i])), still],
            accelerations=[Twist(linear=_vector(*plan.com_acceleration[i])), still],
            time_from_start=duration(i * plan.sample_period)))
    return msg


def _foot_transform(foot: Footstep) -> Transform:
    return Transform(translation=_vector(foot.x, foot.y), rotation=yaw_quaternion(foot.yaw))


def _feet_point(feet: dict[Side, Footstep], at: float) -> MultiDOFJointTrajectoryPoint:
    return MultiDOFJointTrajectoryPoint(
        transforms=[_foot_transform(feet[Side.LEFT]), _foot_transform(feet[Side.RIGHT])],
        time_from_start=duration(at))


def footsteps_msg(plan: WalkPlan, stamp: Time, frame: str) -> MultiDOFJointTrajectory:
    """
    Return the footstep plan: current feet, then both feet after each real touchdown.

    :param plan: the plan.
    :param stamp: the cycle's time.
    :param frame: the world frame id.
    :return: the message.
    """
    msg = MultiDOFJointTrajectory(header=Header(stamp=stamp, frame_id=frame),
                                  joint_names=list(FOOT_JOINTS))
    feet = {plan.support_foot.side: plan.support_foot, plan.lift_off_foot.side: plan.lift_off_foot}
    msg.points.append(_feet_point(feet, 0.0))
    planned = zip(plan.footsteps, plan.touchdown_times)
    if plan.starting:
        # Footstep 1 is the first support foot pinned in place: a weight shift, no step.
        next(planned, None)
    for foot, touchdown in planned:
        feet = {**feet, foot.side: foot}
        msg.points.append(_feet_point(feet, touchdown - plan.time))
    return msg


def _finite(values: list[float], topic: str) -> None:
    if not np.all(np.isfinite(values)):
        raise PlanMessageError(topic, 'contains NaN or infinite values')


def _check_times(times: FloatArray, topic: str) -> None:
    if times[0] != 0.0 or np.any(np.diff(times) <= 0.0):
        raise PlanMessageError(topic, 'times must start at 0 and increase')


def _check_shape(msg: MultiDOFJointTrajectory, topic: str, joints: tuple[str, str],
                 min_points: int) -> None:
    if tuple(msg.joint_names) != joints:
        raise PlanMessageError(topic, f'joint_names {list(msg.joint_names)} != {joints}')
    if len(msg.points) < min_points:
        raise PlanMessageError(topic, f'needs at least {min_points} point(s)')


def com_trajectory_from_msg(msg: MultiDOFJointTrajectory) -> ComPlan:
    """
    Read and validate a ``walk/com_trajectory`` message.

    :param msg: the message.
    :return: the sampled trajectory.
    :raises PlanMessageError: on wrong joint names, missing fields, NaN or bad times.
    """
    topic = 'walk/com_trajectory'
    _check_shape(msg, topic, COM_JOINTS, 2)
    rows = []
    for point in msg.points:
        if (len(point.transforms) != 2 or len(point.velocities) < 1
                or len(point.accelerations) < 1):
            raise PlanMessageError(topic, 'each point needs 2 transforms, a velocity and an '
                                   'acceleration')
        c, z = point.transforms[0].translation, point.transforms[1].translation
        v, a = point.velocities[0].linear, point.accelerations[0].linear
        rows.append([seconds_of(point.time_from_start), c.x, c.y, c.z, v.x, v.y, v.z,
                     a.x, a.y, a.z, z.x, z.y])
    data = np.array(rows)
    _finite(data.ravel().tolist(), topic)
    _check_times(data[:, 0], topic)
    return ComPlan(seconds_of(msg.header.stamp), data[:, 0], data[:, 1:4], data[:, 4:7],
                   data[:, 7:10], data[:, 10:12])


def footsteps_from_msg(msg: MultiDOFJointTrajectory) -> FootstepPlan:
    """
    Read and validate a ``walk/footsteps`` message.

    :param msg: the message.
    :return: the footstep sequence.
    :raises PlanMessageError: on wrong joint names, missing transforms, NaN or bad times.
    """
    topic = 'walk/footsteps'
    _check_shape(msg, topic, FOOT_JOINTS, 1)
    times, feet = [], []
    for point in msg.points:
        if len(point.transforms) != 2:
            raise PlanMessageError(topic, 'each point needs 2 transforms')
        pair = []
        for transform, side in zip(point.transforms, (Side.LEFT, Side.RIGHT)):
            t, q = transform.translation, transform.rotation
            _finite([t.x, t.y, q.x, q.y, q.z, q.w], topic)
            pair.append(Footstep(float(t.x), float(t.y), quaternion_yaw(q), side))
        times.append(seconds_of(point.time_from_start))
        feet.append((pair[0], pair[1]))
    time_array = np.array(times)
    _check_times(time_array, topic)
    return FootstepPlan(seconds_of(msg.header.stamp), time_array, tuple(feet))

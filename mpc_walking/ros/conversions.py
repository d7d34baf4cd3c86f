"""
Conversions between ROS messages and core types (both directions).

A :class:`~mpc_walking.core.trajectory.WalkTrajectory` is published as two standard
trajectory_msgs/MultiDOFJointTrajectory messages with the same header stamp (the plan's
time); ``time_from_start`` is relative to it:

- ``walk/com_trajectory``: joint names ``[com, zmp]``, N+1 points at ``i T``; the CoM
  transform (z = h), its velocity and acceleration, and the planned ZMP (z = 0). With the
  jerk constant over each sample this is enough to evaluate the CoM exactly in between.
- ``walk/footsteps``: the contact schedule. Joint names ``[left_foot, right_foot]`` or
  ``[right_foot, left_foot]``: the first named foot supports the first step, the other one
  swings, and the sides alternate from there. Standing: one point at time 0 with both feet.
  Walking: two points per step, at its lift-off (both feet on the ground just before; the
  first one may lie in the past, a negative time, when the foot is already in the air) and
  at its touchdown (both feet just after). Starting to walk, the first lift-off comes one
  double-support phase after the weight shift ends.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Quaternion, Transform, Twist, TwistStamped, Vector3
from mpc_walking.core.errors import MpcWalkingError
from mpc_walking.core.estimation.leg_odometry import OdometryPose
from mpc_walking.core.geometry import rotation_quaternion
from mpc_walking.core.trajectory import Step, WalkTrajectory
from mpc_walking.core.walk_types import Footstep, Side, VelocityCommand
from mpc_walking.ros.plan_deserialization import (
    CdrError,
    DecodedPoint,
    DecodedTrajectory,
    read_multi_dof_trajectory,
)
from nav_msgs.msg import Odometry
import numpy as np
from numpy.typing import NDArray
from std_msgs.msg import Header
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

FloatArray = NDArray[np.float64]

COM_JOINTS = ('com', 'zmp')
FOOT_JOINTS = {Side.LEFT: 'left_foot', Side.RIGHT: 'right_foot'}
TILT_VARIANCE = 1e-4
"""Variance of the odometry's roll and pitch, the IMU's attitude (0.01 rad) [rad^2]."""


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

    :param seconds: a duration, negative for the past [s].
    :return: the message (``sec`` is negative before 0, ``nanosec`` always in [0, 1e9)).
    """
    nanoseconds = round(seconds * 1e9)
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


def quaternion_yaw(x: float, y: float, z: float, w: float) -> float:
    """
    Return the yaw of a quaternion [rad].

    :param x: its x component.
    :param y: its y component.
    :param z: its z component.
    :param w: its w component.
    :return: the rotation about z, ZYX convention.
    """
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _vector(x: float, y: float, z: float = 0.0) -> Vector3:
    return Vector3(x=float(x), y=float(y), z=float(z))


def com_trajectory_msg(trajectory: WalkTrajectory, stamp: Time,
                       frame: str) -> MultiDOFJointTrajectory:
    """
    Return the CoM and ZMP samples of a trajectory.

    :param trajectory: the trajectory.
    :param stamp: its start time as a message (the cycle's time).
    :param frame: the world frame id.
    :return: the message.
    """
    msg = MultiDOFJointTrajectory(header=Header(stamp=stamp, frame_id=frame),
                                  joint_names=list(COM_JOINTS))
    still = Twist()
    rows = zip(trajectory.sample_times.tolist(), trajectory.com_position.tolist(),
               trajectory.com_velocity.tolist(), trajectory.com_acceleration.tolist(),
               trajectory.zmp.tolist())
    for at, com, velocity, acceleration, zmp in rows:
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[Transform(translation=_vector(*com)),
                        Transform(translation=_vector(zmp[0], zmp[1]))],
            velocities=[Twist(linear=_vector(*velocity)), still],
            accelerations=[Twist(linear=_vector(*acceleration)), still],
            time_from_start=duration(at)))
    return msg


def _foot_transform(foot: Footstep) -> Transform:
    return Transform(translation=_vector(foot.x, foot.y), rotation=yaw_quaternion(foot.yaw))


def _feet_point(feet: dict[Side, Footstep], order: tuple[Side, Side],
                at: float) -> MultiDOFJointTrajectoryPoint:
    return MultiDOFJointTrajectoryPoint(
        transforms=[_foot_transform(feet[side]) for side in order],
        time_from_start=duration(at))


def footsteps_msg(trajectory: WalkTrajectory, stamp: Time,
                  frame: str) -> MultiDOFJointTrajectory:
    """
    Return the contact schedule of a trajectory (see the module docstring).

    :param trajectory: the trajectory.
    :param stamp: its start time as a message (the cycle's time).
    :param frame: the world frame id.
    :return: the message.
    """
    steps = trajectory.steps
    order = (Side.LEFT, Side.RIGHT) if not steps else (steps[0].side.other, steps[0].side)
    msg = MultiDOFJointTrajectory(header=Header(stamp=stamp, frame_id=frame),
                                  joint_names=[FOOT_JOINTS[side] for side in order])
    feet = {Side.LEFT: trajectory.feet[0], Side.RIGHT: trajectory.feet[1]}
    if not steps:
        msg.points.append(_feet_point(feet, order, 0.0))
    for step in steps:
        msg.points.append(_feet_point(feet, order, step.lift_off - trajectory.start))
        feet[step.side] = step.target
        msg.points.append(_feet_point(feet, order, step.touchdown - trajectory.start))
    return msg


def _finite(values: list[float], topic: str) -> None:
    if not np.all(np.isfinite(values)):
        raise PlanMessageError(topic, 'contains NaN or infinite values')


def _check_times(times: FloatArray, topic: str) -> None:
    if times[0] != 0.0 or np.any(np.diff(times) <= 0.0):
        raise PlanMessageError(topic, 'times must start at 0 and increase')


def _zmp_lag(position: FloatArray, acceleration: FloatArray, zmp: FloatArray) -> float:
    """Return h / g from ZMP = CoM - (h / g) acceleration (least squares; 0 at rest)."""
    a = acceleration[:, :2].ravel()
    denominator = float(a @ a)
    return float((position[:, :2] - zmp).ravel() @ a / denominator) if denominator else 0.0


def _check_shape(plan: DecodedTrajectory, topic: str, joints: tuple[str, str],
                 min_points: int) -> None:
    if plan.joint_names != joints:
        raise PlanMessageError(topic, f'joint_names {list(plan.joint_names)} != {joints}')
    if len(plan.points) < min_points:
        raise PlanMessageError(topic, f'needs at least {min_points} point(s)')


def decoded_from_msg(msg: MultiDOFJointTrajectory) -> DecodedTrajectory:
    """
    Return a plan message object as the arrays a raw subscription's bytes are read into.

    :param msg: the message.
    :return: its stamp, joint names and points.
    """
    points = []
    for point in msg.points:
        transforms = np.array([[t.translation.x, t.translation.y, t.translation.z,
                                t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w]
                               for t in point.transforms]).reshape(-1, 7)
        velocities, accelerations = (
            np.array([[w.linear.x, w.linear.y, w.linear.z, w.angular.x, w.angular.y,
                       w.angular.z] for w in twists]).reshape(-1, 6)
            for twists in (point.velocities, point.accelerations))
        points.append(DecodedPoint(transforms, velocities, accelerations,
                                   seconds_of(point.time_from_start)))
    return DecodedTrajectory(seconds_of(msg.header.stamp), tuple(msg.joint_names),
                             tuple(points))


def read_plan_bytes(data: bytes, topic: str) -> DecodedTrajectory:
    """
    Read a raw subscription's plan message.

    :param data: the CDR bytes.
    :param topic: the topic, for the error.
    :return: the message as arrays.
    :raises PlanMessageError: when the bytes are not a MultiDOFJointTrajectory.
    """
    try:
        return read_multi_dof_trajectory(data)
    except CdrError as error:
        raise PlanMessageError(topic, f'malformed CDR ({error})') from None


@dataclass(frozen=True)
class ComSamples:
    """
    A validated ``walk/com_trajectory``: half of a walk trajectory.

    :param start: the header stamp [s].
    :param data: per point ``[t, com xyz, velocity xyz, acceleration xyz, zmp xy]``, (M, 12).
    """

    start: float
    data: FloatArray


@dataclass(frozen=True)
class ContactSchedule:
    """
    A validated ``walk/footsteps``: the other half.

    :param start: the header stamp [s].
    :param feet: (left, right) at the first event.
    :param steps: the steps.
    :param weight_shift_end: see :class:`~mpc_walking.core.trajectory.WalkTrajectory`.
    """

    start: float
    feet: tuple[Footstep, Footstep]
    steps: tuple[Step, ...]
    weight_shift_end: float | None


def com_samples_from_msg(msg: MultiDOFJointTrajectory) -> ComSamples:
    """
    Read and validate a ``walk/com_trajectory`` message.

    :param msg: the message.
    :return: its samples.
    :raises PlanMessageError: on wrong joint names, missing fields, NaN or bad times.
    """
    return com_samples(decoded_from_msg(msg))


def com_samples(plan: DecodedTrajectory) -> ComSamples:
    """
    Validate a ``walk/com_trajectory`` read into arrays.

    :param plan: the message's contents.
    :return: its samples.
    :raises PlanMessageError: on wrong joint names, missing fields, NaN or bad times.
    """
    topic = 'walk/com_trajectory'
    _check_shape(plan, topic, COM_JOINTS, 2)
    data = np.empty((len(plan.points), 12))
    for row, point in zip(data, plan.points):
        if (len(point.transforms) != 2 or len(point.velocities) < 1
                or len(point.accelerations) < 1):
            raise PlanMessageError(topic, 'each point needs 2 transforms, a velocity and an '
                                   'acceleration')
        row[0] = point.time_from_start
        row[1:4] = point.transforms[0, :3]
        row[4:7] = point.velocities[0, :3]
        row[7:10] = point.accelerations[0, :3]
        row[10:12] = point.transforms[1, :2]
    _finite(data.ravel().tolist(), topic)
    _check_times(data[:, 0], topic)
    return ComSamples(plan.stamp, data)


def contact_schedule_from_msg(msg: MultiDOFJointTrajectory) -> ContactSchedule:
    """
    Read and validate a ``walk/footsteps`` message.

    :param msg: the message.
    :return: its contact schedule.
    :raises PlanMessageError: on wrong joint names or point counts, NaN or times out of
        order.
    """
    return contact_schedule(decoded_from_msg(msg))


def contact_schedule(plan: DecodedTrajectory) -> ContactSchedule:
    """
    Validate a ``walk/footsteps`` read into arrays.

    :param plan: the message's contents.
    :return: its contact schedule.
    :raises PlanMessageError: on wrong joint names or point counts, NaN or times out of
        order.
    """
    topic = 'walk/footsteps'
    start = plan.stamp
    names = plan.joint_names
    orders = {(FOOT_JOINTS[a], FOOT_JOINTS[b]): (a, b)
              for a, b in ((Side.LEFT, Side.RIGHT), (Side.RIGHT, Side.LEFT))}
    if names not in orders:
        raise PlanMessageError(topic, f'joint_names {list(names)} are not left_foot and '
                               'right_foot')
    order = orders[names]
    points = len(plan.points)
    if points == 0 or (points > 1 and points % 2):
        raise PlanMessageError(topic, 'needs one point (standing) or two per step')
    times, feet = [], []
    for point in plan.points:
        if len(point.transforms) != 2:
            raise PlanMessageError(topic, 'each point needs 2 transforms')
        pair = {}
        for (x, y, _, qx, qy, qz, qw), side in zip(point.transforms.tolist(), order):
            _finite([x, y, qx, qy, qz, qw], topic)
            pair[side] = Footstep(x, y, quaternion_yaw(qx, qy, qz, qw), side)
        times.append(start + point.time_from_start)
        feet.append(pair)
    if points == 1:
        if times[0] != start:
            raise PlanMessageError(topic, 'a standing plan has its point at time 0')
        return ContactSchedule(start, (feet[0][Side.LEFT], feet[0][Side.RIGHT]), (), None)
    if np.any(np.diff(times)[0::2] <= 0.0) or np.any(np.diff(times)[1::2] < 0.0):
        raise PlanMessageError(topic, 'each touchdown must follow its lift-off, each lift-off '
                               'the previous touchdown')
    steps, side = [], order[1]
    for k in range(0, points, 2):
        steps.append(Step(side, times[k], times[k + 1], feet[k][side], feet[k + 1][side]))
        side = side.other
    weight_shift_end = None
    if len(steps) > 1:
        # Starting: the weight shift ended one double-support phase before the first
        # lift-off, and that lies in the future (walking, it is the current step's start).
        double_support = (steps[1].touchdown - steps[0].touchdown) - steps[0].duration
        shift_end = steps[0].lift_off - double_support
        if shift_end > start + 1e-9:
            weight_shift_end = shift_end
    return ContactSchedule(start, (feet[0][Side.LEFT], feet[0][Side.RIGHT]), tuple(steps),
                           weight_shift_end)


def join_plan(com: ComSamples, contacts: ContactSchedule) -> WalkTrajectory:
    """
    Return the walk trajectory of one cycle's two messages.

    :param com: the CoM samples.
    :param contacts: the contact schedule.
    :return: the trajectory.
    :raises PlanMessageError: when the two come from different cycles.
    """
    if contacts.start != com.start:
        raise PlanMessageError('walk/footsteps', 'stamp differs from walk/com_trajectory')
    data = com.data
    position, acceleration, zmp = data[:, 1:4], data[:, 7:10], data[:, 10:12]
    return WalkTrajectory(com.start, data[:, 0], position, data[:, 4:7], acceleration, zmp,
                          _zmp_lag(position, acceleration, zmp), contacts.feet, contacts.steps,
                          contacts.weight_shift_end)


class PlanHalves:
    """The two messages of a cycle's plan (CoM samples, contact schedule), joined."""

    def __init__(self) -> None:
        self._com: ComSamples | None = None
        self._contacts: ContactSchedule | None = None

    def add(self, half: ComSamples | ContactSchedule) -> WalkTrajectory | None:
        """
        Take one half; return the trajectory once both halves of one cycle are in.

        :param half: the CoM samples or the contact schedule of a cycle.
        :return: the joined trajectory, or None while its other half is missing.
        """
        if isinstance(half, ComSamples):
            self._com = half
        else:
            self._contacts = half
        com, contacts = self._com, self._contacts
        if com is None or contacts is None or com.start != contacts.start:
            return None
        self._com = self._contacts = None
        return join_plan(com, contacts)


def trajectory_from_msgs(com_msg: MultiDOFJointTrajectory,
                         footsteps_msg: MultiDOFJointTrajectory) -> WalkTrajectory:
    """
    Read and validate a plan's ``walk/com_trajectory`` and ``walk/footsteps`` messages.

    :param com_msg: the CoM trajectory.
    :param footsteps_msg: the contact schedule of the same cycle.
    :return: the trajectory.
    :raises PlanMessageError: on different stamps, wrong joint names, missing fields, NaN
        or times out of order.
    """
    return join_plan(com_samples_from_msg(com_msg), contact_schedule_from_msg(footsteps_msg))


def odometry_values(pose: OdometryPose) -> tuple[list[float], list[float], list[float],
                                                 list[float]]:
    """
    Return the numbers of the leg odometry's nav_msgs/Odometry, in field order.

    :param pose: the odometry's pose and twist.
    :return: the pose (position, then the quaternion xyzw; z not estimated, roll and pitch
        the IMU's), its covariance (36, from the distance walked and the angle turned; z
        1e6: the height is not tracked), the twist in the child frame (linear, angular) and
        its covariance (36).
    """
    unknown = 1e6
    position = [float(v) for v in pose.position[:3]]
    orientation = [float(v) for v in rotation_quaternion(pose.orientation)]
    pose_covariance = [0.0] * 36
    for i, value in enumerate((pose.position_variance, pose.position_variance, unknown,
                               TILT_VARIANCE, TILT_VARIANCE, pose.yaw_variance)):
        pose_covariance[7 * i] = float(value)
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    vx, vy = (float(v) for v in pose.velocity)
    twist = [c * vx + s * vy, -s * vx + c * vy, 0.0, 0.0, 0.0, float(pose.yaw_rate)]
    twist_covariance = [0.0] * 36
    for i, value in enumerate((0.01, 0.01, unknown, unknown, unknown, 0.01)):
        twist_covariance[7 * i] = value
    return position + orientation, pose_covariance, twist, twist_covariance


def odometry_msg(pose: OdometryPose, stamp: Time, frame: str, child: str) -> Odometry:
    """
    Return the leg odometry as nav_msgs/Odometry (:func:`odometry_values`).

    :param pose: the odometry's pose and twist.
    :param stamp: header stamp.
    :param frame: the odometry frame.
    :param child: the torso frame.
    :return: the message.
    """
    values, pose_covariance, twist, twist_covariance = odometry_values(pose)
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    msg.child_frame_id = child
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z, q.x, q.y, q.z, q.w = values
    msg.pose.covariance = pose_covariance
    linear, angular = msg.twist.twist.linear, msg.twist.twist.angular
    linear.x, linear.y, linear.z, angular.x, angular.y, angular.z = twist
    msg.twist.covariance = twist_covariance
    return msg

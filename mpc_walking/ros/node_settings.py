"""
The nodes' own settings: what configures the ROS side rather than the core.

Frames, topics and rates of walk_planner, the command interface of leg_ik, the robot
description both read. Frozen and validated like the core's configurations; the declared
parameters (:mod:`mpc_walking.ros.parameters`) take their defaults from here.
"""

from __future__ import annotations

from dataclasses import dataclass

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.legs.leg_controller import LEFT_LEG, RIGHT_LEG
from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.robot.leg_chain import LegSpec
from mpc_walking.core.validation import require_non_negative

COMMAND_TYPES = ('joint_trajectory', 'forward_position')
"""leg_ik's command interfaces: trajectory_msgs/JointTrajectory or std_msgs/Float64MultiArray."""


def require_frame_id(name: str, value: str) -> str:
    """
    Return a valid TF frame id, or raise.

    :param name: the parameter's name, for the error.
    :param value: the frame id.
    :return: the frame id.
    :raises ConfigError: when empty, with whitespace, or with tf2's forbidden leading slash.
    """
    if not value or any(c.isspace() for c in value) or value.startswith('/'):
        raise ConfigError(name, value, 'a non-empty frame id without spaces or a leading /')
    return value


@dataclass(frozen=True)
class RobotSettings:
    """
    Where the robot model comes from, and its legs.

    :param left_leg_joints: left hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll.
    :param right_leg_joints: the same on the right.
    :param left_sole_frame: URDF frame at the centre of the left sole.
    :param right_sole_frame: URDF frame at the centre of the right sole.
    :param robot_description_file: URDF file (empty: the latched robot_description topic).
    :param robot_description_wait: with no file, how long to wait for the topic before the
        package's URDF is used, with a warning (0: as long as it takes) [s].
    :raises ConfigError: when a leg does not name six joints or the wait is negative.
    """

    left_leg_joints: tuple[str, ...] = LEFT_LEG
    right_leg_joints: tuple[str, ...] = RIGHT_LEG
    left_sole_frame: str = 'l_sole'
    right_sole_frame: str = 'r_sole'
    robot_description_file: str = ''
    robot_description_wait: float = 0.0

    def __post_init__(self) -> None:
        for name in ('left_leg_joints', 'right_leg_joints'):
            joints = getattr(self, name)
            if len(joints) != 6:
                raise ConfigError(name, list(joints), 'six joint names, hip yaw to ankle roll')
        require_frame_id('left_sole_frame', self.left_sole_frame)
        require_frame_id('right_sole_frame', self.right_sole_frame)
        require_non_negative('robot_description_wait', self.robot_description_wait)

    @property
    def left(self) -> LegSpec:
        """Return the left leg's joints and sole frame."""
        return LegSpec(_six(self.left_leg_joints), self.left_sole_frame)

    @property
    def right(self) -> LegSpec:
        """Return the right leg's joints and sole frame."""
        return LegSpec(_six(self.right_leg_joints), self.right_sole_frame)


def _six(joints: tuple[str, ...]) -> tuple[str, str, str, str, str, str]:
    a, b, c, d, e, f = joints
    return a, b, c, d, e, f


@dataclass(frozen=True)
class LifecycleSettings:
    """
    How a node enters its lifecycle.

    :param autostart: configure and activate at start-up (False: a lifecycle manager does).
    """

    autostart: bool = True


@dataclass(frozen=True)
class PlannerNodeSettings:
    """
    walk_planner's ROS side.

    :param world_frame: frame of the published plans.
    :param stance_width: lateral distance between the feet when standing at start-up [m].
    :param cmd_vel_stamped: subscribe to geometry_msgs/TwistStamped instead of Twist.
    :param state_feedback: correct the MPC state from joint states and IMU.
    :param replan_rate: how often a push is looked for between the MPC samples (0: only at
        the samples) [Hz].
    :param publish_markers: publish walk/markers.
    :param odometry_rate: rate of the leg odometry on odom (0: off) [Hz].
    :param odometry_frame: frame of the odometry.
    :param base_frame: child frame of the odometry and TF (the URDF's root link).
    :param publish_tf: publish odometry_frame -> base_frame on /tf.
    :param tf_soles: also publish base_frame -> the sole frames.
    :param odometry_imu_yaw: the odometry heading from the IMU (else the chained sole yaws).
    :raises ConfigError: when a frame id is invalid or a rate negative.
    """

    world_frame: str = 'odom'
    stance_width: float = ROBOT_GAIT.foot_separation
    cmd_vel_stamped: bool = False
    state_feedback: bool = True
    replan_rate: float = 0.0
    publish_markers: bool = True
    odometry_rate: float = 100.0
    odometry_frame: str = 'odom'
    base_frame: str = 'body_link'
    publish_tf: bool = True
    tf_soles: bool = False
    odometry_imu_yaw: bool = True

    def __post_init__(self) -> None:
        for name in ('world_frame', 'odometry_frame', 'base_frame'):
            require_frame_id(name, getattr(self, name))
        for name in ('stance_width', 'replan_rate', 'odometry_rate'):
            require_non_negative(name, getattr(self, name))


@dataclass(frozen=True)
class LegIkNodeSettings:
    """
    leg_ik's ROS side.

    :param command_type: one of :data:`COMMAND_TYPES`: joint_trajectory
        (trajectory_msgs/JointTrajectory on joint_trajectory) or forward_position
        (std_msgs/Float64MultiArray on forward_position_controller/commands).
    :param servo_compensation: command the servos ahead of their lag and gravity sag.
    :param balance_feedback: correct the torso attitude from imu/data.
    :raises ConfigError: when the command type is not one of them.
    """

    command_type: str = COMMAND_TYPES[0]
    servo_compensation: bool = True
    balance_feedback: bool = True

    def __post_init__(self) -> None:
        if self.command_type not in COMMAND_TYPES:
            raise ConfigError('command_type', self.command_type, ' or '.join(COMMAND_TYPES))

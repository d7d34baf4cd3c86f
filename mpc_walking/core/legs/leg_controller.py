"""
The servo-side controller assembled from one configuration.

What the leg_ik node runs, and what an in-process simulation runs: the trajectory sampler,
the IK (planned and balance-corrected), the servo compensation, the joint limiter and the
supervisor that chooses among them each tick.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.estimation.ground_slope import GroundSlope
from mpc_walking.core.estimation.state_estimator import StateEstimator
from mpc_walking.core.legs.balance import BalanceConfig, BalanceFeedback
from mpc_walking.core.legs.joint_limiter import JointLimiter
from mpc_walking.core.legs.sampler import SamplerConfig, TrajectorySampler
from mpc_walking.core.legs.servo_compensation import ServoCompensation, ServoModel
from mpc_walking.core.legs.stance import MeasuredLegs
from mpc_walking.core.legs.supervisor import LegSupervisor, SupervisorConfig
from mpc_walking.core.legs.whole_body import (
    BalancedPose,
    JointSpacePose,
    standing_targets,
    WholeBodyIk,
)
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.validation import require_non_negative, require_positive
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

LEFT_LEG = ('l_hip_yaw', 'l_hip_roll', 'l_hip_pitch', 'l_knee', 'l_ank_pitch', 'l_ank_roll')
"""The shipped robot's left leg joints, hip to ankle (the URDF's names)."""
RIGHT_LEG = ('r_hip_yaw', 'r_hip_roll', 'r_hip_pitch', 'r_knee', 'r_ank_pitch', 'r_ank_roll')
"""The shipped robot's right leg joints."""
STANDING_ITERATIONS = 20
"""Pelvis-from-CoM iterations of the standing pose (converged to well under 1 um)."""


@dataclass(frozen=True)
class LegControllerConfig:
    """
    Everything the servo-side controller is built from.

    :param joint_order: names of the commanded joints.
    :param com_height: CoM height of the standing pose [m].
    :param stance_width: distance between the soles standing [m].
    :param com_iterations: pelvis-from-CoM iterations per IK call [-].
    :param sampler: swing and blending settings.
    :param supervisor: timing.
    :param servo: the servo model to compensate, or None to command the targets.
    :param balance: the IMU balance feedback's gains, or None without it.
    :param imu_timeout: an IMU reading older than this is not used [s].
    :param ground_slope: land the swing foot on the floor's measured slope (needs the IMU
        and joint states), else on a flat floor.
    :param com_gain: share of the measured CoM error from the plan (relative to the
        supporting sole) taken off the CoM target at the servo rate [-]. 0.1 (a time
        constant of 50 ms at 200 Hz) from a sweep through the node processes, where the
        measurements reach leg_ik some milliseconds old (the nominal robot fell in 8 of 10
        runs at 0.25, 1 at 0.1, none at 0.05) and the walking trials (at 0.075 and below
        the latency-and-payload one falls) (``docs/robustness.md``).
    :param com_filter_time: time constant of the low-pass on that error (0: none) [s].
    :param heading_gain: share of the IMU's heading error taken off each step's landing
        yaw (the swing foot turns back about the stance foot) [-].
    """

    joint_order: tuple[str, ...]
    com_height: float = 0.24
    stance_width: float = 0.1
    com_iterations: int = 1
    sampler: SamplerConfig = field(default_factory=SamplerConfig)
    supervisor: SupervisorConfig = field(default_factory=SupervisorConfig)
    servo: ServoModel | None = field(default_factory=ServoModel)
    balance: BalanceConfig | None = field(default_factory=BalanceConfig)
    imu_timeout: float = 0.1
    ground_slope: bool = True
    com_gain: float = 0.1
    com_filter_time: float = 0.0
    heading_gain: float = 1.0

    def __post_init__(self) -> None:
        require_non_negative('com_gain', self.com_gain)
        require_non_negative('com_filter_time', self.com_filter_time)
        require_non_negative('heading_gain', self.heading_gain)
        require_positive('com_height', self.com_height)
        require_positive('imu_timeout', self.imu_timeout)
        if not isinstance(self.com_iterations, int) or self.com_iterations < 1:
            raise ConfigError('com_iterations', self.com_iterations, 'an integer >= 1')


def build_leg_supervisor(model: RobotModel, config: LegControllerConfig) -> LegSupervisor:
    """
    Return the supervisor with its sampler, IK, compensation and limiter.

    :param model: the robot model.
    :param config: the configuration.
    :return: the supervisor, waiting for its first tick.
    :raises ModelError: when the joint order does not fit the model.
    """
    plan = JointSpacePose(WholeBodyIk(model, config.com_iterations), config.joint_order)
    balanced = balance = None
    if config.balance is not None:
        balanced = JointSpacePose(WholeBodyIk(model, config.com_iterations),
                                  config.joint_order)
        balance = BalanceFeedback(config.balance, config.com_height)
    # The standing pose is held for long: converged, not one warm-started iteration.
    converged = JointSpacePose(WholeBodyIk(model, STANDING_ITERATIONS), config.joint_order)
    stance = standing_targets(config.com_height, config.stance_width)
    standing = converged(stance)
    compensation = None
    if config.servo is not None:
        compensation = ServoCompensation(model, config.joint_order, config.servo,
                                         config.supervisor.period)
    ground = GroundSlope() if config.ground_slope else None
    needs_estimate = config.ground_slope or config.com_gain > 0.0
    estimator = StateEstimator(model) if needs_estimate else None
    pose = BalancedPose(plan, balanced, balance, ground, estimator, config.supervisor.period,
                        com_gain=config.com_gain, com_filter_time=config.com_filter_time,
                        heading_gain=config.heading_gain)

    def measure_legs(joints: FloatArray) -> MeasuredLegs:
        return MeasuredLegs(*model.body_in_base(config.joint_order, joints))

    return LegSupervisor(config.supervisor, TrajectorySampler(config.sampler), pose, standing,
                         stance, JointLimiter(plan.lower, plan.upper, plan.velocity),
                         compensation, measure_legs)

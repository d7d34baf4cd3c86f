"""
Walking odometry from the legs: the support sole's pose chained from step to step.

A foot on the ground does not move (no slip assumed): the robot's pose in ``odom`` is the
support sole's pose there composed with the measured sole-to-torso transform (joint
kinematics and IMU tilt, :class:`~mpc_walking.core.estimation.state_estimator.StateEstimator`).
When the support changes feet (both on the ground), the new sole's pose is the old one's
composed with the measured foot-to-foot transform. The heading comes from the IMU (its yaw
change since start-up: no drift from the steps' yaw errors, but a gyro bias drifts it) or,
``use_imu_yaw`` off, from the chained sole yaws alone. The position covariance grows with
the distance walked and the yaw covariance with the angle turned, at rates measured on the
simulated robot (``python -m mpc_walking.sim.odometry_trials``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mpc_walking.core.estimation.state_estimator import StateEstimate
from mpc_walking.core.geometry import rotate_planar, wrap_angle, yaw_rotation
from mpc_walking.core.walk_types import Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

POSITION_DRIFT = 0.05
"""Position error per metre walked the covariance assumes (1 sigma) [m/m]."""
YAW_DRIFT = 0.03
"""Yaw error per radian turned the covariance assumes (1 sigma) [rad/rad]."""


@dataclass(frozen=True)
class OdometryPose:
    """
    The robot's pose and twist in ``odom``.

    :param position: torso origin ``[x, y, z]`` [m] (z above the support sole).
    :param yaw: torso heading [rad].
    :param velocity: torso velocity ``[vx, vy]`` in ``odom`` [m/s].
    :param yaw_rate: [rad/s].
    :param distance: path length walked (the support soles' travel) [m].
    :param turned: absolute angle turned [rad].
    :param tilt: the torso's roll and pitch, as the rotation ``R_z(-yaw) R`` (from the IMU).
    """

    position: FloatArray
    yaw: float
    velocity: FloatArray
    yaw_rate: float
    distance: float
    turned: float
    tilt: FloatArray = field(default_factory=lambda: np.eye(3))

    @property
    def orientation(self) -> FloatArray:
        """Return the torso's orientation in ``odom``: the heading, then the IMU's tilt."""
        return yaw_rotation(self.yaw) @ self.tilt

    @property
    def position_variance(self) -> float:
        """Return the variance of x and of y [m^2]."""
        return float((POSITION_DRIFT * self.distance) ** 2 + 1e-6)

    @property
    def yaw_variance(self) -> float:
        """Return the variance of the yaw [rad^2]."""
        return float((YAW_DRIFT * self.turned) ** 2 + 1e-6)


class LegOdometry:
    """
    Chain the support soles' poses from the state estimates.

    :param use_imu_yaw: take the heading from the IMU (its change since the first update)
        rather than from the chained sole yaws.
    """

    def __init__(self, use_imu_yaw: bool = True) -> None:
        self.use_imu_yaw = use_imu_yaw
        self._support: Side | None = None
        self._sole = np.zeros(2)
        self._sole_yaw = 0.0
        self._imu_offset = 0.0
        self._last: tuple[float, OdometryPose] | None = None
        self._distance = 0.0
        self._turned = 0.0
        self._at_switch: FloatArray | None = None

    def update(self, time: float, estimate: StateEstimate) -> OdometryPose:
        """
        Take one estimate and return the pose.

        :param time: its time [s].
        :param estimate: the state estimate (support sole, feet, torso).
        :return: the torso's pose in ``odom``.
        """
        switched = False
        if self._support is None:
            # odom starts at the torso's start-up pose, heading 0.
            self._support = estimate.support
            self._sole_yaw = -estimate.base_yaw
            self._sole = -rotate_planar(self._sole_yaw, estimate.base[:2])
            self._imu_offset = self._sole_yaw - estimate.support_yaw
        elif estimate.support is not self._support:
            # The other sole, measured from the old one at the switch (both down).
            old_sole, old_yaw = self._sole, self._sole_yaw
            # estimate is from the new sole: the old one is its "other".
            back_yaw = estimate.other_yaw
            back = estimate.other_sole[:2]
            new_yaw = old_yaw - back_yaw
            self._sole = old_sole - rotate_planar(new_yaw, back)
            self._sole_yaw = new_yaw
            self._support = estimate.support
            self._turned += abs(wrap_angle(new_yaw - old_yaw))
            switched = True
        if self.use_imu_yaw:
            self._sole_yaw = wrap_angle(estimate.support_yaw + self._imu_offset)
        yaw = wrap_angle(self._sole_yaw + estimate.base_yaw)
        position = np.array([*(self._sole + rotate_planar(self._sole_yaw, estimate.base[:2])),
                             float(estimate.base[2])])
        if switched or self._at_switch is None:
            # The path length: the torso's travel from one support change to the next
            # (the sway within a step does not count).
            if self._at_switch is not None:
                self._distance += float(np.hypot(*(position[:2] - self._at_switch)))
            self._at_switch = position[:2].copy()
        velocity, yaw_rate = np.zeros(2), 0.0
        if self._last is not None and time > self._last[0]:
            dt = time - self._last[0]
            velocity = (position[:2] - self._last[1].position[:2]) / dt
            yaw_rate = wrap_angle(yaw - self._last[1].yaw) / dt
        pose = OdometryPose(position, yaw, velocity, yaw_rate, self._distance, self._turned,
                            estimate.base_tilt)
        self._last = (time, pose)
        return pose

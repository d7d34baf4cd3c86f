"""
Measured CoM from joint encoders and the IMU, for state feedback.

Forward kinematics places the whole-body CoM relative to the support sole (the IMU gives
the torso's roll and pitch); the support sole's planned world pose then puts it in the
world. Velocity is the finite difference of successive estimates, low-pass filtered.
"""

from __future__ import annotations

import math

from mpc_walking.core.footsteps import Footstep, Side
from mpc_walking.core.leg_kinematics import RobotModel
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def _rotation(xyzw: FloatArray) -> FloatArray:
    x, y, z, w = (float(v) for v in xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


class ComEstimator:
    """
    Estimate the CoM position and velocity in the world frame.

    :param model: the robot model.
    :param velocity_filter: first-order filter weight of a new velocity sample in (0, 1].
    """

    def __init__(self, model: RobotModel, velocity_filter: float = 0.5) -> None:
        self.model = model
        self.velocity_filter = velocity_filter
        self._last: tuple[float, FloatArray] | None = None
        self._velocity = np.zeros(2)

    def estimate(self, t: float, joints: dict[str, float], imu_xyzw: FloatArray,
                 support: Footstep) -> tuple[FloatArray, FloatArray] | None:
        """
        Return the measured CoM ``[x, y]`` [m] and velocity [m/s], or None if impossible.

        :param t: measurement time [s].
        :param joints: joint name -> position [rad] (all leg joints needed).
        :param imu_xyzw: torso orientation quaternion (x, y, z, w) from the IMU.
        :param support: the support foot's planned world pose (flat on the ground).
        :return: position and velocity, or None for missing or non-finite input.
        """
        names = [n for spec in self.model.legs.values() for n in spec.joints]
        if not all(n in joints and math.isfinite(joints[n]) for n in names):
            return None
        quaternion = np.asarray(imu_xyzw, dtype=float)
        norm = float(np.linalg.norm(quaternion)) if np.all(np.isfinite(quaternion)) else 0.0
        if norm < 1e-6:
            return None
        rotation = _rotation(quaternion / norm)
        q = self.model.set_joint_positions(self.model.neutral, names,
                                           np.array([joints[n] for n in names]))
        q = self.model.configuration(np.zeros(3), rotation, {}, q)
        side = 'left' if support.side is Side.LEFT else 'right'
        p_sole, r_sole = self.model.sole_poses(q)[side]
        com_in_sole = r_sole.T @ (self.model.com(q) - p_sole)
        c, s = math.cos(support.yaw), math.sin(support.yaw)
        position = np.array([support.x + c * com_in_sole[0] - s * com_in_sole[1],
                             support.y + s * com_in_sole[0] + c * com_in_sole[1]])
        if self._last is not None and t > self._last[0]:
            raw = (position - self._last[1]) / (t - self._last[0])
            self._velocity += self.velocity_filter * (raw - self._velocity)
        self._last = (t, position)
        return position, self._velocity.copy()

    def reset(self) -> None:
        """Forget the velocity history (after a gap in the measurements)."""
        self._last = None
        self._velocity = np.zeros(2)

"""
Measured CoM from joint encoders and the IMU, for state feedback.

Forward kinematics places the whole-body CoM relative to the support sole (the IMU gives
the torso's roll and pitch); the support sole's planned world pose then puts it in the
world.
"""

from __future__ import annotations

import math

from mpc_walking.core.geometry import quaternion_rotation
from mpc_walking.core.legs.robot_model import RobotModel
from mpc_walking.core.walk_types import Footstep
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class ComEstimator:
    """
    Estimate the CoM position in the world frame.

    Position only: a finite-difference velocity over one MPC period lags the lateral sway,
    and blending it into the planner made the closed loop diverge.

    :param model: the robot model.
    """

    def __init__(self, model: RobotModel) -> None:
        self.model = model
        self._names = [n for spec in model.legs.values() for n in spec.joints]

    def estimate(self, joints: dict[str, float], imu_xyzw: FloatArray,
                 support: Footstep) -> FloatArray | None:
        """
        Return the measured CoM ``[x, y]`` [m], or None if impossible.

        :param joints: joint name -> position [rad] (all leg joints needed).
        :param imu_xyzw: torso orientation quaternion (x, y, z, w) from the IMU.
        :param support: the support foot's planned world pose (flat on the ground).
        :return: the position, or None for missing or non-finite input.
        """
        names = self._names
        if not all(n in joints and math.isfinite(joints[n]) for n in names):
            return None
        quaternion = np.asarray(imu_xyzw, dtype=float)
        norm = float(np.linalg.norm(quaternion)) if np.all(np.isfinite(quaternion)) else 0.0
        if norm < 1e-6:
            return None
        q = self.model.set_joint_positions(self.model.neutral, names,
                                           np.array([joints[n] for n in names]))
        q = self.model.configuration(np.zeros(3), quaternion_rotation(quaternion / norm), {}, q)
        p_sole, r_sole = self.model.sole_poses(q)[support.side]
        com_in_sole = r_sole.T @ (self.model.com(q) - p_sole)
        c, s = math.cos(support.yaw), math.sin(support.yaw)
        return np.array([support.x + c * com_in_sole[0] - s * com_in_sole[1],
                         support.y + s * com_in_sole[0] + c * com_in_sole[1]])

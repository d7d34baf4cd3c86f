"""
From body targets to leg joint angles: pelvis from CoM, then the two analytic leg IKs.

The pelvis (base) is placed so that the whole-body CoM (Pinocchio, all links) equals the
planned CoM: a few fixed-point iterations ``p_base += com_target - com(q)``, warm-started
from the previous cycle's CoM-to-base offset. The torso is upright, facing ``torso_yaw``.
Joint commands then go through :class:`JointLimiter`: within the joint limits, within the
velocity limits, never NaN.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mpc_walking.core.leg_kinematics import IkStatus, RobotModel
from mpc_walking.core.plan_sampling import BodyTargets, FootTarget
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
SIDES = ('left', 'right')


def yaw_rotation(yaw: float) -> FloatArray:
    """
    Return the rotation matrix about z.

    :param yaw: angle [rad].
    :return: 3x3 rotation.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class PoseSolution:
    """
    Joint angles realising body targets.

    :param legs: side -> six joint angles, the legs' joint order [rad].
    :param status: side -> IK status.
    :param p_world_base: the base position used [m].
    :param com_error: remaining distance between the model's CoM and the target [m].
    """

    legs: dict[str, FloatArray]
    status: dict[str, IkStatus]
    p_world_base: FloatArray
    com_error: float


class WholeBodyIk:
    """
    Place the pelvis under the planned CoM and solve both legs.

    :param model: the robot model.
    :param com_iterations: fixed-point iterations per call (>= 1).
    """

    def __init__(self, model: RobotModel, com_iterations: int = 1) -> None:
        self.model = model
        self.com_iterations = max(1, com_iterations)
        self._com_from_base = model.com(model.neutral) - model.neutral[:3]
        self._q = model.neutral.copy()

    def solve(self, targets: BodyTargets) -> PoseSolution:
        """
        Return the leg joint angles for the targets.

        :param targets: CoM, soles and torso yaw in the world frame.
        :return: the solution (finite, within the joint limits).
        """
        torso = targets.torso_yaw
        rotation = yaw_rotation(torso)
        feet = {'left': targets.left, 'right': targets.right}
        # The torso is yaw-only, so each sole's orientation in the base frame is a yaw too.
        soles = {side: (np.array([f.x, f.y, f.z]), yaw_rotation(f.yaw - torso))
                 for side, f in feet.items()}
        p_base = targets.com - rotation @ self._com_from_base
        legs: dict[str, FloatArray] = {}
        status: dict[str, IkStatus] = {}
        error = math.inf
        for _ in range(self.com_iterations):
            for side in SIDES:
                p_sole, r_base_sole = soles[side]
                legs[side], status[side] = self.model.leg_ik(
                    side, rotation.T @ (p_sole - p_base), r_base_sole)
            self._q = self.model.configuration(p_base, rotation, legs, self._q)
            com = self.model.com(self._q)
            delta = targets.com - com
            error = float(np.linalg.norm(delta))
            self._com_from_base = rotation.T @ (com - p_base)
            p_base = p_base + delta
        return PoseSolution(legs, status, p_base - delta, error)


def standing_targets(com_height: float, stance_width: float) -> BodyTargets:
    """
    Return the standing pose's targets: feet side by side, CoM above their midpoint.

    :param com_height: CoM height [m].
    :param stance_width: distance between the sole centres [m].
    :return: the targets, facing +x at the origin.
    """
    half = stance_width / 2.0
    return BodyTargets(np.array([0.0, 0.0, com_height]), np.zeros(3),
                       FootTarget(0.0, half, 0.0, 0.0), FootTarget(0.0, -half, 0.0, 0.0),
                       0.0, None)


class JointLimiter:
    """
    The last gate before the motors: limits, velocity limits and NaN rejection.

    :param lower: lower position limits [rad].
    :param upper: upper position limits [rad].
    :param velocity: velocity limits [rad/s].
    """

    def __init__(self, lower: FloatArray, upper: FloatArray, velocity: FloatArray) -> None:
        self.lower, self.upper, self.velocity = lower, upper, velocity
        self.last: FloatArray | None = None

    def reset(self, positions: FloatArray) -> None:
        """
        Start from a known (e.g. measured) position.

        :param positions: joint positions [rad]; non-finite entries become the mid-range.
        """
        safe = np.where(np.isfinite(positions), positions, (self.lower + self.upper) / 2.0)
        self.last = np.clip(safe, self.lower, self.upper)

    def limit(self, target: FloatArray, dt: float) -> tuple[FloatArray, FloatArray, bool]:
        """
        Return the command moving towards ``target`` within all limits.

        :param target: desired joint positions [rad].
        :param dt: time since the previous command [s].
        :return: positions [rad], velocities [rad/s], and True when anything was limited.
        """
        finite = np.isfinite(target)
        if self.last is None:
            self.reset(np.where(finite, target, np.nan))
        assert self.last is not None
        wanted = np.where(finite, target, self.last)
        clipped = np.clip(wanted, self.lower, self.upper)
        step = max(dt, 0.0) * self.velocity
        command = np.clip(clipped, self.last - step, self.last + step)
        velocity = (command - self.last) / dt if dt > 0.0 else np.zeros_like(command)
        limited = bool(np.any(command != target))
        self.last = command
        return command, velocity, limited

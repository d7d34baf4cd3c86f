"""
The QP that brings the CoM to rest over both feet (no footsteps to decide).

Same LIPM, prediction and cost as the walking QP with a zero velocity reference; the ZMP must
stay at every sample in one rectangle inside the hull of both feet. Variables
``u = [jerk_x (N), jerk_y (N)]``; positions are relative to the rectangle's centre.
"""

from __future__ import annotations

from dataclasses import dataclass

from mpc_walking.core.geometry import edge_normals, SupportRectangle
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.lipm import LipmAxis, PredictionMatrices
from mpc_walking.core.planning.qp_layout import ConstraintLayout
from mpc_walking.core.planning.qp_problem import QpProblem
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StandingQp:
    """
    A built standing QP: ``u = [jerk_x (N), jerk_y (N)]``, 4 ZMP rows per sample.

    :param problem: the QP.
    :param horizon: N.
    """

    problem: QpProblem
    horizon: int

    def jerks(self, u: FloatArray) -> FloatArray:
        """
        Return the planned CoM jerks, (N, 2) [m/s^3].

        :param u: a solution.
        :return: column 0 for x, 1 for y.
        """
        return np.column_stack([u[:self.horizon], u[self.horizon:]])

    def pack(self, jerks: FloatArray) -> FloatArray:
        """
        Return the decision vector of some jerks (the inverse).

        :param jerks: (N, 2) [m/s^3].
        :return: u, (2N,).
        """
        return np.concatenate([jerks[:, 0], jerks[:, 1]])

    @staticmethod
    def shift_multipliers(z: FloatArray) -> FloatArray:
        """
        Return a previous cycle's multipliers moved one sample on (the last repeated).

        :param z: multipliers, (4N,).
        :return: a guess for this cycle's, (4N,).
        """
        edges = ConstraintLayout.EDGES
        return np.concatenate([z[edges:], z[-edges:]])


class StandingQpBuilder:
    """
    Assemble the standing QP.

    :param config: the MPC configuration (weights, horizon, model).
    :param first_interval: the time to the first predicted sample when shorter than the
        sample period (a re-plan between samples), or None [s].
    """

    def __init__(self, config: MpcConfig, first_interval: float | None = None) -> None:
        self.config = config
        n = config.horizon_samples
        axis = LipmAxis(config.sample_period, config.com_height, config.gravity)
        self.prediction = PredictionMatrices.build(axis, n, first_interval)
        pred = self.prediction
        axis_h = (config.jerk_weight * np.eye(n) + config.velocity_weight * pred.v_u.T @ pred.v_u
                  + config.zmp_weight * pred.z_u.T @ pred.z_u)
        axis_h = (axis_h + axis_h.T) / 2.0
        self._hessian = np.zeros((2 * n, 2 * n))
        self._hessian[:n, :n] = axis_h
        self._hessian[n:, n:] = axis_h
        self._gv = config.velocity_weight * pred.v_u.T
        self._gz = config.zmp_weight * pred.z_u.T

    @property
    def hessian(self) -> FloatArray:
        """Return the Hessian, the same for every standing QP (do not modify)."""
        return self._hessian

    def build(self, com: FloatArray, hull: SupportRectangle) -> StandingQp:
        """
        Assemble the QP for one cycle.

        :param com: CoM state, rows ``[position, velocity, acceleration]``, columns x, y.
        :param hull: the rectangle the ZMP must stay in; its centre is the ZMP reference.
        :return: the QP and how to read its solution (jerks only: positions are
            relative to the rectangle's centre, which only the state depends on).
        """
        n = self.config.horizon_samples
        origin = hull.centre
        states = com.copy()
        states[0] -= origin
        pred = self.prediction
        z_offset = pred.z_s @ states
        axis_g = self._gv @ (pred.v_s @ states) + self._gz @ z_offset
        g = np.concatenate([axis_g[:, 0], axis_g[:, 1]])
        normals = edge_normals(hull.yaw)                       # (4, 2)
        rows = np.empty((n, 4, 2 * n))
        rows[:, :, :n] = normals[None, :, 0, None] * pred.z_u[:, None, :]
        rows[:, :, n:] = normals[None, :, 1, None] * pred.z_u[:, None, :]
        upper = hull.half_extents[None, :] - z_offset @ normals.T
        problem = QpProblem(self._hessian, g, rows.reshape(4 * n, 2 * n), upper.reshape(-1))
        return StandingQp(problem, n)

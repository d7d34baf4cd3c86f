"""
The QP that brings the CoM to rest over both feet (no footsteps to decide).

Same LIPM, prediction and cost as the walking QP with a zero velocity reference; the ZMP must
stay at every sample in one rectangle inside the hull of both feet. Variables
``u = [jerk_x (N), jerk_y (N)]``; positions are relative to the rectangle's centre.
"""

from __future__ import annotations

from mpc_walking.core.geometry import edge_normals, SupportRectangle
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.lipm import LipmAxis, PredictionMatrices
from mpc_walking.core.planning.qp_problem import QpProblem
from mpc_walking.core.planning.walking_qp import VariableLayout, WalkingQp
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class StandingQpBuilder:
    """
    Assemble the standing QP.

    :param config: the MPC configuration (weights, horizon, model).
    """

    def __init__(self, config: MpcConfig) -> None:
        self.config = config
        n = config.horizon_samples
        self.layout = VariableLayout(n, 0)
        axis = LipmAxis(config.sample_period, config.com_height, config.gravity)
        self.prediction = PredictionMatrices.build(axis, n)
        pred = self.prediction
        axis_h = (config.jerk_weight * np.eye(n) + config.velocity_weight * pred.v_u.T @ pred.v_u
                  + config.zmp_weight * pred.z_u.T @ pred.z_u)
        axis_h = (axis_h + axis_h.T) / 2.0
        self._hessian = np.zeros((2 * n, 2 * n))
        self._hessian[:n, :n] = axis_h
        self._hessian[n:, n:] = axis_h
        self._gv = config.velocity_weight * pred.v_u.T
        self._gz = config.zmp_weight * pred.z_u.T

    def build(self, com: FloatArray, hull: SupportRectangle) -> WalkingQp:
        """
        Assemble the QP for one cycle.

        :param com: CoM state, rows ``[position, velocity, acceleration]``, columns x, y.
        :param hull: the rectangle the ZMP must stay in; its centre is the ZMP reference.
        :return: the QP and how to read its solution.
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
        return WalkingQp(problem, self.layout, origin)

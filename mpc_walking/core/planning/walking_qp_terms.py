"""
The walking QP's cost (eqs. 14-20) and the ZMP rows' fixed parts, per phase of the step.

The Hessian depends only on the phase (5 distinct ones with the paper's timing), so it is
computed once per phase together with the matrices that turn the state and the references
into ``g`` and the bounds with a few matrix products per cycle.
"""

from __future__ import annotations

from dataclasses import dataclass

from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.gait_schedule import GaitSchedule
from mpc_walking.core.planning.lipm import PredictionMatrices
from mpc_walking.core.planning.qp_layout import ConstraintLayout, VariableLayout
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

EDGE_NORMALS = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
"""Outward normals of an unrotated rectangle's edges, in the order of eq. (24)."""


@dataclass(frozen=True)
class VelocityMaps:
    """
    The tracked velocity's prediction: instantaneous, or the mean over a window.

    :param window: W, samples of the mean (0: instantaneous).
    :param u: its map from the jerks, (N, N).
    :param state: its map from the CoM state, (N, 3).
    :param past: its map from the window's past positions, (N, W - 1).
    :param instant_weight: the instantaneous term's weight beside a mean one (0 without).
    """

    window: int
    u: FloatArray
    state: FloatArray
    past: FloatArray
    instant_weight: float

    @classmethod
    def of(cls, config: MpcConfig, pred: PredictionMatrices) -> VelocityMaps:
        """
        Return the velocity maps of a configuration.

        :param config: the MPC configuration (``mean_velocity_window``).
        :param pred: the prediction matrices.
        :return: the maps.
        """
        window, n_samples = config.mean_velocity_samples, config.horizon_samples
        if not window:
            return cls(0, pred.v_u, pred.v_s, np.zeros((n_samples, 0)), 0.0)
        # Mean velocity over the W samples ending at sample i: (p(i) - p(i - W)) / (W T),
        # with p(i - W) predicted, the current position, or one of the W - 1 past ones.
        period = window * config.sample_period
        shifted = np.zeros_like(pred.p_u)
        shifted[window:] = pred.p_u[:-window]
        earlier_state = np.zeros_like(pred.p_s)
        earlier_state[window:] = pred.p_s[:-window]
        earlier_state[window - 1, 0] = 1.0
        past = np.zeros((n_samples, window - 1))
        past[:window - 1, :] = -np.eye(window - 1) / period
        # The instantaneous term beside the mean one (none when the mean is the instant).
        return cls(window, (pred.p_u - shifted) / period, (pred.p_s - earlier_state) / period,
                   past, config.instant_velocity_weight)


@dataclass(frozen=True)
class PhaseTerms:
    """
    What a phase of the step fixes: everything in the QP but a few products per cycle.

    Per axis, ``g = G [x; p; v_ref; f_ref]`` with the CoM state x (3), the window's past
    positions p (W - 1), the velocity reference (N) and the step references (N_f). A ZMP
    row of edge e at sample i, for a support of yaw theta, is
    ``cos(theta) K_c + sin(theta) K_s``: the edge normals are the rectangle's rotated by
    theta, the prediction rows they multiply are fixed. The same holds for the state's
    part of its bound (``zmp_state_*``, over the x and y states stacked). The rows' half
    extents are the foot's on a future footstep's samples and ``support_half_extents``
    times the current support rectangle's elsewhere.
    """

    schedule: GaitSchedule
    H: FloatArray
    g_map: FloatArray
    zmp_cos: FloatArray
    zmp_sin: FloatArray
    zmp_state_cos: FloatArray
    zmp_state_sin: FloatArray
    row_support: NDArray[np.int64]
    foot_half_extents: FloatArray
    support_half_extents: FloatArray
    touchdown_offsets: FloatArray


def rotating_rows(x_rows: FloatArray, y_rows: FloatArray) -> tuple[FloatArray, FloatArray]:
    """
    Return the cos and sin parts of the ZMP rows of some columns, (4 N, width).

    :param x_rows: per sample, the columns' contribution to the ZMP's x, (N, width).
    :param y_rows: the same for its y.
    :return: the parts that the support yaw's cosine and sine multiply, sample-major.
    """
    width = x_rows.shape[1]
    nx, ny = EDGE_NORMALS[:, 0, None, None], EDGE_NORMALS[:, 1, None, None]
    cos_part = (nx * x_rows + ny * y_rows).transpose(1, 0, 2).reshape(-1, width)
    sin_part = (nx * y_rows - ny * x_rows).transpose(1, 0, 2).reshape(-1, width)
    return cos_part, sin_part


def phase_terms(config: MpcConfig, layout: VariableLayout, pred: PredictionMatrices,
                velocity: VelocityMaps, samples_into_step: int) -> PhaseTerms:
    """
    Return the cost and the ZMP rows' fixed parts of one phase of the step.

    :param config: the MPC configuration (its weights).
    :param layout: the variable layout.
    :param pred: the prediction matrices.
    :param velocity: the tracked velocity's maps.
    :param samples_into_step: the phase.
    :return: the terms.
    """
    cfg = config
    schedule = GaitSchedule(samples_into_step, cfg.samples_per_step, cfg.horizon_samples)
    z_u, v_u, sel = pred.z_u, velocity.u, schedule.future_selection
    n_jerk, n_f = cfg.horizon_samples, cfg.footstep_count
    # Footstep j's displacement from footstep j - 1 (footstep 0 is the fixed origin).
    difference = np.eye(n_f) - np.eye(n_f, k=-1)
    axis_size = layout.axis_size
    axis_h = np.zeros((axis_size, axis_size))
    axis_h[:n_jerk, :n_jerk] = (cfg.jerk_weight * np.eye(n_jerk)
                                + cfg.velocity_weight * v_u.T @ v_u
                                + cfg.zmp_weight * z_u.T @ z_u)
    if velocity.instant_weight:
        v_i = pred.v_u
        axis_h[:n_jerk, :n_jerk] += velocity.instant_weight * v_i.T @ v_i
    axis_h[:n_jerk, n_jerk:] = -cfg.zmp_weight * z_u.T @ sel
    axis_h[n_jerk:, :n_jerk] = axis_h[:n_jerk, n_jerk:].T
    axis_h[n_jerk:, n_jerk:] = cfg.zmp_weight * sel.T @ sel
    axis_h[n_jerk:, n_jerk:] += cfg.footstep_weight * difference.T @ difference
    hessian = np.zeros((layout.size, layout.size))
    hessian[:axis_size, :axis_size] = axis_h
    hessian[axis_size:, axis_size:] = axis_h
    # Products like Z'Z are symmetric only up to rounding; solvers such as CPLEX check.
    hessian = (hessian + hessian.T) / 2.0
    # g = gv (v_s - v_ref) + gi (v_i - v_ref) + gz z_s - w_f D' f_ref, as one map.
    gv = np.vstack([cfg.velocity_weight * v_u.T, np.zeros((n_f, n_jerk))])
    gi = np.vstack([velocity.instant_weight * pred.v_u.T, np.zeros((n_f, n_jerk))])
    gz = np.vstack([cfg.zmp_weight * z_u.T, -cfg.zmp_weight * sel.T])
    g_step = np.vstack([np.zeros((n_jerk, n_f)), -cfg.footstep_weight * difference.T])
    g_map = np.hstack([gv @ velocity.state + gi @ pred.v_s + gz @ pred.z_s,
                       gv @ velocity.past, -(gv + gi), g_step])
    # ZMP rows: edge normal d = R(theta) n, so d . [z_x; z_y] row blocks split into
    # cos(theta) and sin(theta) parts (rows sample-major, 4 edges each).
    size = layout.size
    jerk_x, jerk_y = np.zeros((n_jerk, size)), np.zeros((n_jerk, size))
    jerk_x[:, layout.jerk(0)], jerk_x[:, layout.footsteps(0)] = z_u, -sel
    jerk_y[:, layout.jerk(1)], jerk_y[:, layout.footsteps(1)] = z_u, -sel
    zmp_cos, zmp_sin = rotating_rows(jerk_x, jerk_y)
    # The state's part, over [x states, y states].
    state_x, state_y = np.zeros((n_jerk, 6)), np.zeros((n_jerk, 6))
    state_x[:, :3], state_y[:, 3:] = pred.z_s, pred.z_s
    state_cos, state_sin = rotating_rows(state_x, state_y)
    index = schedule.support_index
    edges = ConstraintLayout.EDGES
    on_current = np.repeat(index == 0, edges)
    foot_half_extents = np.array([cfg.foot_length, cfg.foot_length,
                                  cfg.foot_width, cfg.foot_width]) / 2.0
    foot_half = np.where(on_current, 0.0, np.tile(foot_half_extents, n_jerk))
    support_half = np.zeros((n_jerk * edges, edges))
    support_half[on_current] = np.tile(np.eye(edges), (n_jerk, 1))[on_current]
    return PhaseTerms(schedule, hessian, g_map, zmp_cos, zmp_sin, state_cos, state_sin,
                      np.repeat(index, edges), foot_half, support_half,
                      schedule.touchdown_offsets(cfg.sample_period))

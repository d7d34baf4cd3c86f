"""
The walking QP of the paper (eqs. 13-29), assembled as data.

Decision variables ``u = [jerk_x (N), X_f (N_f), jerk_y (N), Y_f (N_f)]`` (eq. 13). Positions
inside the QP are relative to the centre of the current support rectangle, which keeps the
numbers small wherever the robot is; :class:`WalkingQp` converts back to the world frame.

The Hessian depends only on the phase of the step (5 distinct ones with the paper's timing),
so it is computed once per phase together with the matrices that turn the state and the
references into ``g`` and the bounds with a few matrix products per cycle.
"""

from __future__ import annotations

from dataclasses import dataclass

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.geometry import edge_normals, SupportRectangle
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.gait_schedule import GaitSchedule
from mpc_walking.core.planning.lipm import LipmAxis, PredictionMatrices
from mpc_walking.core.planning.qp_problem import QpProblem
from mpc_walking.core.walk_types import Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class VariableLayout:
    """
    Where each block of the decision vector lives.

    :param horizon: N.
    :param footstep_count: N_f.
    """

    horizon: int
    footstep_count: int

    @property
    def axis_size(self) -> int:
        """Return the number of variables per axis, N + N_f."""
        return self.horizon + self.footstep_count

    @property
    def size(self) -> int:
        """Return n, the total number of variables."""
        return 2 * self.axis_size

    def jerk(self, axis: int) -> slice:
        """
        Return the slice of one axis's jerks.

        :param axis: 0 for x, 1 for y.
        :return: the slice.
        """
        start = axis * self.axis_size
        return slice(start, start + self.horizon)

    def footsteps(self, axis: int) -> slice:
        """
        Return the slice of one axis's footstep coordinates.

        :param axis: 0 for x, 1 for y.
        :return: the slice.
        """
        start = axis * self.axis_size + self.horizon
        return slice(start, start + self.footstep_count)


@dataclass(frozen=True)
class ConstraintLayout:
    """
    Where each block of inequality rows lives.

    ZMP rows (eqs. 21-24), then the swing reach (eq. 25), then the separation (eqs. 26-28).

    :param horizon: N.
    :param footstep_count: N_f.
    """

    horizon: int
    footstep_count: int

    EDGES = 4
    """Rows per rectangle: one per edge."""

    @property
    def zmp(self) -> slice:
        """Return the ZMP rows: 4 per predicted sample, sample-major."""
        return slice(0, self.EDGES * self.horizon)

    @property
    def reach(self) -> slice:
        """Return the swing reach rows of footstep 1."""
        start = self.zmp.stop
        return slice(start, start + self.EDGES)

    @property
    def separation(self) -> slice:
        """Return the separation rows: footstep 1 against the support, j + 1 against j."""
        start = self.reach.stop
        return slice(start, start + self.footstep_count)

    @property
    def footstep_rows(self) -> slice:
        """Return the reach and separation rows together (the soft ones of a fallback)."""
        return slice(self.reach.start, self.separation.stop)

    @property
    def size(self) -> int:
        """Return m, the number of rows."""
        return int(self.separation.stop)


@dataclass(frozen=True)
class MpcInputs:
    """
    Everything that changes from one MPC cycle to the next, in the world frame.

    :param com_x: CoM ``[x, vx, ax]`` [m, m/s, m/s^2].
    :param com_y: CoM ``[y, vy, ay]``.
    :param schedule: the support sequence for this phase of the step.
    :param support: rectangle the ZMP must stay in while footstep 0 supports; its centre is
        the ZMP reference (a foot, or both feet's hull during the first step).
    :param separation_reference: ``(x, y, yaw)`` of the foot that footstep 1 must clear by
        y_sep (eq. 26), or None to drop that row (footstep 1 is then pinned).
    :param swing_position: current swing foot position ``[x_a, y_a]`` [m].
    :param reach_yaw: theta_c, yaw of the frame of the reach constraint (eq. 25) [rad].
    :param reach: right-hand side of eq. (25), ``t_touch [vx, vx, vy, vy]`` [m]; zeros pin
        footstep 1 onto the swing foot.
    :param footstep_yaws: yaw of footsteps 1..N_f [rad].
    :param first_side: which foot footstep 1 is.
    :param velocity_reference: world CoM velocity reference at samples 1..N, (N, 2) [m/s].
    :param past_positions: world CoM positions at samples k-W+1..k-1, oldest first,
        (W-1, 2) [m]; used only with mean-velocity tracking.
    :param step_origin: world position of the foot footstep 1 is taken from, f_0 [m].
    :param step_reference: world displacement f_j - f_(j-1) the command asks of each
        footstep, (N_f, 2) [m]; read only with a footstep weight.
    """

    com_x: FloatArray
    com_y: FloatArray
    schedule: GaitSchedule
    support: SupportRectangle
    separation_reference: tuple[float, float, float] | None
    swing_position: FloatArray
    reach_yaw: float
    reach: FloatArray
    footstep_yaws: FloatArray
    first_side: Side
    velocity_reference: FloatArray
    past_positions: FloatArray
    step_origin: FloatArray
    step_reference: FloatArray


@dataclass(frozen=True)
class WalkingQp:
    """
    A built walking QP and what is needed to read its solution in the world frame.

    :param problem: the QP.
    :param layout: the variable layout.
    :param origin: world position of the QP's origin, the support rectangle centre [m].
    """

    problem: QpProblem
    layout: VariableLayout
    origin: FloatArray

    def jerks(self, u: FloatArray) -> FloatArray:
        """
        Return the planned CoM jerks, (N, 2) [m/s^3].

        :param u: a solution.
        :return: column 0 for x, 1 for y.
        """
        return np.column_stack([u[self.layout.jerk(0)], u[self.layout.jerk(1)]])

    def footsteps(self, u: FloatArray) -> FloatArray:
        """
        Return the planned footstep positions in the world frame, (N_f, 2) [m].

        :param u: a solution.
        :return: one row per footstep.
        """
        relative = np.column_stack([u[self.layout.footsteps(0)], u[self.layout.footsteps(1)]])
        return relative + self.origin

    def pack(self, jerks: FloatArray, footsteps: FloatArray) -> FloatArray:
        """
        Return the decision vector of world-frame jerks and footsteps (the inverse).

        :param jerks: (N, 2) [m/s^3].
        :param footsteps: world (N_f, 2) [m].
        :return: u, (n,).
        """
        u = np.empty(self.layout.size)
        relative = footsteps - self.origin
        for axis in (0, 1):
            u[self.layout.jerk(axis)] = jerks[:, axis]
            u[self.layout.footsteps(axis)] = relative[:, axis]
        return u


@dataclass(frozen=True)
class _PhaseTerms:
    """
    Per-phase constant terms; per axis ``g = G_v (v_s - v_ref) + G_i (v_i - v_ref) + G_z z_s``.

    ``v_s`` is the tracked (mean or instantaneous) velocity's free response, ``v_i`` the
    instantaneous one's (``G_i`` is zero without the extra instantaneous term).
    """

    schedule: GaitSchedule
    H: FloatArray
    gv: FloatArray
    gi: FloatArray
    gz: FloatArray
    selection: FloatArray
    support_index: NDArray[np.int64]
    on_current: NDArray[np.bool_]


class WalkingQpBuilder:
    """
    Assemble the paper's QP for any phase and input.

    :param config: the MPC configuration.
    :param first_interval: the time to the first predicted sample when shorter than the
        sample period (a re-plan between samples), or None [s].
    :raises ConfigError: for a first interval with a mean-velocity window (the window's
        past samples would not be a sample period apart).
    """

    def __init__(self, config: MpcConfig, first_interval: float | None = None) -> None:
        self.config = config
        n_samples = config.horizon_samples
        self.layout = VariableLayout(n_samples, config.footstep_count)
        self.rows = ConstraintLayout(n_samples, config.footstep_count)
        axis = LipmAxis(config.sample_period, config.com_height, config.gravity)
        self.prediction = PredictionMatrices.build(axis, n_samples, first_interval)
        window = config.mean_velocity_samples
        if first_interval is not None and window:
            raise ConfigError('mean_velocity_window', config.mean_velocity_window,
                              'zero for a re-plan between samples')
        self.window = window
        if window:
            # Mean velocity over the W samples ending at sample i: (p(i) - p(i - W)) / (W T).
            shifted = np.zeros_like(self.prediction.p_u)
            shifted[window:] = self.prediction.p_u[:-window]
            self.velocity_u = (self.prediction.p_u - shifted) / (window * config.sample_period)
        else:
            self.velocity_u = self.prediction.v_u
        # The instantaneous term beside the mean one (none when the mean is the instant).
        self.instant_weight = config.instant_velocity_weight if window else 0.0
        # Footstep j's displacement from footstep j - 1 (footstep 0 is the fixed origin).
        n_f = config.footstep_count
        self._difference = np.eye(n_f) - np.eye(n_f, k=-1)
        # Built on first use: a builder for a re-plan between samples sees one or two.
        self._phases: dict[int, _PhaseTerms] = {}
        self._foot_half_extents = np.array([config.foot_length, config.foot_length,
                                            config.foot_width, config.foot_width]) / 2.0
        # Footstep j (1-based) is the first one's side times (-1)^(j-1).
        self._alternation = (-1.0) ** np.arange(config.footstep_count)

    def _phase(self, samples_into_step: int) -> _PhaseTerms:
        phase = self._phases.get(samples_into_step)
        if phase is None:
            phase = self._phases[samples_into_step] = self._phase_terms(samples_into_step)
        return phase

    def _phase_terms(self, samples_into_step: int) -> _PhaseTerms:
        cfg = self.config
        schedule = GaitSchedule(samples_into_step, cfg.samples_per_step, cfg.horizon_samples)
        z_u, v_u, sel = self.prediction.z_u, self.velocity_u, schedule.future_selection
        n_jerk = cfg.horizon_samples
        axis_h = np.zeros((self.layout.axis_size, self.layout.axis_size))
        axis_h[:n_jerk, :n_jerk] = (cfg.jerk_weight * np.eye(n_jerk)
                                    + cfg.velocity_weight * v_u.T @ v_u
                                    + cfg.zmp_weight * z_u.T @ z_u)
        if self.instant_weight:
            v_i = self.prediction.v_u
            axis_h[:n_jerk, :n_jerk] += self.instant_weight * v_i.T @ v_i
        axis_h[:n_jerk, n_jerk:] = -cfg.zmp_weight * z_u.T @ sel
        axis_h[n_jerk:, :n_jerk] = axis_h[:n_jerk, n_jerk:].T
        axis_h[n_jerk:, n_jerk:] = cfg.zmp_weight * sel.T @ sel
        axis_h[n_jerk:, n_jerk:] += cfg.footstep_weight * self._difference.T @ self._difference
        hessian = np.zeros((self.layout.size, self.layout.size))
        hessian[:self.layout.axis_size, :self.layout.axis_size] = axis_h
        hessian[self.layout.axis_size:, self.layout.axis_size:] = axis_h
        # Products like Z'Z are symmetric only up to rounding; solvers such as CPLEX check.
        hessian = (hessian + hessian.T) / 2.0
        gv = np.vstack([cfg.velocity_weight * v_u.T, np.zeros((cfg.footstep_count, n_jerk))])
        gi = np.vstack([self.instant_weight * self.prediction.v_u.T,
                        np.zeros((cfg.footstep_count, n_jerk))])
        gz = np.vstack([cfg.zmp_weight * z_u.T, -cfg.zmp_weight * sel.T])
        index = schedule.support_index
        return _PhaseTerms(schedule, hessian, gv, gi, gz, sel, index, index == 0)

    def _velocity_offset(self, states: FloatArray, past: FloatArray) -> FloatArray:
        """Return the part of the tracked velocities that does not depend on u, (N, 2)."""
        pred = self.prediction
        if not self.window:
            return pred.v_s @ states
        window = self.window
        positions = pred.p_s @ states
        earlier = np.empty_like(positions)
        earlier[window:] = positions[:-window]
        earlier[window - 1] = states[0]
        if window > 1:
            earlier[:window - 1] = past[-(window - 1):]
        return (positions - earlier) / (window * self.config.sample_period)

    def build(self, inputs: MpcInputs) -> WalkingQp:
        """
        Assemble the QP for one cycle.

        :param inputs: the current state and references.
        :return: the QP and how to read its solution.
        """
        layout = self.layout
        phase = self._phase(inputs.schedule.samples_into_step)
        origin = inputs.support.centre
        states = np.column_stack([inputs.com_x, inputs.com_y])
        states[0] -= origin
        past = (inputs.past_positions - origin) if self.window else inputs.past_positions
        z_offset = self.prediction.z_s @ states
        v_offset = self._velocity_offset(states, past) - inputs.velocity_reference
        g = np.empty(layout.size)
        axis_g = phase.gv @ v_offset + phase.gz @ z_offset
        if self.instant_weight:
            axis_g += phase.gi @ (self.prediction.v_s @ states - inputs.velocity_reference)
        if self.config.footstep_weight:
            wanted = inputs.step_reference.copy()
            wanted[0] += inputs.step_origin - origin
            axis_g[layout.axis_size - self.config.footstep_count:] -= (
                self.config.footstep_weight * self._difference.T @ wanted)
        g[:layout.axis_size] = axis_g[:, 0]
        g[layout.axis_size:] = axis_g[:, 1]

        rows = self.rows
        c = np.empty((rows.size, layout.size))
        upper = np.empty(rows.size)
        self._zmp_rows(inputs, phase, z_offset, c[rows.zmp], upper[rows.zmp])
        self._footstep_rows(inputs, origin, c, upper)
        problem = QpProblem(phase.H, g, c, upper)
        return WalkingQp(problem, layout, origin)

    def soften(self, qp: WalkingQp, slack_weight: float = 1e4) -> WalkingQp:
        """
        Return the QP with the footstep rows (reach, separation) made soft.

        Each of those rows gets a slack variable s >= 0 with cost ``slack_weight / 2 s^2``;
        the ZMP rows stay hard. The ZMP rows alone are always feasible (the ZMP can be put
        on the foot centres), so this QP always has a solution: it is the fallback when the
        footstep constraints cannot all hold, e.g. feet too close for y_sep to be reachable.

        :param qp: a walking QP from :meth:`build`.
        :param slack_weight: penalty on the squared slacks [1/m^2].
        :return: the softened QP; its solution's first n entries are the original variables.
        """
        problem = qp.problem
        n, m = problem.n, problem.m
        soft_rows = self.rows.footstep_rows
        soft = soft_rows.stop - soft_rows.start
        hessian = np.zeros((n + soft, n + soft))
        hessian[:n, :n] = problem.H
        hessian[n:, n:] = slack_weight * np.eye(soft)
        c = np.zeros((m + soft, n + soft))
        c[:m, :n] = problem.C
        c[soft_rows, n:] = -np.eye(soft)
        c[m:, n:] = -np.eye(soft)
        upper = np.concatenate([problem.upper, np.zeros(soft)])
        softened = QpProblem(hessian, np.concatenate([problem.g, np.zeros(soft)]), c, upper)
        return WalkingQp(softened, qp.layout, qp.origin)

    def shift_multipliers(self, z: FloatArray, step_completed: bool) -> FloatArray:
        """
        Return a previous cycle's inequality multipliers moved one sample on.

        :param z: multipliers of the previous QP, (m,).
        :param step_completed: True when the support foot changed since that QP.
        :return: a guess for this cycle's multipliers, (m,).
        """
        rows, edges = self.rows, ConstraintLayout.EDGES
        shifted = z.copy()
        shifted[:rows.zmp.stop - edges] = z[edges:rows.zmp.stop]
        if step_completed:
            separation = rows.separation
            shifted[rows.reach] = 0.0
            shifted[separation] = np.append(z[separation][1:], z[separation][-1])
        return shifted

    def _zmp_rows(self, inputs: MpcInputs, phase: _PhaseTerms, z_offset: FloatArray,
                  out_c: FloatArray, out_upper: FloatArray) -> None:
        """ZMP in the rotated rectangle of its support foot at every sample (eqs. 21-24)."""
        layout = self.layout
        yaws = np.concatenate([[inputs.support.yaw], inputs.footstep_yaws])[phase.support_index]
        normals = edge_normals(yaws)                     # (N, 4, 2)
        rows = out_c.reshape(self.config.horizon_samples, 4, layout.size)
        z_u, sel = self.prediction.z_u, phase.selection
        for axis in (0, 1):
            d = normals[:, :, axis, None]
            np.multiply(d, z_u[:, None, :], out=rows[:, :, layout.jerk(axis)])
            np.multiply(-d, sel[:, None, :], out=rows[:, :, layout.footsteps(axis)])
        half = np.where(phase.on_current[:, None], inputs.support.half_extents,
                        self._foot_half_extents)
        upper = half - (normals[:, :, 0] * z_offset[:, 0, None]
                        + normals[:, :, 1] * z_offset[:, 1, None])
        out_upper[:] = upper.reshape(-1)

    def _footstep_rows(self, inputs: MpcInputs, origin: FloatArray, c: FloatArray,
                       upper: FloatArray) -> None:
        """Swing reach (eq. 25) and foot separation (eqs. 26-28), in the rows' blocks."""
        cfg, layout = self.config, self.layout
        n_f = cfg.footstep_count
        fx, fy = layout.footsteps(0), layout.footsteps(1)
        reach, first = self.rows.reach, self.rows.separation.start
        c[self.rows.footstep_rows] = 0.0
        reach_normals = edge_normals(inputs.reach_yaw)
        c[reach, fx.start] = reach_normals[:, 0]
        c[reach, fy.start] = reach_normals[:, 1]
        upper[reach] = inputs.reach + reach_normals @ (inputs.swing_position - origin)
        # The first separation row constrains footstep 1 against the current foot, the next
        # ones footstep j + 1 against footstep j; the sign (-1)^(j+b) makes a left foot land
        # left of the other. Without a reference (first step, footstep 1 pinned) the first
        # row stays 0 <= 0.
        sides = float(inputs.first_side) * self._alternation
        upper[self.rows.separation] = -cfg.foot_separation
        if inputs.separation_reference is not None:
            ref_x, ref_y, ref_yaw = inputs.separation_reference
            lateral = np.array([-np.sin(ref_yaw), np.cos(ref_yaw)])
            c[first, fx.start], c[first, fy.start] = -sides[0] * lateral
            upper[first] += -sides[0] * lateral @ (np.array([ref_x, ref_y]) - origin)
        else:
            upper[first] = 0.0
        yaws = inputs.footstep_yaws[:-1]
        weights = -sides[1:]
        lateral_x, lateral_y = -np.sin(yaws) * weights, np.cos(yaws) * weights
        j = np.arange(1, n_f)
        for start, lat in ((fx.start, lateral_x), (fy.start, lateral_y)):
            c[first + j, start + j] = lat
            c[first + j, start + j - 1] = -lat

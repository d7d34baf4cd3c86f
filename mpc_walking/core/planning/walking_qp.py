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
import math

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

SEPARATION_SLACK_SCALE = 100.0
"""How much stiffer the separation rows' slack is than the other footstep rows' in the
softened fallback QP [-]."""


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

    ZMP rows (eqs. 21-24), then the swing reach (eq. 25), then the separation (eqs. 26-28),
    then, with a step span limit, the step span rows (not in the paper).

    :param horizon: N.
    :param footstep_count: N_f.
    :param step_span: whether the step span rows are there.
    """

    horizon: int
    footstep_count: int
    step_span: bool = False

    EDGES = 4
    """Rows per rectangle: one per edge."""
    SPAN_ROWS = 3
    """Step span rows per footstep: forward, backward, outward."""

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
    def span(self) -> slice:
        """
        Return the step span rows: footstep j against footstep j - 1, as separation.

        Three blocks of N_f rows: along the previous footstep forwards, backwards, and
        the distance across it (empty without a step span limit).
        """
        start = self.separation.stop
        return slice(start, start + (self.SPAN_ROWS * self.footstep_count
                                     if self.step_span else 0))

    @property
    def footstep_rows(self) -> slice:
        """Return the reach, separation and span rows (the soft ones of a fallback)."""
        return slice(self.reach.start, self.span.stop)

    @property
    def size(self) -> int:
        """Return m, the number of rows."""
        return int(self.span.stop)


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

    The QP's frame has its origin at the support rectangle's centre and its axes along the
    rectangle: the jerks and footsteps are in it, and :meth:`jerks`, :meth:`footsteps` and
    :meth:`pack` convert.

    :param problem: the QP.
    :param layout: the variable layout.
    :param origin: world position of the QP's origin, the support rectangle centre [m].
    :param rotation: ``R_world_qp``, the QP's axes in the world (columns), (2, 2).
    """

    problem: QpProblem
    layout: VariableLayout
    origin: FloatArray
    rotation: FloatArray

    def jerks(self, u: FloatArray) -> FloatArray:
        """
        Return the planned CoM jerks in the world frame, (N, 2) [m/s^3].

        :param u: a solution.
        :return: column 0 for x, 1 for y.
        """
        local = np.column_stack([u[self.layout.jerk(0)], u[self.layout.jerk(1)]])
        return np.asarray(local @ self.rotation.T)

    def footsteps(self, u: FloatArray) -> FloatArray:
        """
        Return the planned footstep positions in the world frame, (N_f, 2) [m].

        :param u: a solution.
        :return: one row per footstep.
        """
        local = np.column_stack([u[self.layout.footsteps(0)], u[self.layout.footsteps(1)]])
        return np.asarray(local @ self.rotation.T + self.origin)

    def pack(self, jerks: FloatArray, footsteps: FloatArray) -> FloatArray:
        """
        Return the decision vector of world-frame jerks and footsteps (the inverse).

        :param jerks: (N, 2) [m/s^3].
        :param footsteps: world (N_f, 2) [m].
        :return: u, (n,).
        """
        u = np.empty(self.layout.size)
        local_jerks = jerks @ self.rotation
        local_footsteps = (footsteps - self.origin) @ self.rotation
        for axis in (0, 1):
            u[self.layout.jerk(axis)] = local_jerks[:, axis]
            u[self.layout.footsteps(axis)] = local_footsteps[:, axis]
        return u


@dataclass(frozen=True)
class _PhaseTerms:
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


_SAME_YAW = 1e-12
"""Yaws closer than this share a constraint matrix [rad]."""


@dataclass(frozen=True)
class _Constraints:
    """
    An inequality matrix (read-only) with the yaws it was built for, in the QP's frame.

    :param yaws: the support's (0) and the footsteps' yaws [rad].
    :param reach_yaw: the reach rectangle's yaw [rad].
    :param separation_yaw: the separation reference's yaw, NaN without one [rad].
    :param support_half: the current support rectangle's half length and width [m].
    :param matrix: C.
    :param zmp_state: the ZMP rows' map from the state, stacked ``[x, y]`` axes, (4 N, 6):
        a bound is ``zmp_half_extents - zmp_state @ state``.
    :param zmp_half_extents: the ZMP rows' half extents of their support [m].
    """

    yaws: FloatArray
    reach_yaw: float
    separation_yaw: float
    support_half: tuple[float, float]
    matrix: FloatArray
    zmp_state: FloatArray
    zmp_half_extents: FloatArray


_EDGE_NORMALS = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
"""Outward normals of an unrotated rectangle's edges, in the order of eq. (24)."""


def _rotating_rows(x_rows: FloatArray, y_rows: FloatArray) -> tuple[FloatArray, FloatArray]:
    """
    Return the cos and sin parts of the ZMP rows of some columns, (4 N, width).

    :param x_rows: per sample, the columns' contribution to the ZMP's x, (N, width).
    :param y_rows: the same for its y.
    :return: the parts that the support yaw's cosine and sine multiply, sample-major.
    """
    width = x_rows.shape[1]
    nx, ny = _EDGE_NORMALS[:, 0, None, None], _EDGE_NORMALS[:, 1, None, None]
    cos_part = (nx * x_rows + ny * y_rows).transpose(1, 0, 2).reshape(-1, width)
    sin_part = (nx * y_rows - ny * x_rows).transpose(1, 0, 2).reshape(-1, width)
    return cos_part, sin_part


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
        spans = math.isfinite(config.max_step_length) or math.isfinite(config.max_step_width)
        self.rows = ConstraintLayout(n_samples, config.footstep_count, spans)
        axis = LipmAxis(config.sample_period, config.com_height, config.gravity)
        self.prediction = PredictionMatrices.build(axis, n_samples, first_interval)
        window = config.mean_velocity_samples
        if first_interval is not None and window:
            raise ConfigError('mean_velocity_window', config.mean_velocity_window,
                              'zero for a re-plan between samples')
        self.window = window
        pred = self.prediction
        if window:
            # Mean velocity over the W samples ending at sample i: (p(i) - p(i - W)) / (W T),
            # with p(i - W) predicted, the current position, or one of the W - 1 past ones.
            period = window * config.sample_period
            shifted = np.zeros_like(pred.p_u)
            shifted[window:] = pred.p_u[:-window]
            self.velocity_u = (pred.p_u - shifted) / period
            earlier_state = np.zeros_like(pred.p_s)
            earlier_state[window:] = pred.p_s[:-window]
            earlier_state[window - 1, 0] = 1.0
            self._velocity_state = (pred.p_s - earlier_state) / period
            self._velocity_past = np.zeros((n_samples, window - 1))
            self._velocity_past[:window - 1, :] = -np.eye(window - 1) / period
        else:
            self.velocity_u = pred.v_u
            self._velocity_state = pred.v_s
            self._velocity_past = np.zeros((n_samples, 0))
        # The instantaneous term beside the mean one (none when the mean is the instant).
        self.instant_weight = config.instant_velocity_weight if window else 0.0
        # Footstep j's displacement from footstep j - 1 (footstep 0 is the fixed origin).
        n_f = config.footstep_count
        self._difference = np.eye(n_f) - np.eye(n_f, k=-1)
        # Built on first use: a builder for a re-plan between samples sees one or two.
        self._phases: dict[int, _PhaseTerms] = {}
        # The last inequality matrix of each phase and side: it changes only with the yaws.
        self._constraint_cache: dict[tuple[int, Side], _Constraints] = {}
        self._foot_half_extents = np.array([config.foot_length, config.foot_length,
                                            config.foot_width, config.foot_width]) / 2.0
        # Footstep j (1-based) is the first one's side times (-1)^(j-1).
        self._alternation = (-1.0) ** np.arange(config.footstep_count)
        self._no_step_reference = np.zeros((n_f, 2))
        # The separation rows' entries: row j + 1 couples footsteps j and j + 1 (eq. 27).
        j = np.arange(1, n_f)
        first = self.rows.separation.start
        fx, fy = self.layout.footsteps(0), self.layout.footsteps(1)
        self._separation_rows = np.concatenate([first + j] * 4)
        self._separation_columns = np.concatenate([fx.start + j, fx.start + j - 1,
                                                   fy.start + j, fy.start + j - 1])
        # The span rows: block b (forward, backward, across), footstep j against j - 1; the
        # entries of the forward and backward ones (across: the separation rows negated).
        span = self.rows.span.start
        blocks = range(ConstraintLayout.SPAN_ROWS)
        self._span_first = [span + b * n_f for b in blocks]
        self._along_rows = np.concatenate([span + b * n_f + j for b in (0, 1)
                                           for _ in range(4)])
        self._along_columns = np.tile(self._separation_columns, 2)
        self._span_upper = np.repeat([config.max_step_length, config.max_step_length,
                                      config.max_step_width], n_f)
        # An unlimited direction: a zero row, always inactive.
        unlimited = ~np.isfinite(self._span_upper)
        self._span_unlimited = span + np.flatnonzero(unlimited)
        self._span_upper[unlimited] = 1.0
        # What each cycle reads, as plain attributes (the layouts' properties recompute).
        self._footstep_count = n_f
        past = window - 1 if window else 0
        self._stacked_rows = 3 + past + n_samples + n_f
        self._past_rows = slice(3, 3 + past)
        self._velocity_rows = slice(3 + past, 3 + past + n_samples)
        self._zmp_slice, self._reach_slice = self.rows.zmp, self.rows.reach
        self._separation_slice = self.rows.separation
        self._span_slice = self.rows.span

    def _phase(self, samples_into_step: int) -> _PhaseTerms:
        phase = self._phases.get(samples_into_step)
        if phase is None:
            phase = self._phases[samples_into_step] = self._phase_terms(samples_into_step)
        return phase

    def _phase_terms(self, samples_into_step: int) -> _PhaseTerms:
        cfg = self.config
        schedule = GaitSchedule(samples_into_step, cfg.samples_per_step, cfg.horizon_samples)
        pred = self.prediction
        z_u, v_u, sel = pred.z_u, self.velocity_u, schedule.future_selection
        n_jerk, n_f = cfg.horizon_samples, cfg.footstep_count
        axis_size = self.layout.axis_size
        axis_h = np.zeros((axis_size, axis_size))
        axis_h[:n_jerk, :n_jerk] = (cfg.jerk_weight * np.eye(n_jerk)
                                    + cfg.velocity_weight * v_u.T @ v_u
                                    + cfg.zmp_weight * z_u.T @ z_u)
        if self.instant_weight:
            v_i = pred.v_u
            axis_h[:n_jerk, :n_jerk] += self.instant_weight * v_i.T @ v_i
        axis_h[:n_jerk, n_jerk:] = -cfg.zmp_weight * z_u.T @ sel
        axis_h[n_jerk:, :n_jerk] = axis_h[:n_jerk, n_jerk:].T
        axis_h[n_jerk:, n_jerk:] = cfg.zmp_weight * sel.T @ sel
        axis_h[n_jerk:, n_jerk:] += cfg.footstep_weight * self._difference.T @ self._difference
        hessian = np.zeros((self.layout.size, self.layout.size))
        hessian[:axis_size, :axis_size] = axis_h
        hessian[axis_size:, axis_size:] = axis_h
        # Products like Z'Z are symmetric only up to rounding; solvers such as CPLEX check.
        hessian = (hessian + hessian.T) / 2.0
        # g = gv (v_s - v_ref) + gi (v_i - v_ref) + gz z_s - w_f D' f_ref, as one map.
        gv = np.vstack([cfg.velocity_weight * v_u.T, np.zeros((n_f, n_jerk))])
        gi = np.vstack([self.instant_weight * pred.v_u.T, np.zeros((n_f, n_jerk))])
        gz = np.vstack([cfg.zmp_weight * z_u.T, -cfg.zmp_weight * sel.T])
        g_step = np.vstack([np.zeros((n_jerk, n_f)), -cfg.footstep_weight * self._difference.T])
        g_map = np.hstack([gv @ self._velocity_state + gi @ pred.v_s + gz @ pred.z_s,
                           gv @ self._velocity_past, -(gv + gi), g_step])
        # ZMP rows: edge normal d = R(theta) n, so d . [z_x; z_y] row blocks split into
        # cos(theta) and sin(theta) parts (rows sample-major, 4 edges each).
        size = self.layout.size
        jerk_x, jerk_y = np.zeros((n_jerk, size)), np.zeros((n_jerk, size))
        jerk_x[:, self.layout.jerk(0)], jerk_x[:, self.layout.footsteps(0)] = z_u, -sel
        jerk_y[:, self.layout.jerk(1)], jerk_y[:, self.layout.footsteps(1)] = z_u, -sel
        zmp_cos, zmp_sin = _rotating_rows(jerk_x, jerk_y)
        # The state's part, over [x states, y states].
        state_x, state_y = np.zeros((n_jerk, 6)), np.zeros((n_jerk, 6))
        state_x[:, :3], state_y[:, 3:] = pred.z_s, pred.z_s
        state_cos, state_sin = _rotating_rows(state_x, state_y)
        index = schedule.support_index
        edges = ConstraintLayout.EDGES
        on_current = np.repeat(index == 0, edges)
        foot_half = np.where(on_current, 0.0, np.tile(self._foot_half_extents, n_jerk))
        support_half = np.zeros((n_jerk * edges, edges))
        support_half[on_current] = np.tile(np.eye(edges), (n_jerk, 1))[on_current]
        return _PhaseTerms(schedule, hessian, g_map, zmp_cos, zmp_sin, state_cos, state_sin,
                           np.repeat(index, edges), foot_half, support_half,
                           schedule.touchdown_offsets(cfg.sample_period))

    def hessians(self) -> list[FloatArray]:
        """
        Return the Hessian of every phase, computing every phase's terms now.

        :return: one per phase (cached: do not modify).
        """
        return [self._phase(p).H for p in range(self.config.samples_per_step)]

    def touchdown_offsets(self, samples_into_step: int) -> FloatArray:
        """
        Return the time from now to each future footstep's touchdown in a phase [s].

        :param samples_into_step: the phase.
        :return: shape (N_f,) (cached: do not modify).
        """
        return self._phase(samples_into_step).touchdown_offsets

    def build(self, inputs: MpcInputs) -> WalkingQp:
        """
        Assemble the QP for one cycle.

        :param inputs: the current state and references.
        :return: the QP and how to read its solution.
        """
        phase = self._phase(inputs.schedule.samples_into_step)
        support = inputs.support
        origin_x, origin_y = support.x, support.y
        origin = np.array([origin_x, origin_y])
        # In the support rectangle's frame the yaws are relative to it: turning at a steady
        # rate, each phase sees the same ones every step, and so the same matrix.
        cos, sin = math.cos(support.yaw), math.sin(support.yaw)
        rotation = np.array([[cos, -sin], [sin, cos]])
        # The references g depends on, stacked as the columns of g_map expect, per axis.
        stacked = np.empty((self._stacked_rows, 2))
        stacked[:3, 0], stacked[:3, 1] = inputs.com_x, inputs.com_y
        stacked[0] -= origin
        if self.window > 1:
            stacked[self._past_rows] = inputs.past_positions[1 - self.window:] - origin
        stacked[self._velocity_rows] = inputs.velocity_reference
        steps = stacked[self._velocity_rows.stop:]
        steps[:] = inputs.step_reference
        steps[0] += inputs.step_origin - origin
        # Every row is a planar vector: into the QP's frame at once (row-vector form).
        stacked = stacked @ rotation
        g = (phase.g_map @ stacked).T.reshape(-1)

        constraints = self._constraints(inputs, phase)
        upper = np.empty(self.rows.size)
        state = stacked[:3].T.reshape(-1)
        upper[self._zmp_slice] = constraints.zmp_half_extents - constraints.zmp_state @ state
        # The reach and separation rows' bounds, in plain floats (a few numbers).
        swing_x, swing_y = inputs.swing_position.tolist()
        dx, dy = swing_x - origin_x, swing_y - origin_y
        along, across = cos * dx + sin * dy, cos * dy - sin * dx
        reach_cos, reach_sin = math.cos(constraints.reach_yaw), math.sin(constraints.reach_yaw)
        along, across = (reach_cos * along + reach_sin * across,
                         reach_cos * across - reach_sin * along)
        upper[self._reach_slice] = inputs.reach + np.array([along, -along, across, -across])
        separation = self._separation_slice
        upper[separation] = -self.config.foot_separation
        reference = inputs.separation_reference
        span = self._span_slice
        if span.stop > span.start:
            upper[span] = self._span_upper
        if reference is None:
            upper[separation.start] = 0.0
        else:
            dx, dy = reference[0] - origin_x, reference[1] - origin_y
            ref_x, ref_y = cos * dx + sin * dy, cos * dy - sin * dx
            ref_cos = math.cos(constraints.separation_yaw)
            ref_sin = math.sin(constraints.separation_yaw)
            # The reference's coordinates along and across itself (the separation row's
            # frame, the span rows' too).
            ref_along = ref_cos * ref_x + ref_sin * ref_y
            ref_across = ref_cos * ref_y - ref_sin * ref_x
            side = float(inputs.first_side)
            upper[separation.start] -= side * ref_across
            if span.stop > span.start:
                forward, backward, outward = self._span_first
                upper[forward] += ref_along
                upper[backward] -= ref_along
                upper[outward] += side * ref_across
        return WalkingQp(QpProblem(phase.H, g, constraints.matrix, upper), self.layout, origin,
                         rotation)

    def _constraints(self, inputs: MpcInputs, phase: _PhaseTerms) -> _Constraints:
        """Return the inequality matrix, the last one of this phase when the yaws are its."""
        frame = inputs.support.yaw
        yaws = np.empty(self._footstep_count + 1)
        yaws[0] = 0.0
        np.subtract(inputs.footstep_yaws, frame, out=yaws[1:])
        reach_yaw = inputs.reach_yaw - frame
        reference = inputs.separation_reference
        separation_yaw = math.nan if reference is None else reference[2] - frame
        # One per phase and stepping foot: the separation rows' signs alternate with it.
        slot = (phase.schedule.samples_into_step, inputs.first_side)
        cached = self._constraint_cache.get(slot)
        # Relative yaws repeat up to rounding: 1e-12 rad changes a row by 1e-12 of itself.
        support = inputs.support
        support_half = (support.half_length, support.half_width)
        if (cached is not None and cached.support_half == support_half
                and abs(cached.reach_yaw - reach_yaw) < _SAME_YAW
                and (abs(cached.separation_yaw - separation_yaw) < _SAME_YAW
                     or (reference is None and math.isnan(cached.separation_yaw)))
                and float(np.max(np.abs(cached.yaws - yaws))) < _SAME_YAW):
            return cached
        c = np.empty((self.rows.size, self.layout.size))
        row_cos, row_sin = np.cos(yaws)[phase.row_support], np.sin(yaws)[phase.row_support]
        c_zmp = c[self._zmp_slice]
        np.multiply(row_cos[:, None], phase.zmp_cos, out=c_zmp)
        c_zmp += row_sin[:, None] * phase.zmp_sin
        self._footstep_rows(c, reach_yaw, None if reference is None else separation_yaw,
                            yaws[1:], inputs.first_side)
        # Shared by every QP built with these yaws: nobody may change it.
        c.flags.writeable = False
        state = row_cos[:, None] * phase.zmp_state_cos + row_sin[:, None] * phase.zmp_state_sin
        half = phase.foot_half_extents + phase.support_half_extents @ support.half_extents
        constraints = _Constraints(yaws, reach_yaw, separation_yaw,
                                   (support.half_length, support.half_width), c, state, half)
        self._constraint_cache[slot] = constraints
        return constraints

    def soften(self, qp: WalkingQp, slack_weight: float = 1e4) -> WalkingQp:
        """
        Return the QP with the footstep rows (reach, separation, span) made soft.

        Each of those rows gets a slack variable s >= 0 with cost ``slack_weight / 2 s^2``,
        the separation rows :data:`SEPARATION_SLACK_SCALE` times that (feet too close
        collide; a step too long or too wide is only beyond the comfortable reach); the ZMP
        rows stay hard. The ZMP rows alone are always feasible (the ZMP can be put on the
        foot centres), so this QP always has a solution: it is the fallback when the
        footstep constraints cannot all hold, e.g. feet too close for y_sep to be
        reachable, or a state that needs a step beyond the span limits.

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
        weights = np.full(soft, slack_weight)
        separation = self.rows.separation
        weights[separation.start - soft_rows.start:separation.stop - soft_rows.start] *= (
            SEPARATION_SLACK_SCALE)
        hessian[n:, n:] = np.diag(weights)
        c = np.zeros((m + soft, n + soft))
        c[:m, :n] = problem.C
        c[soft_rows, n:] = -np.eye(soft)
        c[m:, n:] = -np.eye(soft)
        upper = np.concatenate([problem.upper, np.zeros(soft)])
        softened = QpProblem(hessian, np.concatenate([problem.g, np.zeros(soft)]), c, upper)
        return WalkingQp(softened, qp.layout, qp.origin, qp.rotation)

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
        # The sample entering the horizon: the gait repeats every two steps, so its edges
        # are likely those of the sample two steps before it (the same foot, the same
        # phase), not those of the last one (on the other foot after a step change).
        period = 2 * self.config.samples_per_step
        if period < self.config.horizon_samples:
            earlier = (self.config.horizon_samples - period) * edges
            shifted[rows.zmp.stop - edges:rows.zmp.stop] = z[earlier:earlier + edges]
        if step_completed:
            separation = rows.separation
            shifted[rows.reach] = 0.0
            shifted[separation] = np.append(z[separation][1:], z[separation][-1])
            n_f = self.rows.footstep_count
            for first in self._span_first if rows.step_span else ():
                block = z[first:first + n_f]
                shifted[first:first + n_f] = np.append(block[1:], block[-1])
        return shifted

    def _footstep_rows(self, c: FloatArray, reach_yaw: float, separation_yaw: float | None,
                       footstep_yaws: FloatArray, first_side: Side) -> None:
        """Swing reach (eq. 25) and foot separation (eqs. 26-28) rows, yaws in the frame."""
        layout = self.layout
        fx, fy = layout.footsteps(0).start, layout.footsteps(1).start
        reach, first = self.rows.reach, self.rows.separation.start
        c[self.rows.footstep_rows] = 0.0
        reach_normals = edge_normals(reach_yaw)
        c[reach, fx] = reach_normals[:, 0]
        c[reach, fy] = reach_normals[:, 1]
        # The first separation row constrains footstep 1 against the current foot, the next
        # ones footstep j + 1 against footstep j; the sign (-1)^(j+b) makes a left foot land
        # left of the other. Without a reference (first step, footstep 1 pinned) the first
        # row stays 0 <= 0.
        sides = np.asarray(float(first_side) * self._alternation, dtype=np.float64)
        if separation_yaw is not None:
            c[first, fx] = sides[0] * math.sin(separation_yaw)
            c[first, fy] = -sides[0] * math.cos(separation_yaw)
        yaws = footstep_yaws[:-1]
        weights = -sides[1:]
        cos, sin = np.cos(yaws), np.sin(yaws)
        lateral_x, lateral_y = -sin * weights, cos * weights
        c[self._separation_rows, self._separation_columns] = np.concatenate(
            [lateral_x, -lateral_x, lateral_y, -lateral_y])
        if self._span_slice.stop > self._span_slice.start:
            self._span_matrix_rows(c, separation_yaw, cos, sin)

    def _span_matrix_rows(self, c: FloatArray, separation_yaw: float | None,
                          cos: FloatArray, sin: FloatArray) -> None:
        """
        Step span rows: footstep j's displacement from j - 1 in j - 1's frame.

        Forward (along j - 1), backward (against it) and outward: the separation rows with
        their sign turned (the distance across, bounded above instead of below).
        """
        layout = self.layout
        fx, fy = layout.footsteps(0).start, layout.footsteps(1).start
        forward, backward, outward = self._span_first
        separation = self._separation_slice
        c[self._along_rows, self._along_columns] = np.concatenate(
            [cos, -cos, sin, -sin, -cos, cos, -sin, sin])
        c[outward:outward + self._footstep_count] = -c[separation]
        if separation_yaw is not None:
            ref_cos, ref_sin = math.cos(separation_yaw), math.sin(separation_yaw)
            c[forward, fx], c[forward, fy] = ref_cos, ref_sin
            c[backward, fx], c[backward, fy] = -ref_cos, -ref_sin
        c[self._span_unlimited] = 0.0

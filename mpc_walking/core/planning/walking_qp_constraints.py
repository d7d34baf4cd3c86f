"""
The walking QP's inequality rows (eqs. 21-28, and the step spans) and their cache.

The rows change only with the footsteps' yaws relative to the support: turning at a steady
rate, each phase sees the same ones every step, so the last matrix of each phase and
stepping foot is kept and reused while the yaws are its. The bounds change every cycle.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mpc_walking.core.geometry import edge_normals
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.mpc_inputs import MpcInputs
from mpc_walking.core.planning.qp_layout import ConstraintLayout, VariableLayout
from mpc_walking.core.planning.walking_qp_terms import PhaseTerms
from mpc_walking.core.walk_types import Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

SAME_YAW = 1e-12
"""Yaws closer than this share a constraint matrix [rad]."""


@dataclass(frozen=True)
class ConstraintMatrix:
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


class WalkingConstraints:
    """
    The rows of one configuration: where their entries go, their cache, their bounds.

    :param config: the MPC configuration.
    :param layout: the variable layout.
    :param rows: the row layout.
    """

    def __init__(self, config: MpcConfig, layout: VariableLayout,
                 rows: ConstraintLayout) -> None:
        self.config, self.layout, self.rows = config, layout, rows
        n_f = config.footstep_count
        self._footstep_count = n_f
        # The last inequality matrix of each phase and side: it changes only with the yaws.
        self._cache: dict[tuple[int, Side], ConstraintMatrix] = {}
        # Footstep j (1-based) is the first one's side times (-1)^(j-1).
        self._alternation = (-1.0) ** np.arange(n_f)
        # The separation rows' entries: row j + 1 couples footsteps j and j + 1 (eq. 27).
        j = np.arange(1, n_f)
        first = rows.separation.start
        fx, fy = layout.footsteps(0), layout.footsteps(1)
        self._separation_rows = np.concatenate([first + j] * 4)
        self._separation_columns = np.concatenate([fx.start + j, fx.start + j - 1,
                                                   fy.start + j, fy.start + j - 1])
        # The span rows: block b (forward, backward, across), footstep j against j - 1; the
        # entries of the forward and backward ones (across: the separation rows negated).
        span = rows.span.start
        blocks = range(ConstraintLayout.SPAN_ROWS)
        self.span_first = [span + b * n_f for b in blocks]
        """The first row of each span block: forward, backward, outward."""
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
        self._zmp_slice, self._reach_slice = rows.zmp, rows.reach
        self._separation_slice = rows.separation
        self._span_slice = rows.span

    def matrix(self, inputs: MpcInputs, phase: PhaseTerms) -> ConstraintMatrix:
        """
        Return the inequality matrix, the last one of this phase when the yaws are its.

        :param inputs: this cycle's inputs.
        :param phase: the phase's terms.
        :return: the matrix (read-only) and the ZMP rows' state map and extents.
        """
        frame = inputs.support.yaw
        yaws = np.empty(self._footstep_count + 1)
        yaws[0] = 0.0
        np.subtract(inputs.footstep_yaws, frame, out=yaws[1:])
        reach_yaw = inputs.reach_yaw - frame
        reference = inputs.separation_reference
        separation_yaw = math.nan if reference is None else reference[2] - frame
        # One per phase and stepping foot: the separation rows' signs alternate with it.
        slot = (phase.schedule.samples_into_step, inputs.first_side)
        cached = self._cache.get(slot)
        # Relative yaws repeat up to rounding: 1e-12 rad changes a row by 1e-12 of itself.
        support = inputs.support
        support_half = (support.half_length, support.half_width)
        if (cached is not None and cached.support_half == support_half
                and abs(cached.reach_yaw - reach_yaw) < SAME_YAW
                and (abs(cached.separation_yaw - separation_yaw) < SAME_YAW
                     or (reference is None and math.isnan(cached.separation_yaw)))
                and float(np.max(np.abs(cached.yaws - yaws))) < SAME_YAW):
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
        constraints = ConstraintMatrix(yaws, reach_yaw, separation_yaw,
                                       (support.half_length, support.half_width), c, state, half)
        self._cache[slot] = constraints
        return constraints

    def upper(self, inputs: MpcInputs, constraints: ConstraintMatrix, state: FloatArray,
              rotation: FloatArray) -> FloatArray:
        """
        Return the rows' bounds of this cycle, in the QP's frame.

        :param inputs: this cycle's inputs.
        :param constraints: the matrix of :meth:`matrix`.
        :param state: the CoM states in the QP's frame, ``[x states, y states]`` (6,).
        :param rotation: ``R_world_qp`` (2, 2).
        :return: the upper bounds, (m,).
        """
        support = inputs.support
        origin_x, origin_y = support.x, support.y
        cos, sin = float(rotation[0, 0]), float(rotation[1, 0])
        upper = np.empty(self.rows.size)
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
                forward, backward, outward = self.span_first
                upper[forward] += ref_along
                upper[backward] -= ref_along
                upper[outward] += side * ref_across
        return upper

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
        forward, backward, outward = self.span_first
        separation = self._separation_slice
        c[self._along_rows, self._along_columns] = np.concatenate(
            [cos, -cos, sin, -sin, -cos, cos, -sin, sin])
        c[outward:outward + self._footstep_count] = -c[separation]
        if separation_yaw is not None:
            ref_cos, ref_sin = math.cos(separation_yaw), math.sin(separation_yaw)
            c[forward, fx], c[forward, fy] = ref_cos, ref_sin
            c[backward, fx], c[backward, fy] = -ref_cos, -ref_sin
        c[self._span_unlimited] = 0.0

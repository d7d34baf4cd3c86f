"""
The walking QP of the paper (eqs. 13-29), assembled as data.

Decision variables ``u = [jerk_x (N), X_f (N_f), jerk_y (N), Y_f (N_f)]`` (eq. 13,
:mod:`.qp_layout`). Positions inside the QP are relative to the centre of the current
support rectangle, which keeps the numbers small wherever the robot is; :class:`WalkingQp`
converts back to the world frame. The cost and the ZMP rows' fixed parts are computed once
per phase of the step (:mod:`.walking_qp_terms`), the rows and their cache in
:mod:`.walking_qp_constraints`, the softened fallback in :mod:`.walking_qp_softening`.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.lipm import LipmAxis, PredictionMatrices
from mpc_walking.core.planning.mpc_inputs import MpcInputs
from mpc_walking.core.planning.qp_layout import ConstraintLayout, VariableLayout
from mpc_walking.core.planning.qp_problem import QpProblem
from mpc_walking.core.planning.walking_qp_constraints import WalkingConstraints
from mpc_walking.core.planning.walking_qp_softening import soften
from mpc_walking.core.planning.walking_qp_terms import phase_terms, PhaseTerms, VelocityMaps
import numpy as np
from numpy.typing import NDArray

__all__ = ['ConstraintLayout', 'MpcInputs', 'VariableLayout', 'WalkingQp', 'WalkingQpBuilder']

FloatArray = NDArray[np.float64]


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
        if first_interval is not None and config.mean_velocity_samples:
            raise ConfigError('mean_velocity_window', config.mean_velocity_window,
                              'zero for a re-plan between samples')
        self.velocity = VelocityMaps.of(config, self.prediction)
        """The tracked velocity's prediction (instantaneous, or a window's mean)."""
        self.constraints = WalkingConstraints(config, self.layout, self.rows)
        """The rows, their cache and their bounds."""
        # Built on first use: a builder for a re-plan between samples sees one or two.
        self._phases: dict[int, PhaseTerms] = {}
        # The references g depends on, stacked per axis: state, past, velocity, steps.
        window = self.velocity.window
        past = window - 1 if window else 0
        self._stacked_rows = 3 + past + n_samples + config.footstep_count
        self._past_rows = slice(3, 3 + past)
        self._velocity_rows = slice(3 + past, 3 + past + n_samples)

    def _phase(self, samples_into_step: int) -> PhaseTerms:
        phase = self._phases.get(samples_into_step)
        if phase is None:
            phase = self._phases[samples_into_step] = phase_terms(
                self.config, self.layout, self.prediction, self.velocity, samples_into_step)
        return phase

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
        origin = np.array([support.x, support.y])
        # In the support rectangle's frame the yaws are relative to it: turning at a steady
        # rate, each phase sees the same ones every step, and so the same matrix.
        cos, sin = math.cos(support.yaw), math.sin(support.yaw)
        rotation = np.array([[cos, -sin], [sin, cos]])
        # The references g depends on, stacked as the columns of g_map expect, per axis.
        stacked = np.empty((self._stacked_rows, 2))
        stacked[:3, 0], stacked[:3, 1] = inputs.com_x, inputs.com_y
        stacked[0] -= origin
        window = self.velocity.window
        if window > 1:
            stacked[self._past_rows] = inputs.past_positions[1 - window:] - origin
        stacked[self._velocity_rows] = inputs.velocity_reference
        steps = stacked[self._velocity_rows.stop:]
        steps[:] = inputs.step_reference
        steps[0] += inputs.step_origin - origin
        # Every row is a planar vector: into the QP's frame at once (row-vector form).
        stacked = stacked @ rotation
        g = (phase.g_map @ stacked).T.reshape(-1)
        constraints = self.constraints.matrix(inputs, phase)
        upper = self.constraints.upper(inputs, constraints, stacked[:3].T.reshape(-1),
                                       rotation)
        return WalkingQp(QpProblem(phase.H, g, constraints.matrix, upper), self.layout, origin,
                         rotation)

    def soften(self, qp: WalkingQp, slack_weight: float = 1e4) -> WalkingQp:
        """
        Return the QP with the footstep rows (reach, separation, span) made soft.

        :param qp: a walking QP from :meth:`build`.
        :param slack_weight: penalty on the squared slacks [1/m^2].
        :return: the softened QP (see :func:`.walking_qp_softening.soften`).
        """
        return WalkingQp(soften(qp.problem, self.rows, slack_weight), qp.layout, qp.origin,
                         qp.rotation)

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
            for first in self.constraints.span_first if rows.step_span else ():
                block = z[first:first + n_f]
                shifted[first:first + n_f] = np.append(block[1:], block[-1])
        return shifted

"""
Discrete 3D linear inverted pendulum, one horizontal axis at a time.

The state of one axis is ``[position, velocity, acceleration]`` of the CoM [m, m/s, m/s^2];
the input is the CoM jerk [m/s^3], held constant over a sample (eqs. 3-8 of the paper), so
the discretisation is exact. The ZMP is ``position - h / g * acceleration`` (eqs. 1, 7).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class LipmAxis:
    """
    Exact discretisation of one CoM axis with piecewise-constant jerk.

    :param sample_period: T [s].
    :param com_height: h [m].
    :param gravity: g [m/s^2].
    """

    sample_period: float
    com_height: float
    gravity: float

    @property
    def A(self) -> FloatArray:  # noqa: N802 -- the paper's name
        """Return the state transition matrix (eq. 6)."""
        t = self.sample_period
        return np.array([[1.0, t, t * t / 2.0], [0.0, 1.0, t], [0.0, 0.0, 1.0]])

    @property
    def B(self) -> FloatArray:  # noqa: N802 -- the paper's name
        """Return the jerk input vector (eq. 6)."""
        t = self.sample_period
        return np.array([t ** 3 / 6.0, t * t / 2.0, t])

    @property
    def C(self) -> FloatArray:  # noqa: N802 -- the paper's name
        """Return the ZMP output row (eq. 8)."""
        return np.array([1.0, 0.0, -self.com_height / self.gravity])

    def step(self, state: FloatArray, jerk: float) -> FloatArray:
        """
        Advance one axis by one sample.

        :param state: ``[p, v, a]`` at sample k.
        :param jerk: jerk held over the sample [m/s^3].
        :return: the state at sample k + 1.
        """
        return self.A @ state + self.B * jerk

    def zmp(self, state: FloatArray) -> float:
        """
        Return the ZMP coordinate of a state [m].

        :param state: ``[p, v, a]``.
        :return: the ZMP coordinate on this axis.
        """
        return float(self.C @ state)

    def evaluate(self, state: FloatArray, jerk: float, dt: float) -> FloatArray:
        """
        Return the state ``dt`` seconds after ``state`` under a constant jerk.

        :param state: ``[p, v, a]`` at the start.
        :param jerk: constant jerk [m/s^3].
        :param dt: elapsed time [s], normally in [0, T].
        :return: ``[p, v, a]`` at the later time.
        """
        p, v, a = state
        return np.array([
            p + v * dt + a * dt * dt / 2.0 + jerk * dt ** 3 / 6.0,
            v + a * dt + jerk * dt * dt / 2.0,
            a + jerk * dt,
        ])


@dataclass(frozen=True)
class PredictionMatrices:
    """
    Horizon prediction ``Y = P_s x(k) + P_u jerks`` for one axis (eqs. 9-12).

    Row i (0-based) predicts sample k + i + 1; column j of each ``*_u`` matrix is the jerk
    applied over sample k + j.

    :param p_s: position from the state, (N, 3).
    :param p_u: position from the jerks, (N, N).
    :param v_s: velocity from the state, (N, 3).
    :param v_u: velocity from the jerks, (N, N).
    :param a_s: acceleration from the state, (N, 3).
    :param a_u: acceleration from the jerks, (N, N).
    :param z_s: ZMP from the state, (N, 3).
    :param z_u: ZMP from the jerks, (N, N).
    """

    p_s: FloatArray
    p_u: FloatArray
    v_s: FloatArray
    v_u: FloatArray
    a_s: FloatArray
    a_u: FloatArray
    z_s: FloatArray
    z_u: FloatArray

    @classmethod
    def build(cls, axis: LipmAxis, horizon: int,
              first_interval: float | None = None) -> PredictionMatrices:
        """
        Build the matrices from powers of the exact transition matrix.

        :param axis: the discrete model.
        :param horizon: N, number of predicted samples.
        :param first_interval: the time from the state to the first predicted sample, when
            it is shorter than T (a re-plan between samples: the later samples keep their
            instants), or None for T [s].
        :return: the prediction matrices.
        """
        a, b = axis.A, axis.B
        first = LipmAxis(first_interval, axis.com_height, axis.gravity) if first_interval else axis
        state_rows = np.zeros((horizon, 3, 3))
        input_rows = np.zeros((horizon, 3, horizon))
        # x(k+1) = A_1 x(k) + B_1 u(k), then x(k+i+1) = A x(k+i) + B u(k+i).
        state_rows[0] = first.A
        input_rows[0, :, 0] = first.B
        for i in range(1, horizon):
            state_rows[i] = a @ state_rows[i - 1]
            input_rows[i] = a @ input_rows[i - 1]
            input_rows[i, :, i] = b
        c = axis.C
        return cls(
            p_s=state_rows[:, 0, :].copy(), p_u=input_rows[:, 0, :].copy(),
            v_s=state_rows[:, 1, :].copy(), v_u=input_rows[:, 1, :].copy(),
            a_s=state_rows[:, 2, :].copy(), a_u=input_rows[:, 2, :].copy(),
            z_s=np.einsum('k,nkj->nj', c, state_rows), z_u=np.einsum('k,nkj->nj', c, input_rows),
        )

    @cached_property
    def _stacked(self) -> tuple[FloatArray, FloatArray]:
        """Return the maps to ``[p; v; a]`` at samples 0..N from the state and the jerks."""
        n = self.p_u.shape[0]
        state, jerk = np.zeros((3 * (n + 1), 3)), np.zeros((3 * (n + 1), n))
        for k, (from_state, from_jerk) in enumerate(((self.p_s, self.p_u), (self.v_s, self.v_u),
                                                     (self.a_s, self.a_u))):
            first = k * (n + 1)
            state[first, k] = 1.0  # sample 0 is the state itself
            state[first + 1:first + n + 1] = from_state
            jerk[first + 1:first + n + 1] = from_jerk
        return state, jerk

    def trajectory(self, state: FloatArray, jerks: FloatArray
                   ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """
        Return the predicted positions, velocities and accelerations at samples 0..N.

        :param state: rows ``[p, v, a]``, one column per axis, (3, axes).
        :param jerks: the jerks, (N, axes) [m/s^3].
        :return: three (N + 1, axes) arrays (views of one), sample 0 the state.
        """
        from_state, from_jerk = self._stacked
        stacked = from_state @ state + from_jerk @ jerks
        count = self.p_u.shape[0] + 1
        return stacked[:count], stacked[count:2 * count], stacked[2 * count:]

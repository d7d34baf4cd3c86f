"""
Which footstep supports each predicted sample, and the selection matrices U_c, U.

Step j of the horizon covers samples [S j, S j + S) where S is the number of samples per
step. With p samples of the current step already elapsed, predicted sample i (1..N) is
supported by footstep ``(p + i) // S``: 0 is the current support, 1..N_f the decision
variables. With N a multiple of S there are always N / S future footsteps, each supporting
at least one sample, and the swing foot touches down in ``(S - p) T``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class GaitSchedule:
    """
    The support sequence over the horizon for one phase of the current step.

    :param samples_into_step: p, samples of the current step already elapsed (0..S-1).
    :param samples_per_step: S.
    :param horizon: N.
    """

    samples_into_step: int
    samples_per_step: int
    horizon: int

    def __post_init__(self) -> None:
        if not 0 <= self.samples_into_step < self.samples_per_step:
            raise ValueError(f'samples_into_step = {self.samples_into_step} is not in '
                             f'[0, {self.samples_per_step})')

    @property
    def footstep_count(self) -> int:
        """Return N_f, the number of future footsteps."""
        return self.horizon // self.samples_per_step

    @property
    def support_index(self) -> IntArray:
        """Return the footstep (0 = current) supporting each predicted sample, shape (N,)."""
        i = np.arange(1, self.horizon + 1)
        return (self.samples_into_step + i) // self.samples_per_step

    @property
    def samples_to_touchdown(self) -> int:
        """Return the number of samples until the swing foot lands."""
        return self.samples_per_step - self.samples_into_step

    def touchdown_offsets(self, sample_period: float) -> FloatArray:
        """
        Return the time from now to each future footstep's touchdown [s].

        :param sample_period: T [s].
        :return: shape (N_f,).
        """
        j = np.arange(self.footstep_count)
        steps = self.samples_to_touchdown + j * self.samples_per_step
        return np.asarray(steps * sample_period, dtype=np.float64)

    @property
    def current_selection(self) -> FloatArray:
        """Return U_c: 1 where the current support foot supports the sample, shape (N,)."""
        return np.asarray(self.support_index == 0, dtype=np.float64)

    @property
    def future_selection(self) -> FloatArray:
        """Return U: U[i, j] = 1 when footstep j + 1 supports sample i, shape (N, N_f)."""
        index = self.support_index
        future = np.arange(1, self.footstep_count + 1)
        return np.asarray(index[:, None] == future[None, :], dtype=np.float64)

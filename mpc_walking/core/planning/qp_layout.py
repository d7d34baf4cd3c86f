"""
Where the walking QP's variables and rows live (eqs. 13 and 21-28 of the paper).

Decision variables ``u = [jerk_x (N), X_f (N_f), jerk_y (N), Y_f (N_f)]`` (eq. 13); rows:
the ZMP's, the swing reach's, the separation's, and the step spans' (not in the paper).
"""

from __future__ import annotations

from dataclasses import dataclass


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

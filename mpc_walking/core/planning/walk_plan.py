"""
The output of one MPC cycle: CoM and ZMP trajectories and the footstep plan.

All positions are in the world frame [m], times in seconds on the planner's clock.
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
import math

from mpc_walking.core.geometry import SupportRectangle
from mpc_walking.core.planning.qp_solver import SolveStatus
from mpc_walking.core.trajectory import WalkTrajectory
from mpc_walking.core.walk_types import Footstep, GaitMode
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class PlanStatus(enum.Enum):
    """How a plan was obtained."""

    OPTIMAL = 'optimal'
    """The QP was solved."""
    CORRECTION_REDUCED = 'correction_reduced'
    """The QP from the measured state was infeasible; solved from the state with a share of
    this cycle's correction (``WalkPlanner.correction_shares``), the rest left to the legs."""
    SOFTENED = 'softened'
    """The QP was infeasible; solved with the reach and separation constraints made soft."""
    PREVIOUS_SHIFTED = 'previous_shifted'
    """The QP failed; the previous plan, advanced one sample, is reused."""


@dataclass(frozen=True)
class WalkPlan:
    """
    One receding-horizon plan, sampled every T from its start time.

    Sample 0 is the state at ``time``; sample i is at ``time + i T``. Between samples the
    CoM follows the constant jerk ``jerks[i]`` exactly.

    :param time: time of sample 0 [s].
    :param sample_period: T [s].
    :param status: how the plan was obtained.
    :param solve_status: the QP solver's status this cycle.
    :param com_position: CoM ``[x, y]`` at samples 0..N, (N+1, 2) [m].
    :param com_velocity: (N+1, 2) [m/s].
    :param com_acceleration: (N+1, 2) [m/s^2].
    :param zmp: ZMP at samples 0..N, (N+1, 2) [m].
    :param jerks: CoM jerk over samples 0..N-1, (N, 2) [m/s^3].
    :param footsteps: planned footsteps 1..N_f (none while standing).
    :param touchdown_times: when each planned footstep lands, (N_f,) [s].
    :param support_foot: the foot on the ground now.
    :param swing_foot: where the other foot is now (on the ground during the first step).
    :param lift_off_foot: where the swing foot left the ground for this step.
    :param support_polygon: the rectangle containing the ZMP now.
    :param samples_into_step: p, samples of the current step elapsed.
    :param mode: standing, starting (the first, weight-shifting step) or walking.
    :param trajectory: the plan as the legs use it: CoM (with z), ZMP and every step.
    :param setup_time: time spent building the QP [s].
    :param solve_time: time spent in the solver [s].
    :param iterations: solver iterations.
    """

    time: float
    sample_period: float
    status: PlanStatus
    solve_status: SolveStatus
    com_position: FloatArray
    com_velocity: FloatArray
    com_acceleration: FloatArray
    zmp: FloatArray
    jerks: FloatArray
    footsteps: tuple[Footstep, ...]
    touchdown_times: FloatArray
    support_foot: Footstep
    swing_foot: Footstep
    lift_off_foot: Footstep
    support_polygon: SupportRectangle
    samples_into_step: int
    mode: GaitMode
    trajectory: WalkTrajectory
    setup_time: float
    solve_time: float
    iterations: int

    @property
    def starting(self) -> bool:
        """Return True during the weight-shifting first step."""
        return self.mode is GaitMode.STARTING

    @property
    def horizon(self) -> int:
        """Return N, the number of predicted samples."""
        return int(self.jerks.shape[0])

    @property
    def is_finite(self) -> bool:
        """Return True when every number of the plan is finite (as built, always)."""
        # A sum is finite only when every term is (NaN and infinities propagate): one
        # reduction per array instead of an element-wise test. Terms so large that their
        # sum overflows count as non-finite too: such a plan is not sent either.
        total = (float(self.com_position.sum()) + float(self.com_velocity.sum())
                 + float(self.com_acceleration.sum()) + float(self.zmp.sum()))
        for foot in (*self.footsteps, self.support_foot, self.swing_foot):
            total += foot.x + foot.y + foot.yaw
        return math.isfinite(total)

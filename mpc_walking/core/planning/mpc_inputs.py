"""Everything that changes from one MPC cycle to the next: the walking QP's inputs."""

from __future__ import annotations

from dataclasses import dataclass

from mpc_walking.core.geometry import SupportRectangle
from mpc_walking.core.planning.gait_schedule import GaitSchedule
from mpc_walking.core.walk_types import Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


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

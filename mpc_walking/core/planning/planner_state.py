"""
What the walking planner knows between two cycles, as one immutable value.

A cycle maps a :class:`PlannerState` to the next one (``dataclasses.replace``); nothing in
it is changed in place, so the state a plan started from is its own snapshot: the rewind
between samples restores it by reference, and a field added here is restored with the rest.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math

from mpc_walking.core.geometry import rotate_planar
from mpc_walking.core.walk_types import Footstep, GaitMode, Side, VelocityCommand
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def frozen_array(values: FloatArray) -> FloatArray:
    """
    Return a read-only copy of an array (a state's arrays are never changed in place).

    :param values: the array.
    :return: the copy, not writeable.
    """
    copy = np.array(values, dtype=float)
    copy.flags.writeable = False
    return copy


@dataclass(frozen=True, eq=False)
class PreviousSolution:
    """
    The last plan's decision variables in the world frame, for warm start and fallback.

    :param jerks: CoM jerks, (N, 2) [m/s^3].
    :param footsteps: footstep positions, (N_f, 2) [m] ((0, 2) while standing).
    :param multipliers: the solver's multipliers, or None.
    """

    jerks: FloatArray
    footsteps: FloatArray
    multipliers: FloatArray | None


@dataclass(frozen=True, eq=False)
class PlannerState:
    """
    The planner's state at one sample instant (compared by identity: it holds arrays).

    :param com: CoM state, rows ``[position, velocity, acceleration]``, columns x, y
        [m, m/s, m/s^2] (read-only).
    :param time: the sample's time [s].
    :param mode: standing, starting (the weight-shift step) or walking.
    :param samples_into_step: p, samples of the current step elapsed.
    :param idle_samples: consecutive samples planned with a zero command.
    :param support: the foot supporting the robot now (while starting: the foot that
        swings first).
    :param swing: the current pose of the other foot (while starting: the first support).
    :param lift_off: where the swing foot left the ground for this step.
    :param left: the left foot's last pose on the ground.
    :param right: the right foot's last pose on the ground.
    :param heading: the integrated commanded heading [rad].
    :param history: CoM positions of the last samples, oldest first, for the mean-velocity
        window [m].
    :param previous: the last plan's solution, or None.
    :param steps_taken: steps landed since the planner was built.
    :param lift_off_after: the swing foot lifts off no earlier than this (a quick
        recovery step lifts off when decided) [s].
    :param recovery_step: whether the current step is planned as a recovery.
    :param step_command: the command at the current step's first sample, robot frame: the
        one its CoM momentum was planned for, and the reference of the footstep it ends
        on (see :meth:`MpcInputAssembly.step_reference`).
    """

    com: FloatArray
    time: float
    mode: GaitMode
    samples_into_step: int
    idle_samples: int
    support: Footstep
    swing: Footstep
    lift_off: Footstep
    left: Footstep
    right: Footstep
    heading: float
    history: tuple[FloatArray, ...]
    previous: PreviousSolution | None
    steps_taken: int
    lift_off_after: float
    recovery_step: bool
    step_command: VelocityCommand = VelocityCommand()

    def foot(self, side: Side) -> Footstep:
        """
        Return a foot's last pose on the ground.

        :param side: which foot.
        :return: its pose.
        """
        return self.left if side is Side.LEFT else self.right

    def with_foot(self, foot: Footstep) -> PlannerState:
        """
        Return the state with one foot's pose on the ground replaced.

        :param foot: the foot landed (its side says which).
        :return: the new state.
        """
        return replace(self, left=foot) if foot.side is Side.LEFT else replace(self, right=foot)

    def planned_foot(self, side: Side) -> Footstep:
        """
        Return where the plan has a foot on the ground now.

        :param side: which foot.
        :return: the support foot, or the other foot's last landing (in the air: where it
            lifted off).
        """
        return self.support if side is self.support.side else self.foot(side)

    @property
    def starting(self) -> bool:
        """Return True during the weight-shifting first step."""
        return self.mode is GaitMode.STARTING

    @property
    def position(self) -> FloatArray:
        """Return the CoM position ``[x, y]`` [m]."""
        position: FloatArray = self.com[0]
        return position


def standing_state(left_foot: Footstep, right_foot: Footstep, at: float, history_length: int,
                   steps_taken: int = 0) -> PlannerState:
    """
    Return the state standing at rest over two feet.

    :param left_foot: the left foot's pose.
    :param right_foot: the right foot's pose.
    :param at: the time [s].
    :param history_length: how many past positions the mean-velocity window keeps.
    :param steps_taken: the steps counted so far (a restart standing keeps counting).
    :return: the state, the CoM above the feet's midpoint, facing their mean yaw.
    """
    midpoint = (left_foot.position + right_foot.position) / 2.0
    com = np.zeros((3, 2))
    com[0] = midpoint
    heading = math.atan2(math.sin(left_foot.yaw) + math.sin(right_foot.yaw),
                         math.cos(left_foot.yaw) + math.cos(right_foot.yaw))
    rest = frozen_array(midpoint)
    return PlannerState(
        com=frozen_array(com), time=at, mode=GaitMode.STANDING, samples_into_step=0,
        idle_samples=0, support=right_foot, swing=left_foot, lift_off=left_foot,
        left=left_foot, right=right_foot, heading=heading,
        history=tuple(rest for _ in range(history_length)), previous=None,
        steps_taken=steps_taken, lift_off_after=-math.inf, recovery_step=False)


def side_by_side(centre: FloatArray, heading: float, width: float
                 ) -> tuple[Footstep, Footstep]:
    """
    Return two feet side by side about a point.

    :param centre: their midpoint ``[x, y]`` [m].
    :param heading: the yaw both face [rad].
    :param width: the distance between them [m].
    :return: the left and the right foot.
    """
    lateral = rotate_planar(heading, np.array([0.0, width / 2.0]))
    return (Footstep(float(centre[0] + lateral[0]), float(centre[1] + lateral[1]), heading,
                     Side.LEFT),
            Footstep(float(centre[0] - lateral[0]), float(centre[1] - lateral[1]), heading,
                     Side.RIGHT))


def blended_com(com: FloatArray, position: FloatArray, gain: float,
                velocity: FloatArray | None, velocity_gain: float) -> FloatArray | None:
    """
    Return a CoM state with a measured position (and velocity) blended in.

    :param com: the predicted state, rows ``[p, v, a]``, columns x, y.
    :param position: measured CoM ``[x, y]`` [m]; ignored unless finite.
    :param gain: blend gain in [0, 1]; 0 keeps the prediction, 1 takes the measurement.
    :param velocity: measured CoM velocity ``[vx, vy]`` [m/s], or None.
    :param velocity_gain: its blend gain in [0, 1]; the velocity is blended only when it
        is finite and the gain in range.
    :return: the blended state (read-only), or None when the position or its gain is not
        usable.
    """
    if not (np.all(np.isfinite(position)) and 0.0 <= gain <= 1.0):
        return None
    blended = np.array(com)
    blended[0] += gain * (np.asarray(position) - blended[0])
    if velocity is not None and np.all(np.isfinite(velocity)) and 0.0 <= velocity_gain <= 1.0:
        blended[1] += velocity_gain * (np.asarray(velocity) - blended[1])
    return frozen_array(blended)

"""
The gait of the planner: standing, the weight-shift start, walking, and back to standing.

Every transition maps a :class:`PlannerState` to a new one. Integrating the CoM over a
sample, moving the swing foot towards its planned footstep, landing it and swapping the
feet, starting, resuming and stopping all live here; what the QP decides (the jerks and
the footsteps) comes in as arguments.
"""

from __future__ import annotations

from dataclasses import replace

from mpc_walking.core.geometry import double_support_rectangle, SupportRectangle, wrap_angle
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.gait_schedule import GaitSchedule
from mpc_walking.core.planning.lipm import LipmAxis
from mpc_walking.core.planning.planner_state import frozen_array, PlannerState
from mpc_walking.core.walk_types import Footstep, GaitMode, Side, VelocityCommand
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

STOP_MAX_YAW_DIFFERENCE = 0.02
"""Feet must be this parallel to stop walking [rad]."""
STOP_HULL_SHARE = 0.9
"""The capture point must be inside this share of the double-support rectangle to stop."""


class GaitStateMachine:
    """
    The gait's transitions for one configuration.

    :param config: MPC configuration.
    """

    def __init__(self, config: MpcConfig) -> None:
        self.config = config
        self.axis = LipmAxis(config.sample_period, config.com_height, config.gravity)
        """The LIPM of one axis over one sample (its ZMP row depends on the CoM height)."""
        self.history_length = max(config.mean_velocity_samples - 1, 0)
        """How many past CoM positions the mean-velocity window keeps."""

    def schedule(self, state: PlannerState) -> GaitSchedule:
        """
        Return the support sequence over the horizon in the state's phase of the step.

        :param state: the state.
        :return: the schedule.
        """
        return GaitSchedule(state.samples_into_step, self.config.samples_per_step,
                            self.config.horizon_samples)

    def support_polygon(self, state: PlannerState) -> SupportRectangle:
        """
        Return the rectangle the ZMP must be in now.

        :param state: the state.
        :return: the support foot's rectangle walking, both feet's hull otherwise.
        """
        cfg = self.config
        if state.mode is GaitMode.WALKING:
            return SupportRectangle.of_foot(state.support, cfg.foot_length, cfg.foot_width)
        return double_support_rectangle(state.support, state.swing, cfg.foot_length,
                                        cfg.foot_width)

    def integrate(self, state: PlannerState, jerk: FloatArray, interval: float
                  ) -> PlannerState:
        """
        Return the state one interval on under a constant CoM jerk.

        :param state: the state.
        :param jerk: the jerk ``[x, y]`` over the interval [m/s^3].
        :param interval: the interval: a sample period, or less after a rewind [s].
        :return: the CoM, its history and the time advanced; the feet unchanged.
        """
        history = state.history
        if self.history_length:
            history = (history + (state.position,))[-self.history_length:]
        if interval < self.config.sample_period:
            com = np.column_stack([self.axis.evaluate(state.com[:, axis], jerk[axis], interval)
                                   for axis in (0, 1)])
        else:
            # Both axes at once: x(k+1) = A x(k) + B u(k), a column per axis.
            com = self.axis.A @ state.com + self.axis.B[:, None] * jerk
        return replace(state, com=frozen_array(com), history=history,
                       time=state.time + interval)

    def move_feet(self, state: PlannerState, target: Footstep, yaw_rate: float
                  ) -> PlannerState:
        """
        Return the state with the heading turned and the swing foot one sample on.

        The swing foot moves at constant speed towards the planned footstep and lands on it
        at the step's last sample; then the feet swap, and after a whole step of zero
        command with the capture point inside the feet the robot stands.

        :param state: the state after :meth:`integrate`.
        :param target: the planned footstep 1.
        :param yaw_rate: the commanded yaw rate [rad/s].
        :return: the new state.
        """
        cfg = self.config
        remaining = cfg.samples_per_step - state.samples_into_step
        swing = state.swing
        step = (target.position - swing.position) / remaining
        yaw = swing.yaw + wrap_angle(target.yaw - swing.yaw) / remaining
        state = replace(state, heading=state.heading + yaw_rate * cfg.sample_period,
                        swing=Footstep(float(swing.x + step[0]), float(swing.y + step[1]),
                                       yaw, swing.side),
                        samples_into_step=state.samples_into_step + 1)
        if state.samples_into_step < cfg.samples_per_step:
            return state
        landed = Footstep(target.x, target.y, target.yaw, target.side)
        was_starting = state.mode is GaitMode.STARTING
        state = replace(
            state.with_foot(landed), swing=state.support, lift_off=state.support,
            support=landed, samples_into_step=0, recovery_step=False, mode=GaitMode.WALKING,
            # (the starting step's footstep is a weight shift, not a step)
            steps_taken=state.steps_taken + (0 if was_starting else 1))
        if not was_starting and self.can_stop(state):
            state = replace(state, mode=GaitMode.STANDING, previous=None)
        return state

    def can_stop(self, state: PlannerState) -> bool:
        """
        Return True when the robot may stand still now, at a touchdown.

        :param state: the state just after a touchdown.
        :return: whether it stands from the next cycle on.
        """
        cfg = self.config
        if state.idle_samples < cfg.samples_per_step:
            return False
        if abs(wrap_angle(state.support.yaw - state.swing.yaw)) > STOP_MAX_YAW_DIFFERENCE:
            return False
        hull = double_support_rectangle(state.support, state.swing, cfg.foot_length,
                                        cfg.foot_width)
        if hull.half_width <= cfg.foot_width / 2.0:
            return False  # not side by side: no double-support polygon to stand on
        inner = SupportRectangle(hull.x, hull.y, hull.yaw, STOP_HULL_SHARE * hull.half_length,
                                 STOP_HULL_SHARE * hull.half_width)
        capture_point = state.com[0] + state.com[1] / cfg.omega
        return inner.distance_outside(capture_point) == 0.0

    @staticmethod
    def start_walking(state: PlannerState, command: VelocityCommand) -> PlannerState:
        """
        Return the state at the start of the weight-shift step from standing.

        :param state: a standing state.
        :param command: the first non-zero command.
        :return: the state starting, the first support foot pinned as the "swing" foot
            (landing it swaps the feet like any other step).
        """
        # Stepping right first with the right foot (left otherwise) never crosses the feet.
        first_support = Side.LEFT if command.lateral < 0.0 else Side.RIGHT
        first = state.foot(first_support)
        return replace(state, swing=first, lift_off=first,
                       support=state.foot(first_support.other), mode=GaitMode.STARTING,
                       samples_into_step=0, idle_samples=0, previous=None)

    @staticmethod
    def step_with(state: PlannerState, stepping: Side, samples_into_step: int
                  ) -> PlannerState:
        """
        Return the state with one foot about to step, some samples into its step.

        :param state: the state.
        :param stepping: the foot that steps.
        :param samples_into_step: how far into the step it starts (a quicker step).
        :return: the new state.
        """
        foot = state.foot(stepping)
        return replace(state, support=state.foot(stepping.other), swing=foot, lift_off=foot,
                       samples_into_step=samples_into_step)

"""
The MPC's inputs of one cycle, assembled from the planner's state and the command.

The support rectangle, the footstep yaws, the swing reach, the separation reference, the
velocity reference over the horizon (turning with the commanded yaw rate), the window's
past positions and the step displacements the command asks of each footstep.
"""

from __future__ import annotations

from collections.abc import Callable
import math

from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.gait_schedule import GaitSchedule
from mpc_walking.core.planning.gait_state_machine import GaitStateMachine
from mpc_walking.core.planning.planner_state import PlannerState
from mpc_walking.core.planning.walking_qp import MpcInputs
from mpc_walking.core.walk_types import GaitMode, Side, VelocityCommand
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
WalkingTouchdowns = Callable[[int], FloatArray]
"""The time from a phase's sample to each footstep's touchdown, by phase [s]."""


class MpcInputAssembly:
    """
    Builds :class:`MpcInputs` for one configuration.

    :param config: MPC configuration.
    :param gait: the gait of the same configuration (its support polygon).
    :param touchdown_offsets: the time from a phase's sample to each footstep's touchdown,
        by phase (``WalkingQpBuilder.touchdown_offsets``) [s].
    """

    def __init__(self, config: MpcConfig, gait: GaitStateMachine,
                 touchdown_offsets: WalkingTouchdowns) -> None:
        self.config = config
        self._gait = gait
        self._touchdown_offsets = touchdown_offsets
        self.sample_times = config.sample_period * np.arange(1.0, config.horizon_samples + 1.0)
        """The horizon's sample times after the current one, (N,) [s]."""
        self._foot_speeds = np.array([config.max_foot_speed_x, config.max_foot_speed_x,
                                      config.max_foot_speed_y, config.max_foot_speed_y])
        self._no_history = np.zeros((0, 2))
        self._no_step_reference = np.zeros((config.footstep_count, 2))

    def inputs(self, state: PlannerState, schedule: GaitSchedule, command: VelocityCommand,
               sample_start: float, step_reference: bool) -> MpcInputs:
        """
        Return this cycle's inputs.

        :param state: the state planned from.
        :param schedule: its phase of the step.
        :param command: the velocity reference, robot frame.
        :param sample_start: the sample instant the cycle belongs to (later than the state's
            time after a rewind) [s].
        :param step_reference: whether the QP weighs the footsteps (their reference is
            computed only then).
        :return: the inputs.
        """
        cfg = self.config
        touchdown = self._touchdown_offsets(schedule.samples_into_step)
        yaws = state.heading + command.yaw_rate * touchdown
        support, swing = state.support, state.swing
        if state.mode is GaitMode.STARTING:
            yaws[0] = swing.yaw
            separation = None
            reach = np.zeros(4)
        else:
            separation = (support.x, support.y, support.yaw)
            t_touch = (sample_start - state.time
                       + schedule.samples_to_touchdown * cfg.sample_period)
            reach = t_touch * self._foot_speeds
        past = (np.array(state.history) if cfg.mean_velocity_samples > 1
                else self._no_history)
        return MpcInputs(
            com_x=state.com[:, 0].copy(), com_y=state.com[:, 1].copy(), schedule=schedule,
            support=self._gait.support_polygon(state), separation_reference=separation,
            swing_position=swing.position, reach_yaw=support.yaw, reach=reach,
            footstep_yaws=yaws, first_side=swing.side,
            velocity_reference=self.velocity_reference(state.heading, command),
            past_positions=past, step_origin=support.position,
            step_reference=(self.step_reference(command, support.yaw, yaws, swing.side,
                                                state.step_command)
                            if step_reference else self._no_step_reference))

    def velocity_reference(self, heading: float, command: VelocityCommand) -> FloatArray:
        """
        Return the world CoM velocity the command asks at samples 1..N, (N, 2) [m/s].

        :param heading: the heading now [rad].
        :param command: the command, robot frame; it turns with the heading.
        :return: the reference.
        """
        velocity = np.empty((self.config.horizon_samples, 2))
        if command.yaw_rate:
            sample_yaws = heading + command.yaw_rate * self.sample_times
            cos, sin = np.cos(sample_yaws), np.sin(sample_yaws)
            velocity[:, 0] = cos * command.forward - sin * command.lateral
            velocity[:, 1] = sin * command.forward + cos * command.lateral
        else:
            c, s = math.cos(heading), math.sin(heading)
            velocity[:] = (c * command.forward - s * command.lateral,
                           s * command.forward + c * command.lateral)
        return velocity

    def step_reference(self, command: VelocityCommand, support_yaw: float,
                       yaws: FloatArray, first_side: Side,
                       first_command: VelocityCommand) -> FloatArray:
        """
        Return the displacements f_j - f_(j-1) the command asks of the footsteps [m].

        Footstep 1 ends the step in progress, whose CoM momentum the ZMP pattern of the
        command at its start built: its displacement is that command's. A command change
        within a step moves the footsteps after it, the first one it can plan a step for;
        asked of footstep 1, a sideways walk stopped put the leading foot where standing
        wants it while the CoM still moved to that side, and the ZMP alone had to stop it
        at the sole's edge (``docs/robustness.md``).

        :param command: the command, robot frame.
        :param support_yaw: the support foot's yaw [rad].
        :param yaws: the footsteps' yaws [rad].
        :param first_side: the side of footstep 1.
        :param first_command: the command footstep 1's displacement follows (the one its
            step started with), robot frame.
        :return: (N_f, 2), world frame.
        """
        cfg = self.config
        # A few footsteps: scalar arithmetic, cheaper than arrays this small.
        half_separation = cfg.foot_separation / 2.0
        wanted = np.empty((cfg.footstep_count, 2))
        before = support_yaw
        side = float(first_side)
        for j, yaw in enumerate(yaws.tolist()):
            asked = first_command if j == 0 else command
            forward = asked.forward * cfg.step_duration
            turn = yaw - before
            heading = before + math.atan2(math.sin(turn), math.cos(turn)) / 2.0
            # The feet cannot come closer than y_sep: a sideways command is carried by the
            # leading foot's steps alone (2 T_step v_y each), the trailing foot closes to y_sep.
            lateral = (2.0 * asked.lateral * cfg.step_duration
                       if side * asked.lateral > 0.0 else 0.0)
            c, s = math.cos(heading), math.sin(heading)
            # Feet sit y_sep / 2 each side of the path: the stepping foot's side sets the
            # offset.
            offset = side * half_separation
            wanted[j, 0] = (c * forward - s * lateral
                            + offset * (-math.sin(yaw) - math.sin(before)))
            wanted[j, 1] = (s * forward + c * lateral
                            + offset * (math.cos(yaw) + math.cos(before)))
            before = yaw
            side = -side
        return wanted

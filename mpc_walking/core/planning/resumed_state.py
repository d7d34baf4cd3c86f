"""
The planner state that continues a trajectory the legs are following.

A planner that starts while the legs walk on another planner's last plan (it was
restarted), and whose plans the legs therefore refuse, plans from what the legs do: the CoM
where that trajectory has it, the feet on the ground it has, and the step in progress at
its phase, so that the legs take its next plan as the continuation of the one they track.
Where the planner's gait cannot represent the trajectory at that instant (a foot in the air
longer than the planner's swing, a touchdown off the sample grid), there is no such state
and the caller waits for a better instant. (The legs' own closing step is representable in
its double-support phases, but leg_ik does not hand it over: docs/faults.md.)
"""

from __future__ import annotations

from dataclasses import replace
import math

from mpc_walking.core.geometry import mean_yaw, wrap_angle
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.planner_state import frozen_array, PlannerState, standing_state
from mpc_walking.core.trajectory import WalkTrajectory
from mpc_walking.core.walk_types import Footstep, GaitMode, Side, VelocityCommand
import numpy as np

GRID_TOLERANCE = 1e-3
"""A touchdown this close to a sample instant is on the planner's grid [s]."""


def resumed_state(trajectory: WalkTrajectory, at: float, config: MpcConfig,
                  history_length: int, command: VelocityCommand | None = None,
                  steps_taken: int = 0) -> PlannerState | None:
    """
    Return the planner's state at ``at`` on the trajectory, or None where it has none.

    :param trajectory: the trajectory the legs follow (a plan).
    :param at: the sample instant to plan from, within the trajectory [s].
    :param config: the planner's configuration (its step timing).
    :param history_length: how many past CoM positions the mean-velocity window keeps.
    :param command: the command the current step is planned for, robot frame.
    :param steps_taken: the steps counted so far.
    :return: the state: starting (in a weight shift) or walking (the step in progress at
        its sample), or, both feet down without a step of the planner's timing under way
        (none ahead, more than a step away, off the sample grid), standing with the CoM as
        the trajectory moves it; None outside the trajectory, or with a foot in the air
        that the planner could not have there (off its grid, or lifted off before its swing
        would).
    """
    period = config.sample_period
    if not trajectory.start - GRID_TOLERANCE <= at <= trajectory.end:
        return None
    position, velocity, acceleration = trajectory.com(at)
    com = frozen_array(np.array([position[:2], velocity[:2], acceleration[:2]]))
    # The window of the mean velocity: where the trajectory had the CoM (held before it).
    history = tuple(frozen_array(trajectory.com(at - k * period)[0][:2])
                    for k in range(history_length, 0, -1))
    left, right = trajectory.feet_on_ground(at)
    feet = {Side.LEFT: left, Side.RIGHT: right}
    step = trajectory.next_step(at)
    in_air = trajectory.swing_at(at)
    mode = trajectory.mode(at)
    remaining = 0
    if step is not None:
        end = (trajectory.weight_shift_end if mode is GaitMode.STARTING
               and trajectory.weight_shift_end is not None else step.touchdown)
        remaining = round((end - at) / period)
        if abs(end - at - remaining * period) > GRID_TOLERANCE:
            remaining = 0   # off the grid
    if step is None or not 1 <= remaining <= config.samples_per_step:
        if in_air is not None:
            return None
        # Both feet down, no step of the planner's timing under way: it plans from
        # standing there (the CoM as the trajectory moves it).
        return replace(standing_state(left, right, at, history_length, steps_taken),
                       com=com, history=history)
    if in_air is not None and step.touchdown - config.swing_duration > at + GRID_TOLERANCE:
        return None   # in the air before the planner's swing would lift it off
    command = command or VelocityCommand()
    into_step = config.samples_per_step - remaining
    share = into_step / config.samples_per_step
    if mode is GaitMode.STARTING:
        # As the planner starts: the foot that swings first "supports", the other is pinned.
        support, swing = feet[step.side], feet[step.side.other]
        lift_off = swing
        # The heading integrates the command from the standing one.
        heading = mean_yaw(left.yaw, right.yaw) + command.yaw_rate * into_step * period
    else:
        support, lift_off = feet[step.side.other], feet[step.side]
        # The heading turns evenly over the step to the yaw of the footstep it ends on.
        heading = support.yaw + share * wrap_angle(step.target.yaw - support.yaw)
        # The planner's swing foot moves evenly from its lift-off towards the footstep.
        swing = Footstep(lift_off.x + share * (step.target.x - lift_off.x),
                         lift_off.y + share * (step.target.y - lift_off.y),
                         lift_off.yaw + share * wrap_angle(step.target.yaw - lift_off.yaw),
                         step.side)
    return PlannerState(
        com=com, time=at, mode=mode, samples_into_step=into_step, idle_samples=0,
        support=support, swing=swing, lift_off=lift_off, left=left, right=right,
        heading=heading, history=history, previous=None,
        steps_taken=steps_taken,
        lift_off_after=step.lift_off if mode is GaitMode.WALKING else -math.inf,
        recovery_step=False, step_command=command)

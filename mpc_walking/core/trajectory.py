"""
The walk trajectory: what the planner hands to the legs, queryable at any time.

One cycle of the planner yields one :class:`WalkTrajectory` (after placo's walk pattern
generator trajectory): the CoM, exact between the MPC samples (the jerk is constant over
each), the ZMP, and the contact schedule (every step with its swinging side, lift-off and
touchdown times and poses). It is the only thing the ROS messages serialise, so what leg_ik
samples is what the planner planned, with no timing of its own to disagree.

Times are absolute [s] on the planner's clock; positions in the world frame [m].
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from mpc_walking.core.geometry import double_support_rectangle, SupportRectangle
from mpc_walking.core.walk_types import Footstep, GaitMode, Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

_TIME_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Step:
    """
    One swing of one foot.

    :param side: the foot in the air.
    :param lift_off: when it leaves the ground [s].
    :param touchdown: when it lands [s].
    :param start: where it lifts off from.
    :param target: where it lands.
    """

    side: Side
    lift_off: float
    touchdown: float
    start: Footstep
    target: Footstep

    @property
    def duration(self) -> float:
        """Return the time in the air [s]."""
        return self.touchdown - self.lift_off

    def in_air(self, t: float) -> bool:
        """
        Return True while the foot is off the ground.

        :param t: time [s].
        :return: ``lift_off < t < touchdown``.
        """
        return self.lift_off < t < self.touchdown


@dataclass(frozen=True)
class WalkTrajectory:
    """
    CoM, ZMP and footsteps from ``start`` on.

    :param start: time of sample 0 [s].
    :param sample_times: sample times from ``start``, (M,), increasing from 0 [s].
    :param com_position: CoM ``[x, y, z]`` at the samples, (M, 3) [m].
    :param com_velocity: (M, 3) [m/s].
    :param com_acceleration: (M, 3) [m/s^2]; the jerk is constant between samples.
    :param zmp: the planned ZMP ``[x, y]`` at the samples, (M, 2) [m].
    :param zmp_lag: h / g: the ZMP is ``CoM - zmp_lag * acceleration`` [s^2].
    :param feet: (left, right) on the ground at the first event: now when standing, else
        just before the first step lifts off (which may be in the past).
    :param steps: every planned step in time order, sides alternating.
    :param weight_shift_end: when starting to walk, the time the ZMP leaves both feet's
        hull for the first support foot [s]; None otherwise.
    """

    start: float
    sample_times: FloatArray
    com_position: FloatArray
    com_velocity: FloatArray
    com_acceleration: FloatArray
    zmp: FloatArray
    zmp_lag: float
    feet: tuple[Footstep, Footstep]
    steps: tuple[Step, ...]
    weight_shift_end: float | None = None

    # The CoM and the ZMP.
    def com(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """
        Return the CoM position, velocity and acceleration at t (held after the end).

        :param t: time [s].
        :return: three ``[x, y, z]`` arrays [m, m/s, m/s^2].
        """
        times = self.sample_times
        rel = t - self.start
        last = len(times) - 1
        k = int(np.searchsorted(times, rel, side='right')) - 1
        k = min(max(k, 0), last - 1)
        period = float(times[k + 1] - times[k])
        tau = min(max(rel - float(times[k]), 0.0), period)
        # Plain floats: cheaper than a dozen numpy operations on 3-vectors at servo rate.
        p, v, a, a_next = (self.com_position[k].tolist(), self.com_velocity[k].tolist(),
                           self.com_acceleration[k].tolist(),
                           self.com_acceleration[k + 1].tolist())
        position, velocity, acceleration = [], [], []
        for i in range(3):
            jerk = (a_next[i] - a[i]) / period
            position.append(p[i] + tau * (v[i] + tau * (a[i] / 2.0 + tau * jerk / 6.0)))
            velocity.append(v[i] + tau * (a[i] + tau * jerk / 2.0))
            acceleration.append(a[i] + tau * jerk)
        return np.array(position), np.array(velocity), np.array(acceleration)

    def zmp_at(self, t: float) -> FloatArray:
        """
        Return the planned ZMP at t (the LIPM's, exact between samples) [m].

        :param t: time [s].
        :return: ``[x, y]``.
        """
        p, _, a = self.com(t)
        return p[:2] - self.zmp_lag * a[:2]

    def shifted(self, dt: float) -> WalkTrajectory:
        """
        Return the same trajectory ``dt`` later (onto another timeline).

        :param dt: time shift [s].
        :return: the shifted trajectory (this one when ``dt`` is 0).
        """
        if dt == 0.0:
            return self
        steps = tuple(replace(s, lift_off=s.lift_off + dt, touchdown=s.touchdown + dt)
                      for s in self.steps)
        shift_end = None if self.weight_shift_end is None else self.weight_shift_end + dt
        return replace(self, start=self.start + dt, steps=steps, weight_shift_end=shift_end)

    @property
    def end(self) -> float:
        """Return the time of the last sample [s]."""
        return self.start + float(self.sample_times[-1])

    # The contact schedule.
    def mode(self, t: float) -> GaitMode:
        """
        Return what the robot does at t.

        :param t: time [s].
        :return: standing (no step planned), starting (weight shift) or walking.
        """
        if not self.steps:
            return GaitMode.STANDING
        if self.weight_shift_end is not None and t < self.weight_shift_end - _TIME_TOLERANCE:
            return GaitMode.STARTING
        return GaitMode.WALKING

    def swing_at(self, t: float) -> Step | None:
        """
        Return the step in the air at t, or None when both feet are down.

        :param t: time [s].
        :return: the step.
        """
        for step in self.steps:
            if step.in_air(t):
                return step
        return None

    def next_step(self, t: float) -> Step | None:
        """
        Return the first step that has not landed by t (in the air or still to come).

        :param t: time [s].
        :return: the step, or None when none is left.
        """
        for step in self.steps:
            if step.touchdown > t:
                return step
        return None

    def feet_on_ground(self, t: float) -> tuple[Footstep, Footstep]:
        """
        Return the (left, right) ground poses at t; a foot in the air is where it lifted off.

        :param t: time [s].
        :return: the two poses.
        """
        feet = {Side.LEFT: self.feet[0], Side.RIGHT: self.feet[1]}
        for step in self.steps:
            if step.touchdown > t + _TIME_TOLERANCE:
                break
            feet[step.side] = step.target
        return feet[Side.LEFT], feet[Side.RIGHT]

    def support_side(self, t: float) -> Side | None:
        """
        Return the foot the ZMP is planned on at t; None when it is both feet's hull.

        As in the MPC, a foot carries the ZMP from its touchdown on (and the first support
        foot from the end of the weight shift); before the first touchdown it is the foot
        that does not swing first.

        :param t: time [s].
        :return: the side, or None while standing or shifting the weight.
        """
        if self.mode(t) is not GaitMode.WALKING:
            return None
        side = self.steps[0].side.other
        for step in self.steps:
            if step.touchdown > t + _TIME_TOLERANCE:
                break
            side = step.side
        return side

    def support_polygon(self, t: float, foot_length: float,
                        foot_width: float) -> SupportRectangle:
        """
        Return the rectangle the planned ZMP stays in at t.

        :param t: time [s].
        :param foot_length: l [m].
        :param foot_width: w [m].
        :return: the support foot's rectangle, or both feet's hull.
        """
        left, right = self.feet_on_ground(t)
        side = self.support_side(t)
        if side is None:
            # As the planner: aligned with the foot that swings first (left when standing).
            support, other = ((right, left) if self.steps and self.steps[0].side is Side.RIGHT
                              else (left, right))
            return double_support_rectangle(support, other, foot_length, foot_width)
        foot = left if side is Side.LEFT else right
        return SupportRectangle.of_foot(foot, foot_length, foot_width)

    @property
    def step_duration(self) -> float | None:
        """Return the time between touchdowns, None with fewer than two steps [s]."""
        if len(self.steps) < 2:
            return None
        return self.steps[1].touchdown - self.steps[0].touchdown

    @property
    def swing_duration(self) -> float | None:
        """Return the time a foot spends in the air per step, None when standing [s]."""
        return self.steps[0].duration if self.steps else None

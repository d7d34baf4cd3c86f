"""
What a walking trial measured, from its log and the simulator's ground truth.

Per segment of the schedule: the settled velocity in the robot's own frame (from the true
CoM displacement over the segment's last part, rotated by the mean true heading) against the
command. Over the run: heading drift during straight walking (deg per 10 s), the largest
torso tilt after the start-up, the largest foot slip during a stance, the share of joint
targets the limiter clipped, the estimator's error against the ground truth, and whether
each stop ended standing still.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mpc_walking.sim.schedule import Schedule
from mpc_walking.sim.walking_loop import WalkLog
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
SETTLE_TIME = 2.0
"""A segment's first seconds are the transition; its velocity is measured after [s]."""
STARTUP_TIME = 2.5
"""Tilt and clipping are counted after the start-up ramp [s]."""
STANCE_FORCE = 5.0
"""A foot with more vertical force than this is in stance [N]."""
STILL_SPEED = 0.01
"""At the end of a stop the CoM moves slower than this: standing still [m/s]."""


@dataclass(frozen=True)
class SegmentResult:
    """
    One segment's settled motion.

    :param name: the segment.
    :param command: (forward, lateral, yaw rate) commanded [m/s, m/s, rad/s].
    :param measured: the same, measured [m/s, m/s, rad/s].
    :param still: for a stop, whether it ended standing still; None for motion.
    """

    name: str
    command: tuple[float, float, float]
    measured: tuple[float, float, float]
    still: bool | None

    def error(self, index: int, floor: float) -> float:
        """
        Return the relative error of one component, against ``max(|command|, floor)``.

        :param index: 0 forward, 1 lateral, 2 yaw rate.
        :param floor: the smallest denominator [m/s or rad/s].
        :return: |measured - command| / max(|command|, floor) [-].
        """
        reference = max(abs(self.command[index]), floor)
        return abs(self.measured[index] - self.command[index]) / reference


@dataclass(frozen=True)
class TrialResult:
    """
    A whole run's figures.

    :param fell_at: time of the fall [s], or None.
    :param segments: the settled segments.
    :param heading_drift: worst heading change while walking straight [deg per 10 s].
    :param max_tilt: the largest torso roll or pitch after the start-up [deg].
    :param max_slip: the largest horizontal sole displacement during one stance [m].
    :param clipped_share: share of joint targets changed by the limiter [-] (NaN when the
        run did not log the limiter: through ROS).
    :param estimate_error: RMS of the estimator's CoM position error (x, y) [m].
    :param estimate_velocity_error: RMS of its CoM velocity error (x, y) [m/s].
    :param contact_agreement: share of single-support estimates on the loaded foot [-].
    :param non_finite_commands: joint commands with a NaN (never sent).
    :param out_of_limit_commands: joint commands outside the limits (never sent).
    """

    fell_at: float | None
    segments: tuple[SegmentResult, ...]
    heading_drift: float
    max_tilt: float
    max_slip: float
    clipped_share: float
    estimate_error: FloatArray
    estimate_velocity_error: FloatArray
    contact_agreement: float
    non_finite_commands: int
    out_of_limit_commands: int

    def worst_velocity_error(self, linear_floor: float = 0.05, yaw_floor: float = 0.2
                             ) -> float:
        """
        Return the worst relative velocity error over the moving segments.

        Components commanded zero are compared with ``linear_floor`` / ``yaw_floor`` so
        that a drift counts against a sensible scale.

        :param linear_floor: [m/s].
        :param yaw_floor: [rad/s].
        :return: the worst error [-].
        """
        return worst_velocity_error(self.segments, linear_floor, yaw_floor)

    @property
    def stops_end_still(self) -> bool:
        """Return True when every stop ended standing still."""
        return all(s.still for s in self.segments if s.still is not None)


def evaluate(log: WalkLog, schedule: Schedule) -> TrialResult:
    """
    Return the trial's figures.

    :param log: the run's log.
    :param schedule: the commands it ran.
    :return: the figures.
    """
    t = np.asarray(log.time)
    com = np.asarray(log.true_com)
    rpy = np.asarray(log.base_rpy)
    segments, drift = settled_segments(t, com[:, :2], rpy[:, 2], schedule, log.fell_at)
    after = t >= STARTUP_TIME
    tilt = float(np.degrees(np.abs(rpy[after, :2]).max())) if after.any() else 0.0
    # NaN when the run had no estimates (a ROS run: the estimator is inside the node).
    estimate = (np.asarray(log.estimate_error)[:, :2] if log.estimate_error
                else np.full((1, 2), np.nan))
    velocity = (np.asarray(log.estimate_velocity_error)[:, :2] if log.estimate_velocity_error
                else np.full((1, 2), np.nan))
    return TrialResult(
        fell_at=log.fell_at, segments=tuple(segments), heading_drift=drift, max_tilt=tilt,
        max_slip=max_slip(log), clipped_share=_clipped(log, after),
        estimate_error=np.sqrt(np.mean(estimate ** 2, axis=0)),
        estimate_velocity_error=np.sqrt(np.mean(velocity ** 2, axis=0)),
        contact_agreement=float(np.mean(log.contact_agrees)) if log.contact_agrees else 1.0,
        non_finite_commands=log.non_finite_commands,
        out_of_limit_commands=log.out_of_limit_commands)


def worst_velocity_error(segments: tuple[SegmentResult, ...] | list[SegmentResult],
                         linear_floor: float = 0.05, yaw_floor: float = 0.2) -> float:
    """
    Return the worst relative velocity error over the moving segments.

    :param segments: the settled segments.
    :param linear_floor: the smallest linear denominator [m/s].
    :param yaw_floor: the smallest yaw-rate denominator [rad/s].
    :return: the worst error [-].
    """
    errors = [s.error(i, linear_floor if i < 2 else yaw_floor)
              for s in segments if s.still is None for i in range(3)]
    return max(errors, default=0.0)


def settled_segments(t: FloatArray, p_world_xy: FloatArray, yaw: FloatArray,
                     schedule: Schedule, fell_at: float | None = None
                     ) -> tuple[list[SegmentResult], float]:
    """
    Return each segment's settled motion and the heading drift walking straight.

    :param t: sample times [s].
    :param p_world_xy: the robot's horizontal position at them (its CoM, or its torso
        through ROS: over a settled segment's seconds the two move alike), (n, 2) [m].
    :param yaw: its heading [rad].
    :param schedule: the commands.
    :param fell_at: time of a fall [s] (the segments after it are not counted), or None.
    :return: the segments, and the worst heading change walking straight [deg per 10 s].
    """
    yaw = np.unwrap(yaw)
    segments = []
    drift = 0.0
    for index, segment in enumerate(schedule.segments):
        start, end = segment.start + SETTLE_TIME, schedule.end_of(index)
        if fell_at is not None and end > fell_at:
            break
        mask = np.flatnonzero((t >= start) & (t <= end))
        if mask.size < 10:
            continue
        first, last = mask[0], mask[-1]
        span = t[last] - t[first]
        turn = yaw[last] - yaw[first]
        heading = yaw[first] + turn / 2.0
        c, s = math.cos(heading), math.sin(heading)
        dx, dy = p_world_xy[last] - p_world_xy[first]
        measured = ((c * dx + s * dy) / span, (-s * dx + c * dy) / span, turn / span)
        command = (segment.command.forward, segment.command.lateral, segment.command.yaw_rate)
        still = None
        if segment.command.is_zero:
            tail = np.flatnonzero((t >= end - 0.5) & (t <= end))
            speed = np.linalg.norm(np.diff(p_world_xy[tail], axis=0), axis=1) / np.diff(t[tail])
            still = bool(speed.size and speed.max() < STILL_SPEED)
        elif segment.command.yaw_rate == 0.0:
            drift = max(drift, abs(math.degrees(turn)) / span * 10.0)
        segments.append(SegmentResult(segment.name, command, measured, still))
    return segments, drift


def _clipped(log: WalkLog, after: NDArray[np.bool_]) -> float:
    """Return the share of clipped targets after the start-up, NaN when not logged."""
    if len(log.limited) != len(log.time) or not after.any():
        return math.nan
    return float(np.mean(np.asarray(log.limited)[after]))


def max_slip(log: WalkLog) -> float:
    """Return the largest horizontal travel of a sole within one stance [m]."""
    soles = np.asarray(log.soles)
    forces = np.asarray(log.contact_force)
    worst = 0.0
    for foot in (0, 1):
        loaded = forces[:, foot] > STANCE_FORCE
        start = None
        for k, on in enumerate(loaded):
            if on and start is None:
                start = k
            elif not on and start is not None:
                travel = np.linalg.norm(soles[start:k, foot, :2] - soles[start, foot, :2], axis=1)
                worst = max(worst, float(travel.max()))
                start = None
    return worst

"""
Velocity command schedules: what the trials and the demo ask the robot to do.

A schedule is a list of segments, each a constant command from its start time; the 60 s
omnidirectional schedule of the demo goes forward, backward, sideways both ways, turns
both ways, diagonally, turns while walking, stops and starts again.
"""

from __future__ import annotations

from dataclasses import dataclass

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.walk_types import VelocityCommand


@dataclass(frozen=True)
class Segment:
    """
    One constant command.

    :param start: start time [s].
    :param command: the command, robot frame [m/s, m/s, rad/s].
    :param name: what the segment is.
    """

    start: float
    command: VelocityCommand
    name: str


@dataclass(frozen=True)
class Schedule:
    """
    Segments sorted by start time, and the run's duration.

    :param segments: the segments; the first starts at 0.
    :param duration: total time [s].
    """

    segments: tuple[Segment, ...]
    duration: float

    def __post_init__(self) -> None:
        starts = [s.start for s in self.segments]
        if not starts or starts[0] != 0.0 or starts != sorted(starts):
            raise ConfigError('segments', starts, 'sorted start times from 0')
        if self.duration <= starts[-1]:
            raise ConfigError('duration', self.duration, f'> the last start ({starts[-1]} s)')

    def index_at(self, t: float) -> int:
        """
        Return the index of the segment running at time t.

        :param t: time [s].
        :return: the index.
        """
        index = 0
        for i, segment in enumerate(self.segments):
            if segment.start <= t + 1e-9:
                index = i
        return index

    def command_at(self, t: float) -> VelocityCommand:
        """
        Return the command at time t.

        :param t: time [s].
        :return: the command.
        """
        return self.segments[self.index_at(t)].command

    def end_of(self, index: int) -> float:
        """
        Return when a segment ends.

        :param index: the segment.
        :return: [s].
        """
        return (self.segments[index + 1].start if index + 1 < len(self.segments)
                else self.duration)


def _segments(*rows: tuple[float, float, float, float, str]) -> tuple[Segment, ...]:
    return tuple(Segment(t, VelocityCommand(x, y, w), name) for t, x, y, w, name in rows)


OMNIDIRECTIONAL = Schedule(_segments(
    (0.0, 0.0, 0.0, 0.0, 'stand'),
    (2.0, 0.1, 0.0, 0.0, 'forward'),
    (10.0, 0.0, 0.0, 0.0, 'stop'),
    (13.0, -0.08, 0.0, 0.0, 'backward'),
    (19.0, 0.0, 0.05, 0.0, 'left'),
    (25.0, 0.0, -0.05, 0.0, 'right'),
    (31.0, 0.0, 0.0, 0.3, 'turn left'),
    (36.0, 0.0, 0.0, -0.3, 'turn right'),
    (41.0, 0.07, 0.04, 0.0, 'diagonal'),
    (47.0, 0.1, 0.0, 0.2, 'walking turn'),
    (53.0, 0.0, 0.0, 0.0, 'stop'),
    (56.0, 0.1, 0.0, 0.0, 'start again'),
), duration=60.0)
"""The demo's 60 s schedule in all directions."""


def constant(command: VelocityCommand, duration: float, settle: float = 3.0) -> Schedule:
    """
    Return a schedule: stand for ``settle``, then one command.

    :param command: the command.
    :param duration: total time [s].
    :param settle: standing time first [s].
    :return: the schedule.
    """
    return Schedule((Segment(0.0, VelocityCommand(0.0, 0.0, 0.0), 'stand'),
                     Segment(settle, command, 'walk')), duration)

"""
A node's own time: the clock it is given, made monotonic, and the one age check.

ROS time can jump back (a simulator reset, a bag replayed again, ``/clock`` from a restarted
source). Every stamp a node stores and every age it checks is in its :class:`Timeline`'s
time, which never runs backwards: a backward jump of the clock is absorbed in an offset, so
the time between two events stays what the robot lived through, every timeout still
expires, and stamps from other nodes (plans) are mapped with the same offset. Forward jumps
(a paused simulation resumed) are real elapsed time for the robot and are kept.
"""

from __future__ import annotations

import math


def is_fresh(stamp: float | None, now: float, timeout: float) -> bool:
    """
    Return True when ``stamp`` is at most ``timeout`` old, and not in the future.

    :param stamp: when the thing was received, or None if never [s].
    :param now: current time, same clock [s].
    :param timeout: largest age [s].
    :return: ``0 <= now - stamp <= timeout``.
    """
    return stamp is not None and 0.0 <= now - stamp <= timeout


class Timeline:
    """
    Map a clock that may jump back onto a time that never does.

    :param clock_step: the time credited across a backward jump (one tick of the fastest
        loop reading this timeline), so consecutive readings still differ [s].
    """

    def __init__(self, clock_step: float = 0.0) -> None:
        self.clock_step = clock_step
        self.offset = 0.0
        """Timeline time minus clock time [s]: the sum of the backward jumps."""
        self.jumps = 0
        """How many backward jumps were absorbed."""
        self._last: float | None = None

    def now(self, clock: float) -> float:
        """
        Return the timeline's time for a clock reading, absorbing a backward jump.

        :param clock: the clock's reading [s]; a non-finite one reads as the last time.
        :return: the monotonic time [s].
        """
        if not math.isfinite(clock):
            return 0.0 if self._last is None else self._last
        t = clock + self.offset
        if self._last is not None and t < self._last:
            self.offset += self._last + self.clock_step - t
            self.jumps += 1
            t = self._last + self.clock_step
        self._last = t
        return t

    def from_clock(self, stamp: float) -> float:
        """
        Return a stamp of the same clock (another node's message) on this timeline.

        :param stamp: a clock time [s].
        :return: the timeline time [s].
        """
        return stamp + self.offset

"""A node's time: its ROS clock through a :class:`~mpc_walking.core.timing.Timeline`."""

from __future__ import annotations

from mpc_walking.core.timing import Timeline
from rclpy.node import Node

_THROTTLE = 2.0


class NodeTime:
    """
    Read the node's clock as monotonic seconds, or None while it has not started.

    On sim time the ROS clock reads 0 until the first /clock message: nothing may be
    stamped, timed or commanded from it until then (a start-up ramp timed on a clock that
    then jumps would not run). A backward jump is absorbed (and logged once per jump).

    :param node: the node whose clock this is.
    :param clock_step: time credited across a backward jump (the node's fastest period) [s].
    """

    def __init__(self, node: Node, clock_step: float) -> None:
        self._node = node
        self.timeline = Timeline(clock_step)

    def now(self) -> float | None:
        """Return the node's time [s], or None before the clock started."""
        nanoseconds = self._node.get_clock().now().nanoseconds
        if nanoseconds == 0:
            self._node.get_logger().info('waiting for the clock (/clock on sim time)',
                                         throttle_duration_sec=_THROTTLE)
            return None
        jumps = self.timeline.jumps
        t = self.timeline.now(nanoseconds * 1e-9)
        if self.timeline.jumps != jumps:
            self._node.get_logger().warning(
                f'the clock jumped back (now {nanoseconds * 1e-9:.3f} s): timeouts keep '
                'counting the time lived through, plans are mapped onto the same timeline')
        return t

    def from_stamp(self, seconds: float) -> float:
        """
        Return a ROS-time stamp (a message's) on the node's timeline.

        :param seconds: the stamp [s].
        :return: the node time [s].
        """
        return self.timeline.from_clock(seconds)

"""
Throttled warnings checked before rclpy is called.

rclpy's ``throttle_duration_sec`` is decided inside the logging call, after it has looked up
the caller's frame and file (about 1.4 ms here): a warning repeated every cycle, even when
throttled, cost more than the MPC. Here the throttle is one dictionary look-up.
"""

from __future__ import annotations

import math
import time

from rclpy.impl.rcutils_logger import RcutilsLogger


class ThrottledLog:
    """
    Warnings and errors at most once per ``period`` for each key.

    :param logger: the node's logger.
    :param period: the shortest time between two messages of one key (wall time) [s].
    """

    def __init__(self, logger: RcutilsLogger, period: float) -> None:
        self._logger = logger
        self.period = period
        self._last: dict[str, float] = {}

    def _due(self, key: str) -> bool:
        now = time.monotonic()
        if now - self._last.get(key, -math.inf) < self.period:
            return False
        self._last[key] = now
        return True

    def warning(self, key: str, text: str) -> None:
        """
        Log a warning unless one of this key was logged within the period.

        :param key: what the warning is about (one throttle per key).
        :param text: the message.
        """
        if self._due(key):
            self._logger.warning(text)

    def error(self, key: str, text: str) -> None:
        """
        Log an error unless one of this key was logged within the period.

        :param key: what the error is about (one throttle per key).
        :param text: the message.
        """
        if self._due(key):
            self._logger.error(text)

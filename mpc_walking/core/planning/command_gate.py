"""
Whether velocity commands reach the planner: walking enabled, or stopped on request.

Disabled, every command is read as zero (the robot walks to its next safe stop and
stands) until walking is enabled again. A stop request does the same until a command
different from the one being followed arrives (a teleop repeating its last message does
not restart the robot), or walking is enabled again.
"""

from __future__ import annotations

from mpc_walking.core.walk_types import VelocityCommand

ZERO = VelocityCommand()


class CommandGate:
    """Gate the commands on enable / disable and stop requests."""

    def __init__(self) -> None:
        self.enabled = True
        self._stopped_at: VelocityCommand | None = None
        self._last = ZERO

    @property
    def stopped(self) -> bool:
        """Return True while a stop request holds."""
        return self._stopped_at is not None

    @property
    def passes(self) -> bool:
        """Return True when commands reach the planner."""
        return self.enabled and not self.stopped

    def enable(self, enabled: bool) -> None:
        """
        Enable or disable walking (either clears a stop request).

        :param enabled: True to walk on commands.
        """
        self.enabled = enabled
        self._stopped_at = None

    def stop(self) -> None:
        """Stop at the next safe point and stand until a new command."""
        self._stopped_at = self._last

    def gate(self, command: VelocityCommand) -> VelocityCommand:
        """
        Return what of a received command reaches the planner.

        :param command: the command as received (finite).
        :return: it, or zero.
        """
        self._last = command
        if self._stopped_at is not None and command != self._stopped_at:
            self._stopped_at = None
        return command if self.passes else ZERO

"""
Turn raw velocity commands into safe MPC references.

Commands are validated (non-finite ones are rejected, the last valid command is kept),
clamped to the velocity limits, zeroed inside a dead band and after a timeout, and the
reference handed to the MPC changes no faster than the acceleration limits.
"""

from __future__ import annotations

from dataclasses import dataclass
import enum

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.timing import is_fresh
from mpc_walking.core.validation import require_non_negative, require_positive
from mpc_walking.core.walk_types import VelocityCommand


@dataclass(frozen=True)
class CommandLimits:
    """
    Limits on the walking command, robot frame.

    The defaults are what the shipped gait was verified to follow on the simulated robot
    and on robots drawn around it (docs/physics.md, docs/robustness.md), not what the MPC
    could plan: the swing's joint speeds grow with the speed (the hip pitch and knee targets
    peak at 2.9 rad/s walking 0.1 m/s forward, at the 5 rad/s limit at 0.2 m/s; the hip and
    ankle roll at 2.3 rad/s sideways at 0.05 m/s, 3.5 at 0.1), and a servo whose torque
    limit its own damping uses up at a lower speed lets the swing foot land late and short.

    :param max_forward: largest forward and backward speed [m/s].
    :param max_lateral: largest sideways speed [m/s].
    :param max_yaw_rate: largest turn rate [rad/s].
    :param max_linear_acceleration: largest change of the linear reference [m/s^2].
    :param max_yaw_acceleration: largest change of the yaw-rate reference [rad/s^2].
    :param dead_band_linear: linear components smaller than this are zero [m/s].
    :param dead_band_yaw: yaw rates smaller than this are zero [rad/s].
    :param timeout: a command older than this is replaced by zero [s].
    """

    max_forward: float = 0.1
    max_lateral: float = 0.05
    max_yaw_rate: float = 0.4
    max_linear_acceleration: float = 0.5
    max_yaw_acceleration: float = 1.0
    dead_band_linear: float = 0.005
    dead_band_yaw: float = 0.01
    timeout: float = 0.5

    def __post_init__(self) -> None:
        for name in ('max_forward', 'max_lateral', 'max_yaw_rate', 'max_linear_acceleration',
                     'max_yaw_acceleration', 'timeout'):
            require_positive(name, getattr(self, name))
        require_non_negative('dead_band_linear', self.dead_band_linear)
        require_non_negative('dead_band_yaw', self.dead_band_yaw)
        if self.dead_band_linear >= min(self.max_forward, self.max_lateral):
            raise ConfigError('dead_band_linear', self.dead_band_linear,
                              '< max_forward and max_lateral')
        if self.dead_band_yaw >= self.max_yaw_rate:
            raise ConfigError('dead_band_yaw', self.dead_band_yaw, '< max_yaw_rate')


class CommandStatus(enum.Enum):
    """What happened to a received command."""

    ACCEPTED = 'accepted'
    CLAMPED = 'clamped'
    REJECTED_NOT_FINITE = 'rejected_not_finite'


def _clamp(value: float, bound: float) -> float:
    return max(-bound, min(bound, value))


def _toward(current: float, target: float, max_change: float) -> float:
    return current + _clamp(target - current, max_change)


class CommandFilter:
    """
    Hold the latest valid command and produce the rate-limited MPC reference.

    :param limits: the command limits.
    """

    def __init__(self, limits: CommandLimits) -> None:
        self.limits = limits
        self._target = VelocityCommand()
        self._received_at: float | None = None
        self._output = VelocityCommand()
        self.requested = VelocityCommand()
        """The last finite command as received, before clamping [m/s, rad/s]."""

    @property
    def achievable(self) -> VelocityCommand:
        """Return the current target: the last command clamped, or zero when stale."""
        return self._target

    @property
    def output(self) -> VelocityCommand:
        """Return the reference produced by the last :meth:`update`."""
        return self._output

    def receive(self, command: VelocityCommand, now: float) -> CommandStatus:
        """
        Store a new command.

        :param command: the raw command, robot frame.
        :param now: receive time [s].
        :return: whether it was accepted, clamped or rejected (the previous one is kept).
        """
        if not command.is_finite:
            return CommandStatus.REJECTED_NOT_FINITE
        lim = self.limits
        clamped = VelocityCommand(_clamp(command.forward, lim.max_forward),
                                  _clamp(command.lateral, lim.max_lateral),
                                  _clamp(command.yaw_rate, lim.max_yaw_rate))
        self.requested = command
        self._target = clamped
        self._received_at = now
        return CommandStatus.ACCEPTED if clamped == command else CommandStatus.CLAMPED

    def is_stale(self, now: float) -> bool:
        """
        Return True when no command arrived within the timeout.

        A command from the future (the clock went back: a simulator reset, a bag replayed
        again) is stale too, so a backward jump cannot keep an old command alive.

        :param now: current time [s].
        :return: True when the target is treated as zero.
        """
        return not is_fresh(self._received_at, now, self.limits.timeout)

    def update(self, now: float, dt: float) -> VelocityCommand:
        """
        Advance the reference by one MPC sample towards the (possibly zeroed) target.

        :param now: current time [s].
        :param dt: time since the previous update [s].
        :return: the new reference.
        """
        lim = self.limits
        target = VelocityCommand() if self.is_stale(now) else self._target
        forward = 0.0 if abs(target.forward) < lim.dead_band_linear else target.forward
        lateral = 0.0 if abs(target.lateral) < lim.dead_band_linear else target.lateral
        yaw_rate = 0.0 if abs(target.yaw_rate) < lim.dead_band_yaw else target.yaw_rate
        step = max(dt, 0.0)
        out = self._output
        self._output = VelocityCommand(
            _toward(out.forward, forward, lim.max_linear_acceleration * step),
            _toward(out.lateral, lateral, lim.max_linear_acceleration * step),
            _toward(out.yaw_rate, yaw_rate, lim.max_yaw_acceleration * step))
        return self._output

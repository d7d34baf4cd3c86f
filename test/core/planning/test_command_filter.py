"""Command validation, clamping, dead band, timeout and acceleration limits."""

import math

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.planning.command_filter import CommandFilter, CommandLimits, CommandStatus
from mpc_walking.core.walk_types import VelocityCommand
import pytest


def test_non_finite_commands_are_rejected_and_the_last_valid_one_kept():
    f = CommandFilter(CommandLimits())
    assert f.receive(VelocityCommand(0.1, 0.0, 0.0), 0.0) is CommandStatus.ACCEPTED
    for bad in (VelocityCommand(math.nan, 0.0, 0.0), VelocityCommand(0.0, math.inf, 0.0),
                VelocityCommand(0.0, 0.0, -math.inf)):
        assert f.receive(bad, 0.05) is CommandStatus.REJECTED_NOT_FINITE
    out = [f.update(0.1 * k, 0.1) for k in range(1, 4)]
    assert out[-1] == VelocityCommand(0.1, 0.0, 0.0)


def test_excessive_commands_are_clamped():
    limits = CommandLimits()
    f = CommandFilter(limits)
    assert f.receive(VelocityCommand(5.0, -5.0, 50.0), 0.0) is CommandStatus.CLAMPED
    for k in range(1, 30):
        out = f.update(0.1 * k, 0.1)
        f.receive(VelocityCommand(5.0, -5.0, 50.0), 0.1 * k)
    assert out == VelocityCommand(limits.max_forward, -limits.max_lateral, limits.max_yaw_rate)


def test_reference_changes_within_acceleration_limits():
    limits = CommandLimits(max_forward=0.3, max_lateral=0.2, max_yaw_rate=0.6,
                           max_linear_acceleration=0.5, max_yaw_acceleration=1.0)
    f = CommandFilter(limits)
    f.receive(VelocityCommand(0.3, -0.2, 0.6), 0.0)
    previous = VelocityCommand()
    for k in range(1, 10):
        f.receive(VelocityCommand(0.3, -0.2, 0.6), 0.1 * k)
        out = f.update(0.1 * k, 0.1)
        assert abs(out.forward - previous.forward) <= 0.05 + 1e-12
        assert abs(out.lateral - previous.lateral) <= 0.05 + 1e-12
        assert abs(out.yaw_rate - previous.yaw_rate) <= 0.1 + 1e-12
        previous = out
    assert previous == VelocityCommand(0.3, -0.2, 0.6)


def test_stale_command_decays_to_zero():
    f = CommandFilter(CommandLimits(timeout=0.5))
    f.receive(VelocityCommand(0.1, 0.0, 0.0), 0.0)
    assert not f.is_stale(0.4)
    assert f.is_stale(0.6)
    outputs = [f.update(0.1 * k, 0.1) for k in range(1, 20)]
    assert outputs[3].forward == pytest.approx(0.1)
    assert outputs[-1] == VelocityCommand()


def test_dead_band_zeroes_tiny_commands():
    f = CommandFilter(CommandLimits(dead_band_linear=0.01, dead_band_yaw=0.02))
    f.receive(VelocityCommand(0.005, -0.009, 0.019), 0.0)
    assert f.update(0.1, 0.1) == VelocityCommand()


def test_bad_limits_raise():
    with pytest.raises(ConfigError, match='max_forward'):
        CommandLimits(max_forward=-1.0)
    with pytest.raises(ConfigError, match='timeout'):
        CommandLimits(timeout=math.nan)
    with pytest.raises(ConfigError, match='dead_band_linear'):
        CommandLimits(dead_band_linear=1.0)


def test_a_backward_clock_jump_does_not_keep_an_old_command_alive():
    f = CommandFilter(CommandLimits())
    f.receive(VelocityCommand(0.1, 0.0, 0.0), 100.0)
    assert not f.is_stale(100.2)
    assert f.is_stale(0.5)         # the clock went back 100 s
    for k in range(20):
        out = f.update(0.5 + 0.1 * k, 0.1)
    assert out == VelocityCommand(0.0, 0.0, 0.0)

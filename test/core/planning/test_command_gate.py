"""Enable, disable and stop requests in front of the planner."""

from mpc_walking.core.planning.command_gate import CommandGate
from mpc_walking.core.walk_types import VelocityCommand

WALK, OTHER, ZERO = VelocityCommand(0.1), VelocityCommand(0.05), VelocityCommand()


def test_disabled_every_command_is_zero_until_enabled():
    gate = CommandGate()
    assert gate.gate(WALK) == WALK
    gate.enable(False)
    assert gate.gate(WALK) == ZERO and gate.gate(OTHER) == ZERO
    gate.enable(True)
    assert gate.gate(WALK) == WALK


def test_a_stop_holds_until_a_different_command():
    gate = CommandGate()
    gate.gate(WALK)
    gate.stop()
    assert gate.stopped
    # A teleop repeating its message does not restart the robot; a new command does.
    assert gate.gate(WALK) == ZERO and gate.gate(WALK) == ZERO
    assert gate.gate(OTHER) == OTHER and not gate.stopped


def test_enabling_clears_a_stop_and_a_disabled_gate_ignores_new_commands():
    gate = CommandGate()
    gate.gate(WALK)
    gate.stop()
    gate.enable(True)
    assert gate.gate(WALK) == WALK
    gate.enable(False)
    assert gate.gate(OTHER) == ZERO

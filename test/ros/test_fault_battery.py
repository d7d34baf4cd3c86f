"""The fault battery (`python -m mpc_walking.tools.fault_battery`): every case passes."""

from mpc_walking.tools.fault_battery import CASES, run_battery
import pytest


@pytest.mark.parametrize('name', [name for name, _, _ in CASES if 'bad-input' not in name])
def test_fault_case(name):
    # The bad-input bag is replayed by test_bags; the signal stress by test_signals.
    ((_, expected, outcome),) = run_battery(only=[name])
    assert outcome.passed, f'{name}: expected {expected}, observed {outcome.observed}'
    assert outcome.non_finite == 0 and outcome.out_of_limits == 0 and outcome.alive

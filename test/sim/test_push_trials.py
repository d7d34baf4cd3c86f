"""Push recovery on the simulated robot, a reduced set of the push trials."""

import argparse

from mpc_walking.sim.push_trials import (
    _parse_sim,
    BETWEEN_SAMPLES,
    DENSE_CASES,
    DENSE_IMPULSES,
    FREE,
    grid,
    push_run,
    push_time,
    PushCase,
)
import pytest


def test_a_sideways_push_in_single_support_is_detected_and_recovered():
    # 1.0 N s to the left in the middle of a single support (0.32 m/s: a 50 mm capture
    # point error), with and without re-planning between the samples.
    at = push_time('single support', FREE.setup)
    recovered, log = push_run(PushCase('left', 'single support', FREE), 1.0, at)
    also, between = push_run(PushCase('left', 'single support', BETWEEN_SAMPLES), 1.0, at)
    assert recovered and also
    assert log.pushes_detected > 0 and log.replans_between_samples == 0
    assert between.replans_between_samples > 0
    for run in (log, between):
        assert run.non_finite_commands == 0 and run.out_of_limit_commands == 0


def test_the_simulated_robot_variation_is_parsed_and_checked():
    sim = _parse_sim('servo_gain_scale=0.8,command_latency=0.01,seed=3')
    assert sim == {'servo_gain_scale': 0.8, 'command_latency': 0.01, 'seed': 3}
    for bad in ('servo_gain=0.8', 'friction=high', 'floor_tilt=1.0'):
        with pytest.raises(argparse.ArgumentTypeError):
            _parse_sim(bad)


def test_the_grid_counts_the_pushes_recovered_per_variant_and_case(capsys):
    grid(1, (FREE,), (('left', 'single support'),), (0.5, 3.0))
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == 'recovered pushes, impulses 0.5, 3.0 N s per case'
    # 0.5 N s is recovered (1.0 is, above), 3.0 N s, beyond any table entry, is not.
    assert lines[2].split()[-2:] == ['1/2', 'o.']
    assert len(DENSE_CASES) == 8 and all(p != 'standing' for _, p in DENSE_CASES)
    assert DENSE_IMPULSES[0] == 0.9 and DENSE_IMPULSES[-1] == 2.1

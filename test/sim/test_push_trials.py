"""Push recovery on the simulated robot, a reduced set of the push trials."""

from mpc_walking.sim.push_trials import BETWEEN_SAMPLES, FREE, push_run, push_time, PushCase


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

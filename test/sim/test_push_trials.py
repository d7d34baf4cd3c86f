"""Push recovery on the simulated robot, a reduced set of the push trials."""

from dataclasses import replace

from mpc_walking.sim.push_trials import Controller, FREE, push_run, push_time, PushCase


def test_a_sideways_push_in_single_support_needs_the_freed_footsteps():
    # 1.0 N s to the left in the middle of a single support: the recovery frees the
    # footsteps; without it (the footsteps held to the command by the footstep weight) the
    # same push throws the robot over.
    at = push_time('single support', FREE.setup)
    pinned = Controller('no recovery', replace(FREE.setup, push_threshold=None))
    recovered, log = push_run(PushCase('left', 'single support', FREE), 1.0, at)
    fell, pinned_log = push_run(PushCase('left', 'single support', pinned), 1.0, at)
    assert recovered and not fell
    for run in (log, pinned_log):
        assert run.non_finite_commands == 0 and run.out_of_limit_commands == 0

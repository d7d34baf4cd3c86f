"""The node timeline: backward clock jumps absorbed, ages kept."""

import math

from mpc_walking.core.timing import is_fresh, Timeline


def test_a_backward_jump_keeps_the_time_lived_through():
    timeline = Timeline(clock_step=0.005)
    assert timeline.now(100.0) == 100.0
    received = timeline.now(100.2)
    after_jump = timeline.now(0.1)          # /clock went back 100.1 s
    assert math.isclose(after_jump, received + 0.005) and timeline.jumps == 1
    assert math.isclose(timeline.now(0.6) - received, 0.505)   # the age grows on
    assert not is_fresh(received, timeline.now(0.6), 0.5)
    # A stamp of the same clock (another node's plan) lands on the same timeline.
    assert math.isclose(timeline.from_clock(0.6), timeline.now(0.6))


def test_forward_jumps_are_elapsed_time_and_bad_readings_hold():
    timeline = Timeline()
    timeline.now(1.0)
    assert timeline.now(5.0) == 5.0 and timeline.jumps == 0
    assert timeline.now(math.nan) == 5.0


def test_freshness_is_never_for_the_future():
    assert is_fresh(1.0, 1.5, 0.5)
    assert not is_fresh(1.0, 1.6, 0.5)
    assert not is_fresh(2.0, 1.0, 0.5)
    assert not is_fresh(None, 1.0, 0.5)

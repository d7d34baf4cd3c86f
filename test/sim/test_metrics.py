"""The trial figures from a robot's true motion: each segment's settled velocity."""

import math

from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.metrics import settled_segments, worst_velocity_error
from mpc_walking.sim.process_trials import SCENARIOS, sim_arguments
from mpc_walking.sim.schedule import Schedule, Segment
import numpy as np
import pytest

SCHEDULE = Schedule((Segment(0.0, VelocityCommand(0.1, 0.0, 0.0), 'forward'),
                     Segment(6.0, VelocityCommand(0.0, 0.0, 0.0), 'stop'),
                     Segment(10.0, VelocityCommand(0.0, 0.05, 0.0), 'left')), 14.0)


def _motion():
    """Facing +y: forward at 0.09 m/s for 6 s, then still, then left at 0.05 m/s."""
    t = np.arange(0.0, 14.0, 0.01)
    along = np.where(t < 6.0, 0.09 * t, 0.54)
    left = np.where(t < 10.0, 0.0, 0.05 * (t - 10.0))
    p_world_xy = np.stack([-left, along], axis=1)   # the robot's left is world -x
    return t, p_world_xy, np.full_like(t, math.pi / 2.0)


def test_each_segment_is_measured_in_the_robots_heading_after_its_settling_time():
    segments, drift = settled_segments(*_motion(), SCHEDULE)
    assert [s.name for s in segments] == ['forward', 'stop', 'left']
    assert segments[0].measured == pytest.approx((0.09, 0.0, 0.0), abs=1e-9)
    assert segments[1].still is True and segments[0].still is None
    assert segments[2].measured == pytest.approx((0.0, 0.05, 0.0), abs=1e-9)
    assert drift == pytest.approx(0.0, abs=1e-9)
    assert worst_velocity_error(segments) == pytest.approx(0.1)


def test_the_segments_after_a_fall_are_not_counted():
    segments, _ = settled_segments(*_motion(), SCHEDULE, fell_at=11.0)
    assert [s.name for s in segments] == ['forward', 'stop']


def test_the_process_scenarios_are_the_nominal_one_and_its_four_hardest_variations():
    assert [s.name for s in SCENARIOS] == [
        'omnidirectional', 'omni, servo gain -30 %', 'omni, servo gain +30 %',
        'omni, latency 10 ms', 'omni, payload 0.3 kg']
    for scenario in SCENARIOS[1:]:
        # Each variation reaches mujoco_sim as its parameter.
        (name, value), = scenario.sim.items()
        assert f'{name}:={value!r}' in sim_arguments(SimConfig(**scenario.sim))

"""The controller on the simulated robot, in process: it walks, the estimator is right."""

from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.sim.metrics import evaluate
from mpc_walking.sim.schedule import constant, Schedule, Segment
from mpc_walking.sim.walking_loop import ControllerSetup, WalkingLoop
import numpy as np
import pytest

SCHEDULE = Schedule((Segment(0.0, VelocityCommand(0.0, 0.0, 0.0), 'stand'),
                     Segment(3.0, VelocityCommand(0.1, 0.0, 0.0), 'forward'),
                     Segment(9.0, VelocityCommand(0.0, 0.05, 0.0), 'left')), 13.0)


@pytest.fixture(scope='module')
def walk():
    log = WalkingLoop().run(SCHEDULE)
    return log, evaluate(log, SCHEDULE)


def test_walks_ten_seconds_at_the_commanded_speed(walk):
    log, result = walk
    assert result.fell_at is None
    forward, left = result.segments[1], result.segments[2]
    assert forward.measured[0] == pytest.approx(0.1, rel=0.2)
    assert abs(forward.measured[1]) < 0.02
    assert left.measured[1] == pytest.approx(0.05, rel=0.2)
    assert result.max_tilt < 10.0
    assert result.clipped_share < 0.02


def test_no_joint_command_is_ever_nan_or_out_of_limits(walk):
    log, _ = walk
    assert log.non_finite_commands == 0 and log.out_of_limit_commands == 0
    assert log.fallback_plans == 0 and log.feedback_faults == 0


def test_the_estimator_matches_the_ground_truth(walk):
    _, result = walk
    assert np.all(result.estimate_error < 0.002)            # CoM from the support sole
    assert np.all(result.estimate_velocity_error < 0.03)    # its velocity
    assert result.contact_agreement > 0.95                  # the loaded foot supports


def test_reruns_agree_to_rounding():
    # Bitwise equal in one process most of the time; the QP solver's vectorised sums may
    # round differently with the arrays' memory alignment (1e-18 m), never more than this.
    schedule = constant(VelocityCommand(0.1, 0.0, 0.1), 4.5)
    first, second = (WalkingLoop(ControllerSetup()).run(schedule) for _ in range(2))
    np.testing.assert_allclose(np.array(first.true_com), np.array(second.true_com),
                               rtol=0.0, atol=1e-9)
    assert first.fell_at is None and len(first.time) == len(second.time)

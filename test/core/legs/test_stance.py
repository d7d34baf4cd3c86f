"""Closing the stance after the plans stop: one step, no foot sliding, CoM to the middle."""

from mpc_walking.core.legs.sampler import BodyTargets, FootTarget
from mpc_walking.core.legs.stance import closing_step, same_feet, starts_from_stance
from mpc_walking.core.legs.whole_body import standing_targets
from mpc_walking.core.walk_types import Side
import numpy as np

STANCE = standing_targets(0.22, 0.1)


def _landed_stride():
    # Left foot 0.1 m ahead and turned 0.2 rad, the CoM moving forward between the feet.
    return BodyTargets(np.array([0.06, 0.0, 0.215]), np.array([0.1, 0.02, 0.0]),
                       FootTarget(0.1, 0.06, 0.0, 0.2), FootTarget(0.0, -0.05, 0.0, 0.0),
                       0.1, None, com_acceleration=np.array([0.2, 0.0, 0.0]))


def test_the_closing_step_lands_beside_the_foot_that_stays_and_nothing_slides():
    now = _landed_stride()
    closing = closing_step(5.0, now, STANCE)
    p, v, a = closing.com(5.0)
    np.testing.assert_allclose(p, now.com)
    np.testing.assert_allclose(v, now.com_velocity)
    np.testing.assert_allclose(a, now.com_acceleration, atol=1e-12)
    (step,) = closing.steps
    assert step.side is Side.RIGHT          # the left foot is nearer the CoM: it stays
    times = np.linspace(closing.start, closing.end, 400)
    for t in times:
        left, right = closing.feet_on_ground(t)
        assert (left.x, left.y, left.yaw) == (0.1, 0.06, 0.2)
        if t <= step.lift_off:
            assert (right.x, right.y, right.yaw) == (0.0, -0.05, 0.0)
        if step.in_air(t):
            # Single support: the planned ZMP on the standing foot's sole.
            zmp = closing.zmp_at(t)
            assert np.hypot(*(zmp - left.position)) < 0.02
    end_left, end_right = closing.feet_on_ground(closing.end)
    assert starts_from_stance(closing, closing.end, STANCE)
    np.testing.assert_allclose(closing.com(closing.end)[0][2], 0.22)
    assert not same_feet((end_left, end_right), closing.feet)


def test_feet_already_at_the_stance_need_no_step():
    now = BodyTargets(np.array([0.01, 0.01, 0.22]), np.zeros(3), STANCE.left, STANCE.right,
                      0.0, None)
    closing = closing_step(0.0, now, STANCE)
    assert closing.steps == ()
    np.testing.assert_allclose(closing.com(closing.end)[0], STANCE.com, atol=1e-6)

"""A planner that takes over the trajectory the legs follow plans its continuation."""

from mpc_walking.core.legs.stance import closing_step, continues
from mpc_walking.core.legs.whole_body import standing_targets
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.resumed_state import resumed_state
from mpc_walking.core.walk_types import Footstep, GaitMode, Side, VelocityCommand
from mpc_walking.tools.analysis import standing_feet
import numpy as np
import pytest

WALK = VelocityCommand(0.1, 0.0, 0.2)
CONFIG = MpcConfig()


def _walked(cycles):
    planner = WalkPlanner(CONFIG, *standing_feet(CONFIG))
    return planner, [planner.step(WALK) for _ in range(cycles)]


@pytest.mark.parametrize('cycles', [2, 5, 9, 12, 26, 29])
def test_the_next_plan_continues_the_trajectory_taken_over(cycles):
    walking, plans = _walked(cycles)
    tracked = plans[-1].trajectory
    at = walking.state.time
    elsewhere = Footstep(3.0, -2.0, 1.0, Side.LEFT), Footstep(3.0, -2.1, 1.0, Side.RIGHT)
    restarted = WalkPlanner(CONFIG, *elsewhere, start_time=at)
    assert restarted.take_over(tracked, at, WALK)
    assert restarted.state.mode is walking.state.mode
    assert restarted.state.samples_into_step == walking.state.samples_into_step
    plan = restarted.step(WALK).trajectory
    own = walking.step(WALK).trajectory
    for t in at + np.linspace(0.0, 0.05, 6):   # (leg_ik checks at its arrival)
        assert continues(tracked, plan, t)
        assert np.hypot(*(plan.com(t)[0][:2] - own.com(t)[0][:2])) < 0.003
    swing, own_swing = plan.swing_at(at + 0.05), own.swing_at(at + 0.05)
    assert (swing is None) == (own_swing is None)
    if swing is not None:
        assert swing.lift_off == pytest.approx(own_swing.lift_off)
        assert swing.touchdown == pytest.approx(own_swing.touchdown)


def test_no_state_off_the_grid_outside_the_trajectory_or_in_a_longer_swing():
    _walking, plans = _walked(12)
    tracked = plans[-1].trajectory
    history = 4
    assert resumed_state(tracked, tracked.start + 0.05, CONFIG, history) is None
    assert resumed_state(tracked, tracked.end + 0.1, CONFIG, history) is None
    # The legs' closing step: 0.6 s in the air, longer than the planner's swing.
    stance = standing_targets(CONFIG.com_height, CONFIG.foot_separation)
    targets = standing_targets(CONFIG.com_height, 0.14)
    closing = closing_step(0.0, targets, stance)
    (step,) = closing.steps
    assert resumed_state(closing, step.lift_off + 0.1, CONFIG, history) is None
    # Both feet down, before it: a standing state with the CoM as the legs move it.
    state = resumed_state(closing, 0.4, CONFIG, history)
    assert state is not None and state.mode is GaitMode.STANDING
    np.testing.assert_allclose(state.com[0], closing.com(0.4)[0][:2])
    np.testing.assert_allclose(state.com[1], closing.com(0.4)[1][:2])

"""The planner's state: one immutable value, its own snapshot for the rewind."""

from dataclasses import fields, FrozenInstanceError, replace

from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.planner_state import blended_com, side_by_side, standing_state
from mpc_walking.core.walk_types import Footstep, GaitMode, Side, VelocityCommand
import numpy as np
import pytest

LEFT, RIGHT = Footstep(0.0, 0.05, 0.0, Side.LEFT), Footstep(0.0, -0.05, 0.0, Side.RIGHT)


def test_a_state_cannot_be_changed_in_place():
    state = standing_state(LEFT, RIGHT, 0.0, history_length=2)
    with pytest.raises(FrozenInstanceError):
        state.time = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        state.com[0, 0] = 1.0
    assert state.mode is GaitMode.STANDING and state.history[0].tolist() == [0.0, 0.0]


def test_a_rewind_restores_every_field_of_the_state_the_last_plan_started_from():
    planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
    for _ in range(24):
        planner.step(VelocityCommand(0.1, 0.0, 0.2))
    before = planner.state
    planner.step(VelocityCommand(0.1, 0.0, 0.2))
    assert planner.state is not before
    assert planner.rewind(0.04)
    rewound = planner.state
    # Every field but the CoM and the time (0.04 s on) is the one the plan started from:
    # a field added to the state is restored with the others.
    for field in fields(rewound):
        if field.name not in ('com', 'time'):
            assert getattr(rewound, field.name) is getattr(before, field.name), field.name
    assert rewound.time == pytest.approx(before.time + 0.04)
    np.testing.assert_allclose(rewound.com, planner.state_at(0.04), atol=0.0)


def test_a_landed_foot_replaces_its_own_side_only():
    state = standing_state(LEFT, RIGHT, 0.0, history_length=0)
    landed = Footstep(0.1, 0.05, 0.1, Side.LEFT)
    moved = state.with_foot(landed)
    assert moved.foot(Side.LEFT) is landed and moved.foot(Side.RIGHT) is RIGHT
    assert replace(moved, support=landed).planned_foot(Side.LEFT) is landed


def test_the_feet_side_by_side_face_the_heading():
    left, right = side_by_side(np.array([1.0, 2.0]), np.pi / 2, 0.1)
    assert (left.x, left.y) == pytest.approx((0.95, 2.0))
    assert (right.x, right.y) == pytest.approx((1.05, 2.0))
    assert left.side is Side.LEFT and right.yaw == pytest.approx(np.pi / 2)


def test_a_blend_ignores_what_is_not_finite_or_out_of_range():
    com = np.zeros((3, 2))
    assert blended_com(com, np.array([np.nan, 0.0]), 0.5, None, 0.0) is None
    assert blended_com(com, np.array([0.1, 0.0]), 1.5, None, 0.0) is None
    blended = blended_com(com, np.array([0.1, 0.2]), 0.5, np.array([np.inf, 0.0]), 1.0)
    assert blended is not None
    np.testing.assert_allclose(blended, [[0.05, 0.1], [0.0, 0.0], [0.0, 0.0]])
    blended = blended_com(com, np.array([0.1, 0.2]), 0.0, np.array([1.0, -1.0]), 0.5)
    assert blended is not None
    np.testing.assert_allclose(blended[1], [0.5, -0.5])

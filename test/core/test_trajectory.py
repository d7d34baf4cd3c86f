"""The walk trajectory: what the planner planned, queryable at any time, nothing guessed."""

from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import GaitMode, VelocityCommand
from mpc_walking.harness.plan_checks import min_separation_margin, zmp_violation
from mpc_walking.tools.analysis import standing_feet
import numpy as np
import pytest

CONFIG = MpcConfig()


def _plans(commands):
    planner = WalkPlanner(CONFIG, *standing_feet(CONFIG))
    return [planner.step(command) for command in commands]


def test_mode_and_steps_follow_the_planner():
    commands = [VelocityCommand()] * 3 + [VelocityCommand(0.15, 0.05, 0.2)] * 30
    commands += [VelocityCommand()] * 30
    plans = _plans(commands)
    assert {p.mode for p in plans} == set(GaitMode)
    for plan in plans:
        trajectory = plan.trajectory
        assert trajectory.mode(plan.time) is plan.mode
        if plan.mode is GaitMode.STANDING:
            assert trajectory.steps == () and trajectory.weight_shift_end is None
            continue
        sides = [step.side for step in trajectory.steps]
        assert all(a is b.other for a, b in zip(sides, sides[1:]))
        for step in trajectory.steps:
            assert step.duration == pytest.approx(CONFIG.swing_duration)
        assert trajectory.step_duration == pytest.approx(CONFIG.step_duration)
        # Starting, the first support foot is pinned: one fewer real step.
        expected = CONFIG.footstep_count - (plan.mode is GaitMode.STARTING)
        assert len(trajectory.steps) == expected


def test_zmp_and_contacts_are_consistent_at_every_sample():
    commands = [VelocityCommand(0.2, -0.1, 0.3)] * 40 + [VelocityCommand()] * 20
    for plan in _plans(commands):
        trajectory = plan.trajectory
        for i, at in enumerate(trajectory.sample_times):
            np.testing.assert_allclose(trajectory.zmp_at(trajectory.start + at),
                                       plan.zmp[i], atol=1e-12)
        assert zmp_violation(trajectory, CONFIG.foot_length, CONFIG.foot_width) <= 1e-6
        assert min_separation_margin(trajectory, CONFIG.foot_separation) >= -1e-6
        if plan.mode is GaitMode.WALKING:
            # The support foot now is the plan's, and the next step is the swing foot's.
            side = trajectory.support_side(plan.time)
            assert side is plan.support_foot.side
            step = trajectory.next_step(plan.time)
            assert step.side is plan.swing_foot.side
            assert step.target == plan.footsteps[0]
            assert step.start == plan.lift_off_foot


def test_feet_on_ground_change_only_at_touchdowns():
    plan = _plans([VelocityCommand(0.2)] * 12)[-1]
    trajectory = plan.trajectory
    step = trajectory.steps[1]
    before = trajectory.feet_on_ground(step.touchdown - 1e-3)
    after = trajectory.feet_on_ground(step.touchdown)
    moved = [b != a for b, a in zip(before, after)]
    assert moved.count(True) == 1
    assert trajectory.swing_at(step.lift_off + 1e-3) == step
    assert trajectory.swing_at(step.touchdown + 1e-3) is None

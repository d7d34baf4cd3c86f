"""Trajectory sampling: exact CoM between samples, smooth swing, plan changes without jumps."""

import math

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.legs.sampler import SamplerConfig, TrajectorySampler
from mpc_walking.core.planning.config import MpcConfig, ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import Footstep, Side, VelocityCommand
from mpc_walking.tools.analysis import standing_feet
import numpy as np
import pytest

WALK = VelocityCommand(0.2, 0.1, 0.3)


def _plans(cycles=40, command=WALK):
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    return [planner.step(command) for _ in range(cycles)]


def test_com_is_exact_between_samples():
    plan = _plans(12)[-1]
    com = plan.trajectory
    config = MpcConfig()
    from mpc_walking.core.planning.lipm import LipmAxis
    axis = LipmAxis(config.sample_period, config.com_height, config.gravity)
    state = np.column_stack([plan.com_position[0], plan.com_velocity[0],
                             plan.com_acceleration[0]])
    for tau in (0.0, 0.013, 0.05, 0.0999):
        p, v, a = com.com(plan.time + tau)
        for k in (0, 1):
            exact = axis.evaluate(state[k], plan.jerks[0, k], tau)
            assert (p[k], v[k], a[k]) == pytest.approx(tuple(exact), abs=1e-12)


def test_feet_and_com_are_continuous_across_samples_steps_and_plan_updates():
    plans = _plans(45)
    sampler = TrajectorySampler(SamplerConfig())
    dt = 0.005
    previous = None
    speeds = []
    for plan in plans:
        sampler.set_trajectory(plan.trajectory, plan.time)
        for k in range(20):
            targets = sampler.sample(plan.time + k * dt)
            state = np.array([*targets.com, targets.left.x, targets.left.y, targets.left.z,
                              targets.right.x, targets.right.y, targets.right.z])
            if previous is not None:
                speeds.append(np.abs(state - previous).max() / dt)
            previous = state
    # No jump: nothing moves faster than a fast swing foot (about 1 m/s).
    assert max(speeds) < 1.5
    samples = [sampler.sample(p.time) for p in plans]
    assert min(min(t.left.z, t.right.z) for t in samples) >= 0.0


def test_swing_foot_lifts_and_lands_with_zero_velocity():
    plans = _plans(25)
    sampler = TrajectorySampler(SamplerConfig(step_height=0.03))
    plan = plans[10]
    sampler.set_trajectory(plan.trajectory, plan.time)
    touchdown = sampler.current_touchdown()
    assert touchdown is not None
    lift_off = touchdown - MpcConfig().swing_duration
    apex = sampler.sample((lift_off + touchdown) / 2.0)
    assert apex.foot(apex.swing).z == pytest.approx(0.03, abs=1e-12)
    assert sampler.sample(lift_off - 1e-3).swing is None or lift_off < plan.time
    eps = 1e-4
    before = sampler.sample(touchdown - eps)
    almost = sampler.sample(touchdown - 2 * eps).foot(before.swing)
    foot = before.foot(before.swing)
    speed = np.hypot(foot.x - almost.x, foot.y - almost.y) / eps
    assert speed < 0.01


def test_no_plan_gives_no_targets():
    assert TrajectorySampler(SamplerConfig()).sample(0.0) is None
    foot = Footstep(0.0, 0.0, 0.0, Side.LEFT)
    assert foot.side is Side.LEFT


def _pushed_standing_plan(timings):
    """Return the plan of a standing planner pushed 0.45 m/s forward (it must step)."""
    left, right = Footstep(0.0, 0.05, 0.0, Side.LEFT), Footstep(0.0, -0.05, 0.0, Side.RIGHT)
    planner = WalkPlanner(ROBOT_GAIT.with_changes(recovery_step_timings=timings), left, right)
    planner.step(VelocityCommand())
    velocity = np.array([0.45, 0.0])
    planner.correct_com(planner.com_state[0], 1.0, velocity, 1.0)
    planner.begin_recovery(velocity / 10.0)
    return planner.step(VelocityCommand())


@pytest.mark.parametrize('timings', [1, 4])
def test_a_quick_recovery_step_lifts_to_its_own_apex(timings):
    config = SamplerConfig(step_height=0.02, quick_step_height=0.035, quick_swing_duration=0.35)
    plan = _pushed_standing_plan(timings)
    step = plan.trajectory.steps[0]
    sampler = TrajectorySampler(config)
    sampler.set_trajectory(plan.trajectory, plan.time)
    apex = sampler.sample((step.lift_off + step.touchdown) / 2.0)
    quick = step.duration < 0.35
    assert quick is (timings > 1)  # the step timing's quicker step, a whole one without
    assert apex.foot(step.side).z == pytest.approx(0.035 if quick else 0.02, abs=1e-12)
    assert config.apex(0.4) == 0.02
    assert SamplerConfig(quick_swing_duration=0.0).apex(0.2) == SamplerConfig().step_height


@pytest.mark.parametrize('field', ['quick_step_height', 'quick_swing_duration'])
@pytest.mark.parametrize('value', [-0.01, math.nan, math.inf])
def test_quick_step_settings_are_validated(field, value):
    with pytest.raises(ConfigError):
        SamplerConfig(**{field: value})

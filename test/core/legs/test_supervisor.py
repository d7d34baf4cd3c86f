"""The servo-side supervisor in every state, without ROS: always a safe command."""

from mpc_walking.core.legs.joint_limiter import JointLimiter
from mpc_walking.core.legs.sampler import SamplerConfig, TrajectorySampler
from mpc_walking.core.legs.supervisor import LegSupervisor, ServoState, SupervisorConfig
from mpc_walking.core.legs.whole_body import PoseCommand
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.tools.analysis import standing_feet
import numpy as np
import pytest

PERIOD = 0.005
STANDING = np.array([0.3, -0.3])
SPEED = np.array([5.0, 5.0])


def _pose(targets, attitude, measured):
    # A two-joint stand-in for the IK: the CoM x and the left foot x, in "radians".
    return PoseCommand.joint_space(np.array([targets.com[0], targets.left.x]))


def _supervisor(**timing):
    limiter = JointLimiter(np.array([-1.0, -1.0]), np.array([1.0, 1.0]), SPEED)
    config = SupervisorConfig(period=PERIOD, **timing)
    return LegSupervisor(config, TrajectorySampler(SamplerConfig()), _pose, STANDING, limiter)


def _run(supervisor, start, seconds, measured=None):
    commands = []
    for k in range(round(seconds / PERIOD)):
        commands.append(supervisor.tick(start + k * PERIOD, measured))
    return commands


def test_waits_for_a_joint_state_then_ramps_from_it():
    supervisor = _supervisor(startup_wait=0.1, startup_ramp_time=0.5)
    assert _run(supervisor, 0.0, 0.05) == [None] * 10
    measured = np.array([0.0, 0.0])
    commands = _run(supervisor, 0.05, 1.0, measured)
    assert np.abs(commands[0].positions - measured).max() <= SPEED.max() * PERIOD
    assert commands[1].state is ServoState.RAMPING
    assert commands[-1].state is ServoState.STANDING
    np.testing.assert_allclose(commands[-1].positions, STANDING)


def test_no_joint_state_starts_from_the_standing_pose_after_the_wait():
    supervisor = _supervisor(startup_wait=0.1, startup_ramp_time=0.0)
    commands = _run(supervisor, 0.0, 0.2)
    assert commands[0] is None and commands[-1] is not None
    np.testing.assert_allclose(commands[-1].positions, STANDING)


def test_tracks_then_finishes_the_step_then_returns_to_standing():
    supervisor = _supervisor(startup_wait=0.0, startup_ramp_time=0.0, plan_timeout=0.2)
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    plans = [planner.step(VelocityCommand(0.1)) for _ in range(9)]
    commands = []
    for plan in plans:
        supervisor.receive(plan.trajectory)
        commands += _run(supervisor, plan.time, 0.1)
    assert commands[-1].state is ServoState.TRACKING
    last = plans[-1].time + 0.1
    after = _run(supervisor, last, 2.0)
    states = [c.state for c in after]
    assert ServoState.RETURNING in states
    first_return = states.index(ServoState.RETURNING)
    assert set(states[first_return:]) == {ServoState.RETURNING}
    np.testing.assert_allclose(after[-1].positions, STANDING, atol=1e-9)
    every = np.array([c.positions for c in commands + after])
    assert np.all(np.isfinite(every))
    assert np.all(np.abs(np.diff(every, axis=0)) <= SPEED * PERIOD + 1e-12)


def test_bad_timing_is_refused_at_configuration():
    from mpc_walking.core.errors import ConfigError

    for bad in ({'period': 0.0}, {'plan_timeout': float('nan')}, {'startup_wait': -1.0}):
        with pytest.raises(ConfigError):
            SupervisorConfig(**bad)


def test_a_backward_clock_jump_makes_the_plan_stale():
    supervisor = _supervisor(plan_timeout=0.5, startup_ramp_time=0.0, startup_wait=0.0)
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config), start_time=100.0)
    supervisor.receive(planner.step(VelocityCommand(0.1, 0.0, 0.0)).trajectory)
    supervisor.tick(100.0, STANDING)
    supervisor.tick(100.005, STANDING)
    assert supervisor.state is ServoState.TRACKING
    states = {supervisor.tick(1.0 + 0.005 * k, STANDING).state for k in range(300)}
    assert states == {ServoState.RETURNING}

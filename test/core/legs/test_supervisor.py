"""The servo-side supervisor in every state, without ROS: always a safe command."""

from dataclasses import replace

from mpc_walking.core.legs.joint_limiter import JointLimiter
from mpc_walking.core.legs.leg_controller import (
    build_leg_supervisor,
    LEFT_LEG,
    LegControllerConfig,
    RIGHT_LEG,
)
from mpc_walking.core.legs.sampler import SamplerConfig, TrajectorySampler
from mpc_walking.core.legs.supervisor import (
    LegSupervisor,
    PlanDecision,
    ServoState,
    SupervisorConfig,
)
from mpc_walking.core.legs.whole_body import PoseCommand, standing_targets
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.robot.leg_chain import LegSpec
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.ros.robot_description import robot_description_path
from mpc_walking.tools.analysis import standing_feet
import numpy as np
import pytest

WALK = VelocityCommand(0.1)

PERIOD = 0.005
STANDING = np.array([0.0, 0.0])
SPEED = np.array([5.0, 5.0])
STANCE = standing_targets(MpcConfig().com_height, MpcConfig().foot_separation)


class _Pose:
    """
    Stand in for the IK with two joints, relative as the IK is.

    The CoM x from the feet's middle and the left foot's x from the right one's, in
    "radians" (0, 0 standing).
    """

    restarts = 0

    def __call__(self, targets, attitude, measured):
        middle = (targets.left.x + targets.right.x) / 2.0
        return PoseCommand.joint_space(np.array([targets.com[0] - middle,
                                                 targets.left.x - targets.right.x]))

    def restart(self):
        self.restarts += 1


def _supervisor(pose=None, **timing):
    limiter = JointLimiter(np.array([-1.0, -1.0]), np.array([1.0, 1.0]), SPEED)
    config = SupervisorConfig(period=PERIOD, **timing)
    return LegSupervisor(config, TrajectorySampler(SamplerConfig()), pose or _Pose(),
                         STANDING, STANCE, limiter)


def _run(supervisor, start, seconds, measured=None):
    commands = []
    for k in range(round(seconds / PERIOD)):
        commands.append(supervisor.tick(start + k * PERIOD, measured))
    return commands


def test_waits_for_a_joint_state_then_ramps_from_it():
    supervisor = _supervisor(startup_wait=0.1, startup_ramp_time=0.5)
    assert _run(supervisor, 0.0, 0.05) == [None] * 10
    measured = np.array([0.3, -0.3])
    commands = _run(supervisor, 0.05, 1.0, measured)
    assert np.abs(commands[0].positions - measured).max() <= SPEED.max() * PERIOD
    assert commands[1].state is ServoState.RAMPING
    assert commands[-1].state is ServoState.STANDING
    np.testing.assert_allclose(commands[-1].positions, STANDING)


@pytest.mark.parametrize('offset, expected', [(0.02, 0.03), (0.3, 0.45), (0.9, 1.0)])
def test_the_ramp_lasts_what_its_largest_move_needs_at_its_speed(offset, expected):
    # A smoothstep's peak speed is 1.5 times its mean: 1.5 x 0.3 rad at 1 rad/s is 0.45 s;
    # startup_ramp_time (1 s) bounds it.
    supervisor = _supervisor(startup_wait=0.0, startup_ramp_time=1.0, startup_ramp_speed=1.0)
    measured = np.array([offset, -offset / 2.0])
    commands = _run(supervisor, 0.0, 1.2, measured)
    ramping = [c for c in commands if c.state is ServoState.RAMPING]
    assert len(ramping) * PERIOD == pytest.approx(expected, abs=PERIOD)
    speeds = np.abs(np.diff([c.positions for c in commands], axis=0)) / PERIOD
    if expected < 1.0:
        assert speeds.max() <= 1.0 + 1e-6
    np.testing.assert_allclose(commands[-1].positions, STANDING)


def test_without_a_ramp_speed_the_ramp_takes_its_whole_time():
    supervisor = _supervisor(startup_wait=0.0, startup_ramp_time=0.5, startup_ramp_speed=0.0)
    commands = _run(supervisor, 0.0, 0.7, np.array([0.02, 0.0]))
    ramping = [c for c in commands if c.state is ServoState.RAMPING]
    assert len(ramping) * PERIOD == pytest.approx(0.5, abs=PERIOD)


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
    after = _run(supervisor, last, 3.0)
    states = [c.state for c in after]
    assert ServoState.RETURNING in states
    first_return = states.index(ServoState.RETURNING)
    last_return = len(states) - 1 - states[::-1].index(ServoState.RETURNING)
    assert set(states[first_return:last_return + 1]) == {ServoState.RETURNING}
    assert set(states[last_return + 1:]) == {ServoState.STANDING}
    # The closing step put the feet side by side, the CoM between them.
    np.testing.assert_allclose(after[last_return].positions, STANDING, atol=1e-3)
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
    states = [supervisor.tick(1.0 + 0.005 * k, STANDING).state for k in range(300)]
    assert states[0] is ServoState.RETURNING and states[-1] is ServoState.STANDING
    assert set(states) == {ServoState.RETURNING, ServoState.STANDING}


def _tracking(supervisor, planner, cycles, command=WALK):
    commands = []
    for _ in range(cycles):
        plan = planner.step(command)
        supervisor.receive(plan.trajectory)
        commands += _run(supervisor, plan.time, 0.1)
    return commands


def _planner_elsewhere(config, planner):
    """Return a planner standing in a world 4.4 m from ``planner``'s, at its time."""
    left, right = standing_feet(config)
    return WalkPlanner(config, replace(left, x=4.4), replace(right, x=4.4),
                       start_time=planner.state.time)


def test_a_plan_that_does_not_continue_the_tracked_one_is_refused():
    supervisor = _supervisor(startup_wait=0.0, startup_ramp_time=0.0)
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    _tracking(supervisor, planner, 6)
    # A second planner on the same topics, its world 4.4 m away, interleaved with the first.
    other = _planner_elsewhere(config, planner)
    commands = []
    for _ in range(6):
        supervisor.receive(other.step(VelocityCommand(0.1)).trajectory)
        plan = planner.step(VelocityCommand(0.1))
        commands += _run(supervisor, plan.time, 0.05)
        supervisor.receive(plan.trajectory)
        commands += _run(supervisor, plan.time + 0.05, 0.05)
    assert supervisor.decisions[PlanDecision.NOT_CONTINUOUS] == 6
    assert {c.state for c in commands} == {ServoState.TRACKING}
    every = np.array([c.positions for c in commands])
    assert np.all(np.abs(np.diff(every, axis=0)) <= SPEED * PERIOD + 1e-12)


def test_standing_only_a_plan_that_starts_from_the_stance_is_entered():
    pose = _Pose()
    supervisor = _supervisor(pose, startup_wait=0.0, startup_ramp_time=0.0)
    _run(supervisor, 0.0, 0.1, STANDING)
    config = MpcConfig()
    # A planner that kept walking (leg_ik restarted mid-walk): its plan is mid-stride.
    walking = WalkPlanner(config, *standing_feet(config), start_time=0.1)
    for _ in range(14):
        plan = walking.step(VelocityCommand(0.1))
    supervisor.receive(plan.trajectory)
    commands = _run(supervisor, plan.time, 0.1, STANDING)
    assert supervisor.plan_decision is PlanDecision.NOT_AT_STANCE
    assert {c.state for c in commands} == {ServoState.STANDING}
    # A standing planner elsewhere in its own world frame (restarted): entered, no jump.
    left, right = standing_feet(config)
    standing = WalkPlanner(config, replace(left, x=4.4, y=left.y - 1.0),
                           replace(right, x=4.4, y=right.y - 1.0), start_time=plan.time + 0.1)
    restarts = pose.restarts
    commands = _tracking(supervisor, standing, 5, VelocityCommand())
    assert supervisor.plan_decision is PlanDecision.ACCEPTED
    assert pose.restarts == restarts + 1
    assert commands[-1].state is ServoState.TRACKING
    np.testing.assert_allclose([c.positions for c in commands], 0.0, atol=1e-6)


def test_plans_from_another_planner_once_the_tracked_one_fell_silent_end_the_tracked_plan():
    supervisor = _supervisor(startup_wait=0.0, startup_ramp_time=0.0, plan_timeout=1.5)
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    _tracking(supervisor, planner, 6)
    restarted = _planner_elsewhere(config, planner)
    t = planner.state.time
    states = []
    for k in range(6):   # the tracked planner silent, the restarted one speaking
        supervisor.receive(restarted.step(VelocityCommand()).trajectory)
        states += [c.state for c in _run(supervisor, t + 0.1 * k, 0.1)]
    assert supervisor.decisions[PlanDecision.NOT_CONTINUOUS] >= 3
    # Within 0.3 s of silence still tracked; then over, well before plan_timeout.
    assert states[0] is ServoState.TRACKING
    assert states[-1] in (ServoState.FINISHING_STEP, ServoState.RETURNING)


@pytest.fixture(scope='module')
def robot():
    return RobotModel(str(robot_description_path('')), LegSpec(LEFT_LEG, 'l_sole'),
                      LegSpec(RIGHT_LEG, 'r_sole'))


def _leg_ik(robot):
    """Return the shipped IK on the shipped robot, without servo model or feedback."""
    config = LegControllerConfig(joint_order=(*LEFT_LEG, *RIGHT_LEG), servo=None,
                                 balance=None, ground_slope=False, com_gain=0.0,
                                 heading_gain=0.0, supervisor=SupervisorConfig(startup_wait=0.0))
    return build_leg_supervisor(robot, config)


def _walked(robot, cycles):
    """Return a supervisor that tracked ``cycles`` plans of a walk, and the plans."""
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    plans = [planner.step(WALK) for _ in range(cycles + 2)]
    walking = _leg_ik(robot)
    walking.tick(plans[0].time, None)
    _run(walking, plans[0].time, walking._ramp_time + 0.01)
    for plan in plans[:cycles]:
        walking.receive(plan.trajectory)
        commands = _run(walking, plan.time, 0.1)
    assert commands[-1].state is ServoState.TRACKING
    return walking, commands[-1], plans


@pytest.mark.parametrize('cycles', [21, 24])   # (double support, then mid-swing)
def test_a_leg_ik_started_mid_walk_takes_over_the_plan_the_robot_is_in(robot, cycles):
    walking, last, plans = _walked(robot, cycles)
    now = plans[cycles].time
    restarted = _leg_ik(robot)
    assert restarted.tick(now - PERIOD, last.positions).state is ServoState.RAMPING
    restarted.receive(plans[cycles].trajectory)
    walking.receive(plans[cycles].trajectory)
    taken = restarted.tick(now, last.positions)
    assert taken.state is ServoState.TRACKING
    assert restarted.decisions[PlanDecision.ACCEPTED] == 1
    # It goes on as the leg_ik that never stopped (within what one tick may move).
    expected = walking.tick(now, last.positions)
    assert np.abs(taken.positions - expected.positions).max() < 0.01
    for k in range(1, 20):
        assert restarted.tick(now + k * PERIOD, None).state is ServoState.TRACKING


def test_a_leg_ik_started_elsewhere_ramps_to_standing_and_refuses_the_mid_stride_plan(robot):
    _walking, _last, plans = _walked(robot, 24)
    now = plans[24].time
    restarted = _leg_ik(robot)
    restarted.tick(now - PERIOD, restarted.standing)
    restarted.receive(plans[24].trajectory)
    assert restarted.tick(now, restarted.standing).state is ServoState.STANDING
    assert restarted.decisions[PlanDecision.NOT_AT_STANCE] == 1


def test_closing_its_stance_leg_ik_refuses_even_a_plan_that_takes_its_step_over():
    # Started from the closing step's moving CoM, a planner's weight shift fell in the
    # physics soak: the closing ends standing, and the planner starts from there.
    supervisor = _supervisor(startup_wait=0.0, startup_ramp_time=0.0, plan_timeout=0.2)
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    for plan in [planner.step(WALK) for _ in range(12)]:
        supervisor.receive(plan.trajectory)
        _run(supervisor, plan.time, 0.1)
    assert supervisor.tracked_plan is plan.trajectory
    now = plan.time + 0.1
    while supervisor.state is not ServoState.RETURNING:
        supervisor.tick(now, None)
        now += PERIOD
    assert supervisor.tracked_plan is None
    closing = supervisor.sampler.trajectory
    _run(supervisor, now, 0.3)
    now += 0.3
    restarted = WalkPlanner(config, *standing_feet(config))
    at = config.sample_period * np.floor(now / config.sample_period)
    assert restarted.take_over(closing, at, WALK)   # (both feet down: it could)
    supervisor.receive(restarted.step(WALK).trajectory)
    assert supervisor.tick(now, None).state is ServoState.RETURNING
    assert supervisor.plan_decision is PlanDecision.CLOSING_STANCE

"""Standing, starting, walking in any direction and stopping again, on the core planner."""

from dataclasses import replace

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.planning.command_filter import CommandFilter, CommandLimits
from mpc_walking.core.planning.config import MpcConfig, ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.walk_plan import PlanStatus
from mpc_walking.core.walk_types import GaitMode, VelocityCommand
from mpc_walking.tools.analysis import standing_feet
import numpy as np
import pytest

# (start time [s], command): forward, sideways, turning, backwards, stop.
SEQUENCE = [(0.0, (0.0, 0.0, 0.0)), (1.0, (0.2, 0.0, 0.0)), (4.0, (0.0, 0.15, 0.0)),
            (7.0, (0.0, 0.0, 0.5)), (10.0, (-0.1, 0.0, 0.0)), (13.0, (0.0, 0.0, 0.0))]


def _drive(planner, duration):
    # The planner alone: wider limits than the robot's shipped ones.
    command_filter = CommandFilter(CommandLimits(max_forward=0.3, max_lateral=0.2,
                                                 max_yaw_rate=0.6))
    plans = []
    for k in range(round(duration / 0.1)):
        t = 0.1 * k
        raw = [c for start, c in SEQUENCE if start <= t][-1]
        command_filter.receive(VelocityCommand(*raw), t)
        plans.append((planner.step(command_filter.update(t, 0.1)), planner.support_polygon,
                      planner.zmp))
    return plans


@pytest.fixture(scope='module')
def omnidirectional():
    config = ROBOT_GAIT
    planner = WalkPlanner(config, *standing_feet(config))
    return planner, _drive(planner, 19.0)


def test_stands_still_until_commanded(omnidirectional):
    planner, plans = omnidirectional
    first = [plan for plan, _, _ in plans[:10]]
    assert all(plan.mode is GaitMode.STANDING for plan in first)
    assert all(np.all(plan.jerks == 0.0) for plan in first)
    assert all(plan.footsteps == () for plan in first)
    assert plans[10][0].mode is GaitMode.STARTING


def test_walks_every_direction_and_comes_to_rest(omnidirectional):
    planner, plans = omnidirectional
    modes = [plan.mode for plan, _, _ in plans]
    assert GaitMode.WALKING in modes
    assert modes[-1] is GaitMode.STANDING
    np.testing.assert_allclose(planner.com_state[1:], 0.0, atol=1e-6)
    assert planner.support_polygon.distance_outside(planner.zmp) == 0.0
    assert all(plan.status is PlanStatus.OPTIMAL for plan, _, _ in plans)
    positions = np.array([plan.com_position[0] for plan, _, _ in plans])
    assert positions[39, 0] - positions[10, 0] > 0.4          # forward
    assert positions[69, 1] - positions[40, 1] > 0.3          # sideways, left
    assert abs(planner.state.heading) > 1.0                          # turned


def test_zmp_stays_in_the_support_polygon_throughout(omnidirectional):
    _, plans = omnidirectional
    for _, polygon, zmp in plans:
        assert polygon.distance_outside(zmp) <= 1e-6


def test_reconfigure_changes_weights_but_not_timing():
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    planner.reconfigure(config.with_changes(zmp_weight=1e3))
    assert planner.config.zmp_weight == 1e3
    with pytest.raises(ConfigError, match='horizon_samples'):
        planner.reconfigure(config.with_changes(horizon_samples=20))


def test_a_new_com_height_moves_the_zmp_of_the_same_state():
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    for _ in range(7):
        planner.step(VelocityCommand(0.2, 0.0, 0.0))
    state = planner.com_state
    planner.reconfigure(config.with_changes(com_height=0.3))
    np.testing.assert_allclose(planner.zmp, state[0] - 0.3 / config.gravity * state[2])


def test_state_correction_ignores_bad_measurements():
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    before = planner.com_state
    planner.correct_com(np.array([np.nan, 0.0]), 0.5)
    planner.correct_com(np.array([0.1, 0.0]), 2.0)
    np.testing.assert_array_equal(planner.com_state, before)
    planner.correct_com(np.array([0.02, 0.0]), 0.5)
    assert planner.com_state[0, 0] == pytest.approx(0.01)


def test_intermittent_commands_never_need_a_fallback():
    # Commands that time out every second: the robot starts, slows, steps to catch its CoM
    # when it cannot stop over both feet, and starts again, always with an optimal plan.
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    # The planner alone: wider limits than the robot's shipped ones.
    command_filter = CommandFilter(CommandLimits(max_forward=0.3, max_lateral=0.2,
                                                 max_yaw_rate=0.6))
    commands = ((0.2, 0.0, 0.0), (0.0, 0.15, 0.0), (0.1, 0.0, 0.4), (-0.1, 0.0, 0.0),
                (0.15, -0.1, -0.3), (0.0, 0.0, 0.0))
    for k in range(300):
        t = 0.1 * k
        if k % 10 == 0:
            command_filter.receive(VelocityCommand(*commands[(k // 50) % 6]), t)
        plan = planner.step(command_filter.update(t, 0.1))
        assert plan.status is PlanStatus.OPTIMAL, (k, plan.mode, plan.solve_status)
        assert planner.support_polygon.distance_outside(planner.zmp) <= 1e-6


def test_a_plan_with_any_non_finite_number_is_not_finite():
    config = MpcConfig()
    planner = WalkPlanner(config, *standing_feet(config))
    plan = planner.step(VelocityCommand(0.2, 0.0, 0.0))
    assert plan.is_finite
    for name in ('com_position', 'com_velocity', 'com_acceleration', 'zmp'):
        for bad in (np.nan, np.inf, -np.inf):
            array = getattr(plan, name).copy()
            array[3, 1] = bad
            assert not replace(plan, **{name: array}).is_finite, (name, bad)
    footsteps = list(plan.footsteps)
    footsteps[2] = replace(footsteps[2], yaw=np.nan)
    assert not replace(plan, footsteps=tuple(footsteps)).is_finite
    assert not replace(plan, swing_foot=replace(plan.swing_foot, x=np.inf)).is_finite


def test_the_step_in_progress_lands_where_its_own_command_puts_it():
    # Walking sideways, the command stops mid-step: the foot in the air still lands a
    # sideways step (its CoM momentum was planned for it); the next step closes the feet.
    sideways = VelocityCommand(0.0, -0.07, 0.0)
    planner = WalkPlanner(ROBOT_GAIT, *standing_feet(ROBOT_GAIT))
    for _ in range(40):
        planner.step(sideways)
    while not (planner.state.samples_into_step == 2
               and planner.state.swing.side is planner.state.swing.side.RIGHT):
        planner.step(sideways)
    assert planner.state.step_command == sideways
    support = planner.state.support
    stopped = planner.step(VelocityCommand())
    assert planner.state.step_command == sideways      # kept to the step's end
    landing = stopped.footsteps[0]
    # The leading (right) foot: 2 T v_y further right than the left support's y_sep.
    assert support.y - landing.y == pytest.approx(0.1 + 2 * 0.5 * 0.07, abs=0.02)
    while planner.state.samples_into_step != 0:
        planner.step(VelocityCommand())
    after = planner.step(VelocityCommand())
    assert planner.state.step_command == VelocityCommand()
    assert abs(after.footsteps[0].y - planner.state.support.y) == pytest.approx(0.1, abs=0.02)


def test_catching_up_after_a_stall_lands_where_the_uninterrupted_plan_is():
    def walked(stall):
        planner = WalkPlanner(ROBOT_GAIT, *standing_feet(ROBOT_GAIT))
        command = VelocityCommand(0.1, 0.0, 0.0)
        for _ in range(20):
            planner.step(command)
        assert planner.catch_up(command, stall) == 0   # every catch-up plan optimal
        for _ in range(8 - stall):
            planner.step(command)
        return planner

    steady, stalled = walked(0), walked(8)
    assert stalled.state.time == pytest.approx(steady.state.time)
    assert stalled.state.mode is steady.state.mode is GaitMode.WALKING
    assert np.allclose(stalled.com_state, steady.com_state, atol=1e-9)


def test_a_stall_beyond_the_horizon_starts_over_standing():
    planner = WalkPlanner(ROBOT_GAIT, *standing_feet(ROBOT_GAIT))
    for _ in range(20):
        planner.step(VelocityCommand(0.1, 0.0, 0.0))
    assert planner.state.mode is GaitMode.WALKING
    planner.catch_up(VelocityCommand(0.1, 0.0, 0.0), ROBOT_GAIT.horizon_samples)
    assert planner.state.mode is GaitMode.STANDING

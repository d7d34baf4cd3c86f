"""The shipped YAML equals the declared defaults; descriptors carry ranges and units."""

from pathlib import Path

from mpc_walking.ros import parameters
import pytest
import yaml

CONFIG = Path(__file__).resolve().parents[2] / 'config'


def test_walk_planner_yaml_equals_the_declared_defaults():
    shipped = yaml.safe_load((CONFIG / 'walk_planner.yaml').read_text())
    values = shipped['walk_planner']['ros__parameters']
    defaults = {spec.name: spec.default for spec in parameters.WALK_PLANNER_PARAMETERS}
    assert values == defaults
    for name, value in values.items():
        assert type(value) is type(defaults[name]), name


@pytest.mark.parametrize('spec', parameters.WALK_PLANNER_PARAMETERS, ids=lambda s: s.name)
def test_every_parameter_is_described_and_numeric_ones_have_a_range(spec):
    descriptor = spec.descriptor()
    assert descriptor.description
    if isinstance(spec.default, float):
        (bounds,) = descriptor.floating_point_range
        assert bounds.step == 0.0
        assert bounds.from_value <= spec.default <= bounds.to_value
        assert '[' in spec.description  # a unit
    elif isinstance(spec.default, int) and not isinstance(spec.default, bool):
        (bounds,) = descriptor.integer_range
        assert bounds.from_value <= spec.default <= bounds.to_value


def test_only_weights_limits_and_gains_change_at_run_time():
    writable = {s.name for s in parameters.WALK_PLANNER_PARAMETERS if not s.read_only}
    assert {'jerk_weight', 'velocity_weight', 'zmp_weight', 'max_forward', 'max_lateral',
            'max_yaw_rate'} <= writable
    assert not writable & {'sample_period', 'horizon_samples', 'step_duration'}


def _defaults(specs):
    return {spec.name: spec.default for spec in specs}


def test_the_default_parameters_build_the_configurations_the_core_and_the_trials_run():
    """A default written as a literal that disagrees with the core's fails here."""
    from mpc_walking.core.estimation.state_feedback import StateFeedbackConfig
    from mpc_walking.core.legs.leg_controller import LEFT_LEG, LegControllerConfig, RIGHT_LEG
    from mpc_walking.core.planning.command_filter import CommandLimits
    from mpc_walking.core.planning.config import ROBOT_GAIT
    from mpc_walking.sim.walking_loop import ControllerSetup

    planner = parameters.walk_planner_config(_defaults(parameters.WALK_PLANNER_PARAMETERS))
    assert planner.mpc == ROBOT_GAIT
    assert planner.limits == CommandLimits()
    assert planner.feedback == StateFeedbackConfig()
    legs = parameters.leg_ik_config(_defaults(parameters.LEG_IK_PARAMETERS)).controller
    assert legs == LegControllerConfig(joint_order=LEFT_LEG + RIGHT_LEG,
                                       com_height=ROBOT_GAIT.com_height)
    setup = ControllerSetup()
    assert (setup.mpc, setup.limits, setup.legs) == (planner.mpc, planner.limits, legs)
    assert setup.stance_width == planner.node.stance_width
    assert (setup.feedback_gain, setup.feedback_velocity_gain, setup.measurement_timeout,
            setup.push_threshold or 0.0, setup.push_gain) == (
        planner.feedback.gain, planner.feedback.velocity_gain, planner.feedback.timeout,
        planner.feedback.push_threshold, planner.feedback.push_gain)


@pytest.mark.parametrize('spec', parameters.WALK_PLANNER_PARAMETERS
                         + parameters.LEG_IK_PARAMETERS, ids=lambda s: s.name)
def test_every_parameter_sets_one_field_of_the_type_it_declares(spec):
    import dataclasses
    import typing

    assert spec.owner is not None
    assert spec.field in {field.name for field in dataclasses.fields(spec.owner)}
    hints = typing.get_type_hints(spec.owner)
    annotation = typing.get_origin(hints[spec.field]) or hints[spec.field]
    expected = {float: float, int: int, bool: bool, str: str, tuple: list}[annotation]
    assert type(spec.default) is expected, (spec.name, spec.default, annotation)


def test_a_choice_outside_its_list_is_refused_naming_the_choices():
    from mpc_walking.core.errors import ConfigError

    planner = _defaults(parameters.WALK_PLANNER_PARAMETERS)
    with pytest.raises(ConfigError, match="method = 'qpoases'.*active_set"):
        parameters.walk_planner_config({**planner, 'solver_method': 'qpoases'})
    leg_ik = _defaults(parameters.LEG_IK_PARAMETERS)
    with pytest.raises(ConfigError, match='command_type.*forward_position'):
        parameters.leg_ik_config({**leg_ik, 'command_type': 'effort'})
    (spec,) = [s for s in parameters.LEG_IK_PARAMETERS if s.name == 'command_type']
    assert spec.descriptor().additional_constraints == (
        'one of: joint_trajectory, forward_position')


def test_switches_and_rates_reach_the_typed_configuration():
    leg_ik = _defaults(parameters.LEG_IK_PARAMETERS)
    config = parameters.leg_ik_config({**leg_ik, 'servo_compensation': False,
                                       'servo_rate_hz': 100.0, 'balance_tilt_gain': 0.5})
    assert config.controller.servo is None
    assert config.controller.supervisor.period == pytest.approx(0.01)
    assert config.controller.balance is not None and config.controller.balance.tilt_gain == 0.5
    planner = _defaults(parameters.WALK_PLANNER_PARAMETERS)
    config = parameters.walk_planner_config({**planner, 'feedback_gain': 0.5,
                                             'cmd_vel_timeout': 0.25})
    assert config.feedback.gain == 0.5 and config.limits.timeout == 0.25


def test_any_step_duration_that_is_a_multiple_of_the_sample_period_starts():
    from mpc_walking.ros import parameters
    values = _defaults(parameters.WALK_PLANNER_PARAMETERS)
    for step, horizon in ((0.7, 35), (0.8, 32), (0.5, 30), (0.3, 30)):
        config = parameters.mpc_config({**values, 'step_duration': step})
        assert config.horizon_samples == horizon
        assert config.horizon_samples % config.samples_per_step == 0


def test_typos_and_a_params_file_for_another_node_are_reported(tmp_path):
    from mpc_walking.harness.ros_graph import RosHarness
    from mpc_walking.ros.parameter_report import report
    from mpc_walking.ros.walk_planner_node import WalkPlannerNode

    wrong_key = tmp_path / 'wrong.yaml'
    wrong_key.write_text('walk_planer:\n  ros__parameters:\n    max_forward: 0.1\n')
    right_key = tmp_path / 'right.yaml'
    right_key.write_text('/**:\n  ros__parameters:\n    max_forward: 0.1\n')
    ros = RosHarness(WalkPlannerNode, max_foward=0.1)
    try:
        warnings = report(ros.node, ['--ros-args', '--params-file', str(wrong_key),
                                     '--params-file', str(right_key)])
    finally:
        ros.close()
    assert len(warnings) == 2
    assert '"max_foward"' in warnings[0] and 'did you mean "max_forward"' in warnings[0]
    assert str(wrong_key) in warnings[1] and '"walk_planer" for "walk_planner"' in warnings[1]


@pytest.mark.parametrize('frame', ['', ' odom', '/odom', 'my frame'])
def test_an_invalid_world_frame_is_refused(frame):
    from mpc_walking.core.errors import ConfigError

    values = _defaults(parameters.WALK_PLANNER_PARAMETERS)
    with pytest.raises(ConfigError, match='world_frame'):
        parameters.walk_planner_config({**values, 'world_frame': frame})


def test_a_horizon_this_machine_cannot_plan_in_time_is_refused():
    from mpc_walking.core.errors import ConfigError
    from mpc_walking.core.planning.config import ROBOT_GAIT
    from mpc_walking.core.planning.cycle_budget import (
        CycleBudgetError,
        median_cycle_time,
        require_cycle_budget,
    )

    median = median_cycle_time(ROBOT_GAIT, 0.1)
    assert require_cycle_budget(ROBOT_GAIT, 0.1, budget=1.0) > 0.0
    # A budget below the measured time stands in for a horizon too long for the machine.
    with pytest.raises(ConfigError, match='horizon_samples.*a cycle takes') as refused:
        require_cycle_budget(ROBOT_GAIT, 0.1, budget=0.01 * median / ROBOT_GAIT.sample_period)
    # The measured time travels with the error (the fault battery judges by it).
    assert isinstance(refused.value, CycleBudgetError)
    assert refused.value.cycle_time > 0.01 * median


def test_a_tools_override_is_typed_like_the_declared_parameter_or_refused():
    from mpc_walking.core.errors import ConfigError

    assert parameters.parse_override('leg_ik:com_gain:=0.1') == ('leg_ik', 'com_gain', 0.1)
    assert parameters.parse_override('walk_planner:state_feedback:=false') == (
        'walk_planner', 'state_feedback', False)
    assert parameters.parse_override('walk_planner:horizon_samples:=40') == (
        'walk_planner', 'horizon_samples', 40)
    for text in ('leg_ik:com_gian:=0.1', 'mujoco_sim:friction:=0.5', 'leg_ik:com_gain=0.1',
                 'walk_planner:state_feedback:=0.3', 'walk_planner:horizon_samples:=4.5',
                 'leg_ik:joint_order:=a'):
        with pytest.raises(ConfigError):
            parameters.parse_override(text)

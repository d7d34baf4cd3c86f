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


def test_defaults_build_valid_core_configurations():
    values = {s.name: s.default for s in parameters.WALK_PLANNER_PARAMETERS}
    assert parameters.mpc_config(values).horizon_samples == 30
    assert parameters.command_limits(values).timeout == 0.5


def test_any_step_duration_that_is_a_multiple_of_the_sample_period_starts():
    from mpc_walking.ros import parameters
    values = {spec.name: spec.default for spec in parameters.WALK_PLANNER_PARAMETERS}
    for step, horizon in ((0.7, 35), (0.8, 32), (0.5, 30), (0.3, 30)):
        config = parameters.mpc_config({**values, 'step_duration': step})
        assert config.horizon_samples == horizon
        assert config.horizon_samples % config.samples_per_step == 0

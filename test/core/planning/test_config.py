"""Configuration is validated on construction, with errors naming the field and bound."""

import math

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.planning.config import MpcConfig, SolverConfig
import pytest


def test_defaults_are_the_papers():
    config = MpcConfig()
    assert (config.sample_period, config.horizon_samples, config.com_height) == (0.1, 30, 0.24)
    assert config.samples_per_step == 5
    assert config.footstep_count == 6
    # The paper has no step length limit.
    assert math.isinf(config.max_step_length) and math.isinf(config.max_step_width)


@pytest.mark.parametrize('field, value, bound', [
    ('sample_period', 0.0, '> 0'),
    ('sample_period', -0.1, '> 0'),
    ('com_height', math.nan, 'finite'),
    ('step_duration', math.inf, 'finite'),
    ('foot_length', 0.0, '> 0'),
    ('foot_width', -0.03, '> 0'),
    ('velocity_weight', -1.0, '>= 0'),
    ('jerk_weight', 0.0, '> 0'),
    ('zmp_weight', -1e-6, '> 0'),
    ('foot_separation', -0.1, '>= 0'),
    ('double_support_ratio', 1.0, '[0, 1)'),
    ('step_duration', 0.55, 'multiple of sample_period'),
    ('horizon_samples', 3, '>= samples per step'),
    ('horizon_samples', 32, 'multiple of samples per step'),
    ('mean_velocity_window', 0.25, 'multiple of sample_period'),
    ('mean_velocity_window', 4.0, '<= the horizon'),
    ('max_foot_speed_x', 0.0, '> 0'),
    ('recovery_step_timings', 0, '[1, 100]'),
    ('recovery_step_timings', 2.0, '[1, 100]'),
    ('max_step_length', 0.0, '> 0 (inf: no limit)'),
    ('max_step_length', math.nan, '> 0 (inf: no limit)'),
    ('max_step_width', -0.2, '> 0 (inf: no limit)'),
    ('max_step_width', 0.1, '> foot_separation'),
])
def test_bad_value_raises_naming_field_and_bound(field, value, bound):
    with pytest.raises(ConfigError) as caught:
        MpcConfig(**{field: value})
    assert caught.value.field == field
    assert caught.value.value is value or caught.value.value == value
    assert bound in str(caught.value)


def test_bad_solver_settings_raise():
    with pytest.raises(ConfigError, match='max_iter'):
        SolverConfig(max_iter=0)
    with pytest.raises(ConfigError, match='eps_abs'):
        SolverConfig(eps_abs=-1.0)


def test_with_changes_validates_and_rejects_unknown_fields():
    assert MpcConfig().with_changes(zmp_weight=1e3).zmp_weight == 1e3
    with pytest.raises(ConfigError, match='zmp_weight'):
        MpcConfig().with_changes(zmp_weight=-1.0)
    with pytest.raises(ConfigError, match='not_a_field'):
        MpcConfig().with_changes(not_a_field=1.0)


def test_config_is_frozen():
    with pytest.raises(AttributeError):
        MpcConfig().com_height = 0.3

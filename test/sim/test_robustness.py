"""The randomized-model trials: the draws, the report, and a few short trials in-process."""

from dataclasses import fields

from mpc_walking.core.planning.command_filter import CommandLimits
from mpc_walking.sim import robustness
from mpc_walking.sim.config import SimConfig
import pytest


def test_a_seed_draws_the_same_robot_and_schedule_every_time():
    first, again = robustness.draw(1234), robustness.draw(1234)
    assert first.values == again.values and first.sim == again.sim
    assert first.schedule == again.schedule
    assert robustness.draw(1235).values != first.values


@pytest.mark.parametrize('seed', robustness.TRIAL_SEEDS[:20])
def test_every_drawn_value_is_within_its_range(seed):
    trial = robustness.draw(seed)
    for name, (low, high) in robustness.RANGES.items():
        assert low <= trial.values[name] <= high, name
    for name, options in robustness.CHOICES.items():
        assert trial.values[name] in options, name
    names = {f.name for f in fields(SimConfig)}
    for name in trial.values:
        assert name in names or name in ('torso_com_x', 'torso_com_y', 'solimp_d0')


def test_held_out_seeds_are_apart_from_the_trial_seeds():
    assert not set(robustness.HELD_OUT_SEEDS) & set(robustness.TRIAL_SEEDS)
    assert len(robustness.TRIAL_SEEDS) >= 200


def test_a_schedule_changes_kind_at_every_segment_within_the_command_limits():
    shipped = CommandLimits()
    schedule = robustness.transition_schedule(7)
    names = [segment.name for segment in schedule.segments]
    assert all(a != b for a, b in zip(names, names[1:]))
    for segment in schedule.segments:
        command = segment.command
        assert abs(command.forward) <= shipped.max_forward
        assert abs(command.lateral) <= shipped.max_lateral
        assert abs(command.yaw_rate) <= shipped.max_yaw_rate
    assert max(abs(s.command.forward) for s in schedule.segments) > 0.6 * shipped.max_forward


def test_a_sweep_of_the_command_limits_draws_its_schedules_over_them():
    wider = CommandLimits(max_forward=0.3, max_lateral=0.15, max_yaw_rate=0.6)
    shipped, widened = robustness.draw(1000), robustness.draw(1000, limits=wider)
    assert widened.values == shipped.values
    pairs = list(zip(shipped.schedule.segments, widened.schedule.segments))
    assert pairs and all(a.name == b.name for a, b in pairs)
    assert any(abs(b.command.forward) > CommandLimits().max_forward for _, b in pairs)


def test_the_extremes_set_each_parameter_alone_to_each_end():
    ends = robustness.extremes(duration=10.0)
    varied = {(name, value) for trial in ends for name, value in trial.values.items()}
    assert all(len(trial.values) == 1 for trial in ends)
    for name, (low, high) in robustness.RANGES.items():
        assert (name, low) in varied and (name, high) in varied
    assert len(ends) == 2 * len(varied)


def test_parameters_put_back_to_nominal_leave_the_rest_of_the_draw():
    trial = robustness.draw(1007)
    names = robustness.nominal_names(['servo', 'gyro_bias'])
    assert names == (*robustness.GROUPS['servo'], 'gyro_bias')
    kept = robustness.with_nominal(trial, names)
    nominal = SimConfig()
    assert kept.schedule == trial.schedule and kept.seed == trial.seed
    assert kept.sim.servo_gain_scale == nominal.servo_gain_scale
    assert kept.sim.encoder_ticks == nominal.encoder_ticks
    assert kept.sim.gyro_bias == nominal.gyro_bias
    assert kept.sim.command_latency == trial.sim.command_latency != nominal.command_latency
    assert set(trial.values) - set(kept.values) == set(names)
    with pytest.raises(ValueError, match='neither a drawn parameter nor a group'):
        robustness.nominal_names(['servo_gain'])


def test_the_wilson_interval_brackets_the_rate():
    low, high = robustness.wilson_interval(2, 200)
    assert low < 0.01 < high < 0.04
    assert robustness.wilson_interval(0, 30)[0] == 0.0


def test_a_short_trial_of_a_mild_draw_walks_and_is_reported():
    mild = {'servo_gain_scale': 1.1, 'command_latency': 0.002, 'friction': 0.8,
            'contact_condim': 3}
    trial = robustness.Draw(5, mild, robustness.sim_config(mild, 5),
                            robustness.transition_schedule(5, 8.0))
    outcome = robustness.run(trial)
    assert outcome.fell_at is None
    assert outcome.unsafe_commands == 0 and outcome.pushes_detected == 0
    lines = robustness.report([outcome])
    assert lines[0].startswith('falls: 0 of 1')
    assert any('servo_gain_scale' in line and ': 0/1' in line for line in lines)


def test_a_controller_override_names_a_field_or_fails():
    setup = robustness.controller_setup((('legs.com_gain', 0.1),))
    assert setup.legs.com_gain == 0.1
    with pytest.raises(ValueError, match='names no field'):
        robustness.controller_setup((('legs.no_such_gain', 0.1),))


def test_sweep_arguments_are_parsed_and_checked():
    assert robustness.parse_overrides(['legs.com_gain=0.1', 'feedback_gain=0']) == (
        ('legs.com_gain', 0.1), ('feedback_gain', 0.0))
    for bad in ('legs.com_gain', 'legs.com_gain=x', 'legs.no_such_gain=1'):
        with pytest.raises(ValueError):
            robustness.parse_overrides([bad])


def test_the_damping_ratio_rows_rank_the_robots_by_their_servos():
    assert robustness.servo_damping_ratio(SimConfig()) == pytest.approx(0.556, abs=1e-3)
    soft = SimConfig(servo_damping_scale=0.5)
    assert robustness.servo_damping_ratio(soft) == pytest.approx(0.278, abs=1e-3)
    trials = [robustness.draw(seed) for seed in robustness.TRIAL_SEEDS[:10]]
    ranked = sorted(trials, key=lambda t: robustness.servo_damping_ratio(t.sim))
    # The two least damped fall, nothing else: all falls in the first fifth.
    outcomes = [robustness.Outcome(t, 5.0 if t in ranked[:2] else None, 0.0, 0.0, 0.0, 0.0,
                                   0, 0) for t in trials]
    rows = robustness.fall_rates_by_damping_ratio(outcomes)
    assert [(falls, runs) for _, falls, runs in rows] == [(2, 2), (0, 2), (0, 2), (0, 2),
                                                          (0, 2)]
    assert 'servo damping ratio' in robustness.report(outcomes)[-1]

"""The paper's four experiments, closed loop: invariants and the reported behaviour."""

import json
import math

from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.tools import experiments
from mpc_walking.tools.analysis import (
    foot_separation_margins,
    PAPER_EXPERIMENTS,
    simulate,
    walk_metrics,
)
import numpy as np
import pytest

TOLERANCE = 1e-6


def _run(experiment, window=0.0, iterations=100):
    config = MpcConfig(zmp_weight=experiment.zmp_weight, mean_velocity_window=window)
    walk = simulate(config, experiment.command, iterations)
    return walk, walk_metrics(walk, experiment.number)


@pytest.fixture(scope='module')
def results():
    return {e.number: _run(e) for e in PAPER_EXPERIMENTS}


@pytest.mark.parametrize('experiment_id', [1, 2, 3, 4])
def test_executed_trajectory_respects_every_constraint(results, experiment_id):
    walk, metrics = results[experiment_id]
    for polygon, zmp in zip(walk.polygon, walk.zmp):
        assert polygon.distance_outside(zmp) <= TOLERANCE
    assert len(walk.landings) >= 18
    for margin in foot_separation_margins(walk):
        assert margin >= -TOLERANCE
    assert max(walk.reach_violation) <= TOLERANCE
    assert metrics['fallback_plans'] == 0


def test_experiment_1_tracks_forward_speed(results):
    vx, vy = results[1][1]['mean_velocity_mps']
    assert abs(vx - 0.2) <= 0.02 * 0.2
    assert abs(vy) < 0.01
    assert results[1][1]['zmp_edge_fraction'] > 0.8


def test_experiment_2_keeps_zmp_near_foot_centres(results):
    assert results[2][1]['mean_zmp_offset_ratio'] * 5 <= results[1][1]['mean_zmp_offset_ratio']


def test_experiment_3_lateral_speed_needs_mean_velocity_tracking(results):
    instantaneous = results[3][1]['mean_velocity_mps'][1]
    _, averaged = _run(PAPER_EXPERIMENTS[2], window=1.0)
    assert abs(averaged['mean_velocity_mps'][1] + 0.2) <= 0.05 * 0.2
    assert abs(averaged['mean_velocity_mps'][0] - 0.1) <= 0.05 * 0.1
    assert instantaneous > -0.15
    assert averaged['max_zmp_violation_m'] <= TOLERANCE


def test_experiment_4_turns_to_100_degrees_in_10_s(results):
    assert math.degrees(results[4][1]['final_yaw_rad']) == pytest.approx(100.0, abs=2.0)
    assert results[4][1]['mean_velocity_mps'][0] == pytest.approx(0.2, abs=0.01)


def test_experiments_command_writes_figures_and_metrics(tmp_path, capsys):
    assert experiments.main(['--out', str(tmp_path), '--iterations', '30']) == 0
    data = json.loads((tmp_path / 'metrics.json').read_text())
    ids = [entry['id'] for entry in data['experiments']]
    assert ids == [1, 2, 3, 4]
    for entry in data['experiments']:
        for key in ('max_zmp_violation_m', 'min_foot_separation_margin_m', 'mean_velocity_mps',
                    'zmp_edge_fraction', 'mean_zmp_offset_ratio', 'final_yaw_rad'):
            assert key in entry
        assert set(entry['solve_time_ms']) == {'median', 'p99', 'max'}
    for i in ids:
        assert (tmp_path / f'experiment_{i}.png').stat().st_size > 10_000
        assert (tmp_path / f'experiment_{i}_time.png').stat().st_size > 10_000
    assert 'zmp_viol' in capsys.readouterr().out


def test_experiments_command_rejects_bad_window(tmp_path):
    with pytest.raises(SystemExit):
        experiments.main(['--out', str(tmp_path), '--mean-velocity-window', '0.25'])


def _forward_ripple(walk):
    velocity = np.array([plan.com_velocity[0, 0] for plan in walk.plans[40:]])
    return float(velocity.max() - velocity.min())


def test_experiment_3_with_the_footstep_cost_tracks_sideways_without_ripple():
    # The paper's geometry with the shipped velocity cost (footstep displacements).
    experiment = PAPER_EXPERIMENTS[2]
    config = MpcConfig(zmp_weight=experiment.zmp_weight, footstep_weight=1000.0)
    walk = simulate(config, experiment.command, 100)
    metrics = walk_metrics(walk, 3)
    vx, vy = metrics['mean_velocity_mps']
    assert vy == pytest.approx(-0.2, rel=0.05)
    assert vx == pytest.approx(0.1, rel=0.05)
    averaged = simulate(MpcConfig(zmp_weight=experiment.zmp_weight, mean_velocity_window=1.0),
                        experiment.command, 100)
    # The mean-velocity window's forward speed swings within each gait cycle; this does not.
    assert _forward_ripple(walk) < 0.25 * _forward_ripple(averaged)
    assert metrics['max_zmp_violation_m'] <= TOLERANCE

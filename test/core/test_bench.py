"""The benchmark script runs end to end (its figures are printed, never asserted)."""

from mpc_walking.tools import mpc_bench as bench


def test_bench_runs_and_prints_every_experiment(capsys):
    assert bench.main(['--iterations', '12']) == 0
    out = capsys.readouterr().out
    for number in (1, 2, 3, 4):
        assert f'experiment {number} (12 QPs, n = 72, m = 130)' in out
    assert 'KKT lower bound' in out
    assert 'accuracy vs reference' in out
    assert 'setup + active set' in out and 'setup + proxsuite' in out

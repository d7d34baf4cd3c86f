"""The pushed-cycle bench runs and prints both variants (its times are printed, not asserted)."""

from mpc_walking.tools import pushed_cycle_bench as bench


def test_the_bench_times_both_variants_on_pushed_states(capsys):
    assert bench.main(['--phases', '2']) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith('shares 0.5, 0.25, 0.0') and '6 pushed cycles' in out[0]
    assert out[1].startswith('softened at once') and '6 pushed cycles' in out[1]
    # Without shares nothing is planned from a reduced correction.
    assert 'correction_reduced' not in out[1]

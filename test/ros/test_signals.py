"""SIGINT and SIGTERM at random points of the nodes' cycles: always exit 0, no traceback."""

from mpc_walking.tools.signal_stress import NODES, stress


def test_the_nodes_exit_cleanly_on_signals_at_random_points():
    # The full count (100 per node) is `python -m mpc_walking.tools.signal_stress`.
    runs = stress(list(NODES), count=6, seed=1)
    assert len(runs) == 6 * len(NODES) == 24
    assert [r for r in runs if not r.clean] == []

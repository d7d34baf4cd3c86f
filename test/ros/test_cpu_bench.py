"""The CPU bench runs both nodes as processes, walking; they exit cleanly (figures unasserted)."""

from mpc_walking.tools.cpu_bench import measure


def test_both_node_processes_run_and_stop_cleanly():
    planner, legs = measure(seconds=1.0, servo_rate=200.0)
    # Alive for the measurement: a crashed node would have used no CPU (or exited non-zero).
    assert planner > 0.0 and legs > 0.0

"""
The CPU bench runs both nodes as processes, walking; they exit cleanly.

Its figures (CPU, fallback plans, refused plans) are the bench's to print, not asserted here.
"""

from mpc_walking.tools.cpu_bench import measure


def test_both_node_processes_run_and_stop_cleanly():
    load = measure(seconds=1.0, servo_rate=200.0)
    # Alive for the measurement: a crashed node would have used no CPU (or exited non-zero).
    assert load.planner > 0.0 and load.legs > 0.0
    assert not load.idle


def test_the_idle_nodes_run_beside_them():
    load = measure(seconds=1.0, servo_rate=200.0, idle=True)
    assert set(load.idle) == {'nodes', 'rclpy'} and min(load.idle.values()) > 0.0

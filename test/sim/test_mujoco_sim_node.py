"""The mujoco_sim node with the shipped nodes through ROS: the robot walks on sim time."""

import math

from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.sim.metrics import evaluate
from mpc_walking.sim.ros_loop import run_physics_loop, walk_log
from mpc_walking.sim.schedule import constant
import pytest


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    schedule = constant(VelocityCommand(0.1, 0.0, 0.0), 7.0)
    bag = tmp_path_factory.mktemp('bag') / 'physics.mcap'
    result = run_physics_loop(schedule, bag=bag)
    return result, schedule, bag


def test_the_shipped_nodes_walk_the_simulated_robot(run):
    result, schedule, _ = run
    assert result.fell_at is None
    metrics = evaluate(walk_log(result, schedule), schedule)
    walking = metrics.segments[-1]
    assert walking.measured[0] == pytest.approx(0.1, rel=0.2)
    assert result.diagnostics[-1][1]['state_feedback'] == 'ok'
    assert result.diagnostics[-1][1]['fallback_plans'] == '0'


def test_the_bag_holds_the_simulators_topics(run):
    from mpc_walking.bag.mcap_bag import bag_topics
    _, _, bag = run
    topics = bag_topics(bag)
    for name in ('joint_states', 'imu/data', 'sim/ground_truth', 'joint_trajectory',
                 'walk/com_trajectory', 'cmd_vel'):
        assert any(t.strip('/') == name for t in topics), name


def test_the_simulated_time_is_the_clock(run):
    result, schedule, _ = run
    times = [t for t, _ in result.truth]
    assert times[-1] == pytest.approx(schedule.duration, abs=0.01)
    steps = [b - a for a, b in zip(times, times[1:])]
    assert max(steps) == pytest.approx(0.005, abs=1e-6)
    assert not any(math.isnan(t) for t in times)


def test_a_drawn_robot_is_built_from_the_nodes_parameters():
    # Every variation of the randomized trials is a mujoco_sim parameter: a trial through
    # the node processes can run the robot the in-process trial ran.
    import time as clock

    from mpc_walking.sim import robustness
    from mpc_walking.sim.mujoco_sim_node import MujocoSimNode
    import rclpy
    from rclpy.parameter import Parameter

    drawn = robustness.draw(1000).sim
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(clock.monotonic_ns()) % 90 + 5)
    overrides = [Parameter(name, value=list(value) if isinstance(value, tuple) else value)
                 for name, value in vars(drawn).items()
                 if name not in ('timestep', 'servo_kp', 'servo_damping', 'accel_bias')]
    try:
        node = MujocoSimNode(context=context, parameter_overrides=overrides)
        assert node.config == drawn
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)

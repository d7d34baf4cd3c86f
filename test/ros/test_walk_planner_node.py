"""The walk_planner node in-process: commands in, plans out, and bad input handled."""

import math

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Twist, TwistStamped, Vector3
from mpc_walking.core.planning.command_filter import CommandLimits
from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.harness.plan_checks import (
    diagnostic_values,
    lipm_residual,
    min_separation_margin,
    zmp_violation,
)
from mpc_walking.harness.ros_graph import RosHarness
from mpc_walking.ros.conversions import trajectory_from_msgs
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter

CONFIG = ROBOT_GAIT   # the node's defaults


def twist(x=0.0, y=0.0, yaw=0.0):
    return Twist(linear=Vector3(x=float(x), y=float(y)), angular=Vector3(z=float(yaw)))


@pytest.fixture
def ros():
    harness = RosHarness(WalkPlannerNode)
    harness.listen_to_plans()
    yield harness
    harness.close()


def _trajectory(ros, index=-1):
    return ros.trajectory(index)


def _mode(ros, index=-1):
    return diagnostic_values(ros.received['/diagnostics'][index])['mode']


def test_stands_still_without_command(ros):
    ros.tick(5)
    assert _mode(ros) == 'standing'
    trajectory = _trajectory(ros)
    assert not trajectory.steps
    np.testing.assert_allclose(trajectory.com_velocity, 0.0, atol=1e-9)


def test_twist_yields_a_walking_plan_within_two_cycles(ros):
    ros.tick(2)
    ros.send(twist(0.2))
    ros.tick(2)
    assert _mode(ros) in ('starting', 'walking')
    trajectory = _trajectory(ros)
    assert len(trajectory.steps) >= 5
    assert len(trajectory.sample_times) == 31
    np.testing.assert_allclose(np.diff(trajectory.sample_times), 0.1, atol=1e-9)
    assert np.all(trajectory.com_position[:, 2] == pytest.approx(CONFIG.com_height))


def test_omnidirectional_sequence_keeps_every_published_invariant(ros):
    sequence = [twist(0.1), twist(0.0, 0.05), twist(0.0, 0.0, 0.4), twist(-0.1), twist()]
    for command in sequence:
        for _ in range(25):
            ros.send(command)
            ros.tick()
    ros.tick(40)
    ros.spin_until(lambda: len(ros.received['walk/footsteps']) == len(ros.received['/diagnostics'])
                   == len(ros.received['walk/com_trajectory']))
    coms, feet = ros.received['walk/com_trajectory'], ros.received['walk/footsteps']
    diagnostics = ros.received['/diagnostics']
    pairs = list(zip(coms, feet, diagnostics))
    assert len(pairs) >= 160
    modes = set()
    for com_msg, foot_msg, diag in pairs:
        assert com_msg.header.stamp == foot_msg.header.stamp == diag.header.stamp
        mode = diagnostic_values(diag)['mode']
        modes.add(mode)
        trajectory = trajectory_from_msgs(com_msg, foot_msg)
        assert trajectory.mode(trajectory.start).value == mode
        assert zmp_violation(trajectory, CONFIG.foot_length, CONFIG.foot_width) <= 1e-6
        assert min_separation_margin(trajectory, CONFIG.foot_separation) >= -1e-6
        assert lipm_residual(trajectory, CONFIG.com_height, CONFIG.gravity) <= 1e-9
    assert modes == {'standing', 'starting', 'walking'}
    assert _mode(ros) == 'standing'
    last = _trajectory(ros)
    np.testing.assert_allclose(last.com_velocity, 0.0, atol=1e-6)
    first = _trajectory(ros, 0).com_position[0]
    # It walked: 2.5 s forward and back at 0.1 m/s and 2.5 s sideways at 0.05 m/s.
    assert np.linalg.norm(last.com_position[0, :2] - first[:2]) > 0.08


def test_stale_cmd_vel_brings_the_robot_to_rest(ros):
    ros.send(twist(0.2))
    ros.tick(10)
    assert _mode(ros) == 'walking'
    ros.tick(60)
    values = diagnostic_values(ros.received['/diagnostics'][-1])
    assert values['command_stale'] == 'true'
    assert values['mode'] == 'standing'
    np.testing.assert_allclose(_trajectory(ros).com_velocity, 0.0, atol=1e-6)


def test_non_finite_commands_change_nothing(ros):
    ros.send(twist(0.1))
    ros.tick(3)
    for bad in (twist(math.nan), twist(0.0, math.inf), twist(0.0, 0.0, -math.inf)):
        ros.send(bad)
        ros.tick()
    ros.tick()
    values = diagnostic_values(ros.received['/diagnostics'][-1])
    assert values['rejected_commands'] == '3'
    assert values['commanded_velocity'].split()[0] == '0.100'
    for msg in ros.received['walk/com_trajectory'] + ros.received['walk/footsteps']:
        for point in msg.points:
            for transform in point.transforms:
                t, q = transform.translation, transform.rotation
                assert np.all(np.isfinite([t.x, t.y, t.z, q.x, q.y, q.z, q.w]))


def test_excessive_command_is_clamped_to_the_limits(ros):
    ros.send(twist(50.0, -50.0, 50.0))
    ros.tick(3)
    values = diagnostic_values(ros.received['/diagnostics'][-1])
    assert values['clamped_commands'] == '1'
    limits = CommandLimits()
    assert values['achievable_velocity'] == (f'{limits.max_forward:.3f} {-limits.max_lateral:.3f} '
                                             f'{limits.max_yaw_rate:.3f}')


def test_parameters_are_validated_and_applied_at_the_next_cycle(ros):
    node = ros.node
    rejected = node.set_parameters([
        Parameter('zmp_weight', value=-1.0),          # below the declared range
        Parameter('horizon_samples', value=20),       # read-only
        Parameter('dead_band_linear', value=0.4),     # in range, but above max_forward
    ])
    assert [r.successful for r in rejected] == [False, False, False]
    assert 'max_forward' in rejected[2].reason
    accepted = node.set_parameters([Parameter('zmp_weight', value=1e3)])
    assert accepted[0].successful
    assert node.planner.config.zmp_weight == ROBOT_GAIT.zmp_weight
    ros.tick()
    assert node.planner.config.zmp_weight == 1e3


def test_infeasible_problem_still_publishes_a_valid_plan():
    # Feet start 0.1 m apart, must be 1 m apart and may move 1 mm/s: infeasible.
    ros = RosHarness(WalkPlannerNode, foot_separation=1.0, max_step_width=1.5,
                     max_foot_speed_x=1e-3, max_foot_speed_y=1e-3, stance_width=0.1)
    try:
        ros.listen_to_plans()
        ros.send(twist(0.2))
        ros.tick(15)
        values = diagnostic_values(ros.received['/diagnostics'][-1])
        assert int(values['fallback_plans']) > 0
        statuses = {diagnostic_values(d)['plan_status'] for d in ros.received['/diagnostics']}
        assert 'softened' in statuses
        # Every cycle reuses the previous plan: the node cannot do its job.
        (status,) = ros.received['/diagnostics'][-1].status
        assert status.level == DiagnosticStatus.ERROR and 'QP failing' in status.message
        for index in range(len(ros.received['walk/footsteps'])):
            trajectory = _trajectory(ros, index)
            assert np.all(np.isfinite(trajectory.com_position))
            assert np.all(np.isfinite(trajectory.zmp))
    finally:
        ros.close()


def test_stamped_commands():
    from geometry_msgs.msg import TwistStamped

    ros = RosHarness(WalkPlannerNode, cmd_vel_type=TwistStamped, cmd_vel_stamped=True)
    try:
        ros.listen_to_plans()
        ros.send(TwistStamped(twist=twist(0.2)))
        ros.tick(3)
        assert _mode(ros) in ('starting', 'walking')
    finally:
        ros.close()


def test_state_feedback_without_measurements_falls_back_with_a_warning():
    ros = RosHarness(WalkPlannerNode, state_feedback=True)
    try:
        ros.listen_to_plans()
        ros.send(twist(0.1))
        ros.tick(5)
        values = diagnostic_values(ros.received['/diagnostics'][-1])
        assert values['state_feedback'] == 'no measurements: prediction only'
        assert int(values['stale_measurements']) >= 5
        level = ros.received['/diagnostics'][-1].status[0].level
        assert level == b'\x01'
    finally:
        ros.close()


def test_state_feedback_with_measurements_corrects_the_state():
    from mpc_walking.harness.ros_graph import sim_time_override
    from mpc_walking.ros.leg_ik_node import LegIkNode
    from sensor_msgs.msg import Imu, JointState
    from trajectory_msgs.msg import JointTrajectory

    ros = RosHarness(WalkPlannerNode, state_feedback=True, feedback_gain=0.5)
    leg_ik = LegIkNode(context=ros.context, parameter_overrides=sim_time_override(
        startup_ramp_time=0.0, startup_wait=0.0))
    ros.executor.add_node(leg_ik)
    try:
        ros.listen_to_plans()
        commands = ros.listen('joint_trajectory', JointTrajectory)
        states = ros.helper.create_publisher(JointState, 'joint_states', 10)
        imu = ros.helper.create_publisher(Imu, 'imu/data', 10)
        ros.spin_for(0.3)
        for _ in range(10):
            ros.tick(count=20, period=0.005, topic='joint_trajectory')
            last = commands[-1]
            # A kinematic robot: the joints are where they were commanded, torso upright.
            states.publish(JointState(name=last.joint_names,
                                      position=list(last.points[0].positions)))
            msg = Imu()
            msg.orientation.w = 1.0
            imu.publish(msg)
            ros.spin_for(0.02)
        planner = [d for d in ros.received['/diagnostics'] if d.status[0].name.endswith('MPC')]
        assert diagnostic_values(planner[-1])['state_feedback'] == 'ok'
        # Standing over the middle of the feet, measured and predicted agree.
        assert abs(_trajectory(ros).com_position[0, 1]) < 0.01
    finally:
        ros.executor.remove_node(leg_ik)
        leg_ik.destroy_node()
        ros.close()


def test_a_backward_clock_jump_keeps_the_command_timeout(ros):
    # A simulator reset or a bag replayed again: /clock goes back while walking.
    for _ in range(10):
        ros.send(twist(0.2))
        ros.tick()
    assert _mode(ros) == 'walking'
    ros.sim_time -= 1.9
    ros.publish_clock()   # the timer restarts one period after the jump
    ros.spin_for(0.1)
    ros.tick(2)
    values = diagnostic_values(ros.received['/diagnostics'][-1])
    assert values['command_stale'] == 'false'   # 0.3 s old on the node's timeline
    ros.tick(5)
    assert diagnostic_values(ros.received['/diagnostics'][-1])['command_stale'] == 'true'
    ros.tick(40)
    assert _mode(ros) == 'standing'


def _status(ros):
    (status,) = ros.received['/diagnostics'][-1].status
    return status


@pytest.fixture
def without_feedback():
    harness = RosHarness(WalkPlannerNode, state_feedback=False)
    harness.listen_to_plans()
    yield harness
    harness.close()


def test_diagnostics_warn_on_rejected_and_clamped_commands_then_recover(without_feedback):
    ros = without_feedback
    ros.tick(3)
    assert _status(ros).level == DiagnosticStatus.OK
    assert _status(ros).name == '/walk_planner: MPC'
    assert _status(ros).hardware_id == '/walk_planner'
    for _ in range(5):
        ros.send(twist(math.nan))
        ros.tick()
    assert _status(ros).level == DiagnosticStatus.WARN
    assert 'rejected' in _status(ros).message
    ros.send(twist(5.0))
    ros.tick(2)
    assert 'clamped' in _status(ros).message
    ros.tick(25)   # the window has passed, the stale command is no fault
    assert _status(ros).level == DiagnosticStatus.OK


def test_a_second_plan_publisher_and_a_mistyped_cmd_vel_are_reported(ros):
    from mpc_walking.ros import qos
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    ros.helper.create_publisher(MultiDOFJointTrajectory, 'walk/com_trajectory', qos.PLAN)
    # Another process (one process's nodes share a DDS participant: one type per topic).
    other = rclpy.Context()
    rclpy.init(context=other, domain_id=ros.context.get_domain_id())
    try:
        teleop = rclpy.create_node('teleop', context=other)
        teleop.create_publisher(TwistStamped, 'cmd_vel', qos.COMMAND)
        # Discovery across processes takes its time on a loaded machine: wait for it.
        assert ros.spin_until(lambda: any(
            info.node_name == 'teleop'
            for info in ros.node.get_publishers_info_by_topic('/cmd_vel')), timeout=20.0)
        ros.tick(12)   # the graph is checked once per second
        message = _status(ros).message
        assert _status(ros).level == DiagnosticStatus.WARN
        assert '2 publishers on /walk/com_trajectory' in message
        assert '/teleop publishes geometry_msgs/msg/TwistStamped on /cmd_vel' in message
    finally:
        teleop.destroy_node()
        rclpy.try_shutdown(context=other)


def test_looking_for_pushes_between_samples_keeps_one_plan_per_sample():
    ros = RosHarness(WalkPlannerNode, replan_rate=50.0, push_threshold=0.02)
    try:
        ros.listen_to_plans()
        ros.sync_clock()
        ros.send(twist(0.1))
        plans = ros.received['walk/com_trajectory']

        def run(ticks):
            for _ in range(ticks):
                ticks = ros.node.counters.ticks
                ros.sim_time += 0.02
                ros.publish_clock()
                assert ros.spin_until(lambda t=ticks: ros.node.counters.ticks != t)

        run(10)
        before = len(plans)
        # Undisturbed (no measurements here: nothing to see), the ticks between the
        # samples publish nothing: 5 ticks of 20 ms per plan.
        run(50)
        assert before > 0
        assert ros.spin_until(lambda: len(plans) - before == 10)
        # The planner's own clock stepped once per plan, by a sample.
        assert ros.node.planner.state.time == pytest.approx(
            ROBOT_GAIT.sample_period * ros.node.counters.cycles)
    finally:
        ros.close()


def test_markers_are_built_only_for_a_subscriber(monkeypatch):
    from mpc_walking.ros import walk_planner_node
    built = []
    original = walk_planner_node.markers_msg
    monkeypatch.setattr(walk_planner_node, 'markers_msg',
                        lambda *args: built.append(1) or original(*args))
    harness = RosHarness(WalkPlannerNode)
    try:
        harness.listen('walk/com_trajectory', walk_planner_node.MultiDOFJointTrajectory)
        harness.wait_for_subscribers('walk/com_trajectory')
        harness.tick(5)
        assert not built
        markers = harness.listen('walk/markers', walk_planner_node.MarkerArray)
        assert harness.spin_until(lambda: harness.node.count_subscribers('walk/markers'))
        harness.tick(5)
        assert built and harness.spin_until(lambda: markers)
    finally:
        harness.close()

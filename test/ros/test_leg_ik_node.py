"""The leg_ik node in-process, fed by the walk_planner node: commands at rate, in limits."""

from pathlib import Path

from geometry_msgs.msg import Twist, Vector3
from mpc_walking.core.legs.supervisor import COMMAND_RATE_FACTOR, ServoState
from mpc_walking.harness.ros_graph import RosHarness, sim_time_override
from mpc_walking.ros.leg_ik_node import LegIkNode
from mpc_walking.ros.robot_description import robot_description_path
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
import numpy as np
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, MultiDOFJointTrajectory
import yaml

from .test_parameters import CONFIG


def _limits(node):
    limiter = node.supervisor.limiter
    return limiter.lower, limiter.upper, limiter.velocity


@pytest.fixture
def walking():
    ros = RosHarness(WalkPlannerNode)
    leg_ik = LegIkNode(context=ros.context, parameter_overrides=sim_time_override(
        startup_ramp_time=0.2, startup_wait=0.0))
    ros.executor.add_node(leg_ik)
    ros.listen_to_plans()
    commands = ros.listen('joint_trajectory', JointTrajectory)
    yield ros, leg_ik, commands
    ros.executor.remove_node(leg_ik)
    leg_ik.destroy_node()
    ros.close()


def test_commands_follow_the_plan_at_rate_within_limits(walking):
    ros, leg_ik, commands = walking
    lower, upper, velocity = _limits(leg_ik)
    ros.tick(count=60, period=0.005, topic='joint_trajectory')  # ramp into standing
    ros.cmd_pub.publish(Twist(linear=Vector3(x=0.15), angular=Vector3(z=0.3)))
    ros.tick(count=400, period=0.005, topic='joint_trajectory')
    assert len(commands) >= 460
    previous = None
    for msg in commands:
        (point,) = msg.points
        q = np.array(point.positions)
        assert np.all(np.isfinite(q)) and np.all(np.isfinite(point.velocities))
        assert np.all(q >= lower - 1e-12) and np.all(q <= upper + 1e-12)
        assert np.all(np.abs(point.velocities) <= velocity + 1e-9)
        if previous is not None:
            # Commands lead the targets (servo compensation), within a bounded rate.
            assert np.all(np.abs(q - previous) <= COMMAND_RATE_FACTOR * velocity * 0.005 + 1e-9)
        previous = q
    # It walked: the knees and hips moved well beyond the standing pose's noise.
    positions = np.array([m.points[0].positions for m in commands[100:]])
    assert np.ptp(positions, axis=0).max() > 0.1
    assert leg_ik.rejected_plans == 0


def test_malformed_plans_are_rejected(walking):
    ros, leg_ik, commands = walking
    bad = ros.helper.create_publisher(MultiDOFJointTrajectory, 'walk/footsteps', 10)
    ros.spin_for(0.2)
    bad.publish(MultiDOFJointTrajectory(joint_names=['nose', 'tail']))
    bad.publish(MultiDOFJointTrajectory(joint_names=['left_foot', 'right_foot']))
    ros.tick(count=5, period=0.005, topic='joint_trajectory')
    assert leg_ik.rejected_plans >= 2
    assert all(np.all(np.isfinite(m.points[0].positions)) for m in commands)


def test_startup_ramps_from_the_measured_joint_state_without_a_jump():
    # Without the servo compensation the command is the supervisor's target itself.
    ros = RosHarness(LegIkNode, startup_ramp_time=0.5, startup_wait=1.0,
                     command_type='forward_position', servo_compensation=False)
    try:
        commands = ros.listen('forward_position_controller/commands', Float64MultiArray)
        joints = ros.node.joint_order
        states = ros.helper.create_publisher(JointState, 'joint_states', 10)
        ros.spin_for(0.3)
        measured = np.full(len(joints), 0.05)
        states.publish(JointState(name=list(joints), position=measured.tolist()))
        ros.spin_for(0.1)
        ros.tick(count=150, period=0.005, topic='forward_position_controller/commands')
        first = np.array(commands[0].data)
        assert np.abs(first - measured).max() <= 5.0 * 0.005 + 1e-9
        last = np.array(commands[-1].data)
        np.testing.assert_allclose(last, ros.node.supervisor.standing, atol=1e-9)
    finally:
        ros.close()


def test_joint_state_velocities_are_taken_only_whole_and_finite():
    ros = RosHarness(LegIkNode, startup_wait=0.0, command_type='forward_position')
    try:
        commands = ros.listen('forward_position_controller/commands', Float64MultiArray)
        joints = list(ros.node.joint_order)
        states = ros.helper.create_publisher(JointState, 'joint_states', 10)
        position = [0.0] * len(joints)

        def received(velocity):
            states.publish(JointState(name=joints, position=position, velocity=velocity))
            ros.spin_for(0.1)
            return ros.node._measured, ros.node._measured_velocity

        measured, velocity = received([0.5] * len(joints))
        assert measured is not None
        np.testing.assert_allclose(velocity, 0.5)
        bad = [0.5] * len(joints)
        bad[3] = float('nan')
        for partial_or_bad in (bad, [0.5] * 3, []):
            measured, velocity = received(partial_or_bad)
            assert measured is not None and velocity is None
        ros.tick(count=3, period=0.005, topic='forward_position_controller/commands')
        assert commands and np.all(np.isfinite(commands[-1].data))
    finally:
        ros.close()


def test_a_switch_to_sim_time_after_start_up_still_completes_the_ramp():
    # Started on the wall clock, then put on sim time: the clock jumps back by decades.
    def wall_clock_leg_ik(context, parameter_overrides):
        return LegIkNode(context=context, parameter_overrides=[
            Parameter('startup_ramp_time', value=0.5), Parameter('startup_wait', value=0.0),
            Parameter('command_type', value='forward_position'),
            Parameter('robot_description_file', value=str(robot_description_path('')))])

    ros = RosHarness(wall_clock_leg_ik)
    try:
        commands = ros.listen('forward_position_controller/commands', Float64MultiArray)
        ros.spin_until(lambda: len(commands) > 5)
        assert ros.node.supervisor.state is ServoState.RAMPING
        ros.node.set_parameters([Parameter('use_sim_time', value=True)])
        ros.tick(count=150, period=0.005, topic='forward_position_controller/commands')
        assert ros.node.supervisor.state is ServoState.STANDING
        assert np.all(np.isfinite(commands[-1].data))
    finally:
        ros.close()


def test_nothing_is_commanded_before_the_sim_clock_starts():
    ros = RosHarness(LegIkNode, startup_wait=0.0, command_type='forward_position')
    try:
        commands = ros.listen('forward_position_controller/commands', Float64MultiArray)
        ros.spin_for(0.3)   # the node's clock reads 0 until the first /clock
        assert commands == []
        ros.tick(count=3, period=0.005, topic='forward_position_controller/commands')
        assert ros.node.supervisor.state is ServoState.RAMPING
    finally:
        ros.close()


def test_leg_ik_yaml_equals_the_declared_defaults():
    from mpc_walking.ros import parameters

    shipped = yaml.safe_load((CONFIG / 'leg_ik.yaml').read_text())['leg_ik']['ros__parameters']
    assert shipped == {spec.name: spec.default for spec in parameters.LEG_IK_PARAMETERS}
    assert Path(CONFIG).is_dir()

"""The interfaces a robot stack plugs into: walk/state, walk/enable, walk/stop, e-stop."""

from geometry_msgs.msg import Twist, Vector3
from mpc_walking.core.legs.leg_controller import LEFT_LEG, RIGHT_LEG
from mpc_walking.harness.ros_graph import RosHarness
from mpc_walking.ros import qos
from mpc_walking.ros.leg_ik_node import LegIkNode
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Bool, Float64MultiArray, String
from std_srvs.srv import SetBool, Trigger
import yaml


def _call(ros, service_type, name, request):
    client = ros.helper.create_client(service_type, name)
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(request)
    assert ros.spin_until(future.done)
    return future.result()


def _state(ros):
    return yaml.safe_load(ros.received['walk/state'][-1].data)


@pytest.fixture
def planner():
    ros = RosHarness(WalkPlannerNode)
    ros.listen_to_plans()
    ros.listen('walk/state', String, qos.STATE)
    yield ros
    ros.close()


def _walk(ros, forward=0.1, cycles=12):
    for _ in range(cycles):
        ros.send(Twist(linear=Vector3(x=forward)))
        ros.tick()


def test_the_walking_state_follows_the_gait_and_is_latched(planner):
    planner.tick(2)
    assert _state(planner) == {'phase': 'standing', 'support_foot': 'both', 'step_index': 0,
                               'enabled': True, 'recovering': False}
    _walk(planner)
    state = _state(planner)
    assert state['phase'] == 'walking' and state['support_foot'] in ('left', 'right')
    assert state['step_index'] >= 1
    # A subscriber that comes late still gets the last state.
    late = planner.listen('walk/state', String, qos.STATE)
    late_count = len(late)
    assert planner.spin_until(lambda: len(late) > late_count)
    assert yaml.safe_load(late[-1].data)['phase'] == 'walking'


def test_disabled_the_robot_stops_and_ignores_cmd_vel_until_enabled(planner):
    _walk(planner)
    response = _call(planner, SetBool, 'walk/enable', SetBool.Request(data=False))
    assert response.success
    _walk(planner, cycles=40)   # commands keep coming, and are ignored
    state = _state(planner)
    assert state['phase'] == 'standing' and not state['enabled']
    _call(planner, SetBool, 'walk/enable', SetBool.Request(data=True))
    _walk(planner)
    assert _state(planner)['phase'] == 'walking'


def test_a_stop_request_stands_until_a_new_command(planner):
    _walk(planner)
    assert _call(planner, Trigger, 'walk/stop', Trigger.Request()).success
    phases = []
    for _ in range(40):     # the same command, repeated: still stopped
        planner.send(Twist(linear=Vector3(x=0.1)))
        planner.tick()
        phases.append(_state(planner)['phase'])
    assert 'stopping' in phases and phases[-1] == 'standing'
    _walk(planner, forward=0.15)
    assert _state(planner)['phase'] in ('starting', 'walking')


@pytest.fixture
def leg_ik():
    ros = RosHarness(LegIkNode, startup_ramp_time=0.2, startup_wait=0.0,
                     command_type='forward_position', servo_compensation=False)
    ros.commands = ros.listen('forward_position_controller/commands', Float64MultiArray)
    ros.stop_pub = ros.helper.create_publisher(Bool, 'emergency_stop', qos.STATE)
    ros.states = ros.helper.create_publisher(JointState, 'joint_states', 10)
    ros.spin_for(0.3)
    yield ros
    ros.close()


def _servo_ticks(ros, count):
    ros.tick(count=count, period=0.005, topic='forward_position_controller/commands')


def test_the_emergency_stop_freezes_the_joints_until_released_and_reset(leg_ik):
    joints = leg_ik.node.joint_order
    leg_ik.states.publish(JointState(name=list(joints), position=[0.1] * len(joints)))
    leg_ik.spin_for(0.05)
    _servo_ticks(leg_ik, 20)   # mid-ramp from 0.1 rad towards the standing pose
    leg_ik.stop_pub.publish(Bool(data=True))
    leg_ik.spin_for(0.05)
    _servo_ticks(leg_ik, 2)
    frozen = np.array(leg_ik.commands[-1].data)
    _servo_ticks(leg_ik, 60)
    held = np.array([m.data for m in leg_ik.commands[-60:]])
    np.testing.assert_array_equal(held, np.tile(frozen, (60, 1)))
    assert leg_ik.node.supervisor.state.value == 'emergency_stop'
    # Still asserted: the reset is refused.
    refused = _call(leg_ik, Trigger, 'emergency_stop_reset', Trigger.Request())
    assert not refused.success
    leg_ik.stop_pub.publish(Bool(data=False))
    leg_ik.spin_for(0.05)
    _servo_ticks(leg_ik, 10)
    np.testing.assert_array_equal(np.array(leg_ik.commands[-1].data), frozen)
    assert _call(leg_ik, Trigger, 'emergency_stop_reset', Trigger.Request()).success
    _servo_ticks(leg_ik, 80)
    # Ramped from the frozen pose (no jump) to the standing one.
    steps = np.abs(np.diff([m.data for m in leg_ik.commands[-81:]], axis=0)).max()
    assert steps <= 5.0 * 0.005 + 1e-9
    np.testing.assert_allclose(leg_ik.commands[-1].data, leg_ik.node.supervisor.standing,
                               atol=1e-9)


def test_odometry_is_published_from_joint_states_and_imu():
    ros = RosHarness(WalkPlannerNode, odometry_rate=100.0, base_frame='torso_link')
    try:
        odometry = ros.listen('odom', Odometry, qos.SENSOR)
        joints = ros.helper.create_publisher(JointState, 'joint_states', qos.SENSOR)
        imu = ros.helper.create_publisher(Imu, 'imu/data', qos.SENSOR)
        ros.sync_clock()
        for _ in range(20):
            joints.publish(JointState(name=list(LEFT_LEG + RIGHT_LEG),
                                      position=[0.0] * 12, velocity=[0.0] * 12))
            msg = Imu()
            msg.orientation.z, msg.orientation.w = np.sin(0.25), np.cos(0.25)  # yaw 0.5
            imu.publish(msg)
            ros.sim_time += 0.01
            ros.publish_clock()
            ros.spin_for(0.01)
        assert ros.spin_until(lambda: len(odometry) > 3)
        last = odometry[-1]
        assert (last.header.frame_id, last.child_frame_id) == ('odom', 'torso_link')
        # Standing still: the start-up pose is the origin, heading 0, whatever the IMU's.
        assert abs(last.pose.pose.position.x) < 1e-9 and abs(last.pose.pose.position.y) < 1e-9
        assert abs(last.pose.pose.orientation.z) < 1e-9
        assert all(np.isfinite(last.pose.covariance)) and last.pose.covariance[0] > 0.0
    finally:
        ros.close()

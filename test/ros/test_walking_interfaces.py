"""The interfaces a robot stack plugs into: walk/state, enable, stop, e-stop, odom, TF."""

from geometry_msgs.msg import Twist, Vector3
from mpc_walking.core.geometry import (
    quaternion_rotation,
    rotation_quaternion,
    tilt_rotation,
    yaw_rotation,
)
from mpc_walking.core.legs.leg_controller import LEFT_LEG, RIGHT_LEG
from mpc_walking.core.walk_types import Side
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
from tf2_msgs.msg import TFMessage
import yaml


def _state(ros):
    # Published after the plan of the same cycle: let it arrive.
    assert ros.spin_until(lambda: ros.received['walk/state'])
    ros.spin_for(0.05)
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
    response = planner.call(SetBool, 'walk/enable', SetBool.Request(data=False))
    assert response.success
    _walk(planner, cycles=40)   # commands keep coming, and are ignored
    state = _state(planner)
    assert state['phase'] == 'standing' and not state['enabled']
    planner.call(SetBool, 'walk/enable', SetBool.Request(data=True))
    _walk(planner)
    assert _state(planner)['phase'] == 'walking'


def test_a_stop_request_stands_until_a_new_command(planner):
    _walk(planner)
    assert planner.call(Trigger, 'walk/stop', Trigger.Request()).success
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
    refused = leg_ik.call(Trigger, 'emergency_stop_reset', Trigger.Request())
    assert not refused.success
    leg_ik.stop_pub.publish(Bool(data=False))
    leg_ik.spin_for(0.05)
    _servo_ticks(leg_ik, 10)
    np.testing.assert_array_equal(np.array(leg_ik.commands[-1].data), frozen)
    assert leg_ik.call(Trigger, 'emergency_stop_reset', Trigger.Request()).success
    _servo_ticks(leg_ik, 80)
    # Ramped from the frozen pose (no jump) to the standing one.
    steps = np.abs(np.diff([m.data for m in leg_ik.commands[-81:]], axis=0)).max()
    assert steps <= 5.0 * 0.005 + 1e-9
    np.testing.assert_allclose(leg_ik.commands[-1].data, leg_ik.node.supervisor.standing,
                               atol=1e-9)


def _stand_still(ros, roll=0.0, yaw=0.5, knee=0.0, samples=20):
    """Publish joint states and a tilted, turned IMU on the sim clock."""
    joints = ros.helper.create_publisher(JointState, 'joint_states', qos.SENSOR)
    imu = ros.helper.create_publisher(Imu, 'imu/data', qos.SENSOR)
    ros.sync_clock()
    positions = [0.0] * 12
    positions[3] = positions[9] = knee
    quaternion = rotation_quaternion(yaw_rotation(yaw) @ tilt_rotation(roll, 0.0))
    for _ in range(samples):
        joints.publish(JointState(name=list(LEFT_LEG + RIGHT_LEG), position=positions,
                                  velocity=[0.0] * 12))
        msg = Imu()
        msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = (
            float(v) for v in quaternion)
        imu.publish(msg)
        ros.sim_time += 0.01
        ros.publish_clock()
        ros.spin_for(0.01)
    return positions


def test_odometry_is_published_from_joint_states_and_imu():
    ros = RosHarness(WalkPlannerNode, odometry_rate=100.0, base_frame='torso_link')
    try:
        odometry = ros.listen('odom', Odometry, qos.SENSOR)
        _stand_still(ros, roll=0.1)
        assert ros.spin_until(lambda: len(odometry) > 3)
        last = odometry[-1]
        assert (last.header.frame_id, last.child_frame_id) == ('odom', 'torso_link')
        # Standing still: the start-up pose is the origin, heading 0, whatever the IMU's;
        # the roll is the IMU's.
        assert abs(last.pose.pose.position.x) < 1e-9 and abs(last.pose.pose.position.y) < 1e-9
        q = last.pose.pose.orientation
        np.testing.assert_allclose([q.x, q.y, q.z, q.w], [np.sin(0.05), 0.0, 0.0, np.cos(0.05)],
                                   atol=1e-9)
        assert all(np.isfinite(last.pose.covariance)) and last.pose.covariance[0] > 0.0
    finally:
        ros.close()


def test_tf_carries_the_odometry_and_with_tf_soles_the_measured_soles():
    ros = RosHarness(WalkPlannerNode, odometry_rate=100.0, tf_soles=True)
    try:
        odometry = ros.listen('odom', Odometry, qos.SENSOR)
        tf = ros.listen('/tf', TFMessage, qos.TF)
        positions = _stand_still(ros, knee=0.6)
        assert ros.spin_until(lambda: len(tf) > 3 and len(odometry) > 3)
        stamps = {(o.header.stamp.sec, o.header.stamp.nanosec): o for o in odometry}
        message = next(m for m in reversed(tf) if (
            m.transforms[0].header.stamp.sec, m.transforms[0].header.stamp.nanosec) in stamps)
        base, *soles = message.transforms
        pose = stamps[(base.header.stamp.sec, base.header.stamp.nanosec)].pose.pose
        # odom -> the URDF root: the odometry's pose, so robot_state_publisher's tree joins.
        assert (base.header.frame_id, base.child_frame_id) == ('odom', 'body_link')
        assert (base.transform.translation.z, base.transform.rotation.w) == (
            pose.position.z, pose.orientation.w)
        model = ros.node.robot_model
        names = LEFT_LEG + RIGHT_LEG
        expected = model.soles_in_base(names, np.array(positions))
        assert [(t.header.frame_id, t.child_frame_id) for t in soles] == [
            ('body_link', 'l_sole'), ('body_link', 'r_sole')]
        for transform, side in zip(soles, (Side.LEFT, Side.RIGHT)):
            t = transform.transform.translation
            np.testing.assert_allclose([t.x, t.y, t.z], expected[side][0], atol=1e-9)
            q = transform.transform.rotation
            np.testing.assert_allclose(quaternion_rotation([q.x, q.y, q.z, q.w]),
                                       expected[side][1], atol=1e-9)
        # The knees bent: the soles rise towards the torso.
        straight = model.soles_in_base(names, np.zeros(12))
        assert expected[Side.LEFT][0][2] > straight[Side.LEFT][0][2] + 0.01
    finally:
        ros.close()


def test_without_tf2_msgs_the_tf_layer_stays_off(monkeypatch):
    from mpc_walking.ros import transforms
    monkeypatch.setattr(transforms, 'TFMessage', None)
    ros = RosHarness(WalkPlannerNode, odometry_rate=100.0)
    try:
        odometry = ros.listen('odom', Odometry, qos.SENSOR)
        tf = ros.listen('/tf', TFMessage, qos.TF)
        _stand_still(ros)
        assert ros.spin_until(lambda: len(odometry) > 3)
        # The odometry runs; nothing publishes /tf (the node logged that it cannot).
        assert ros.helper.count_publishers('/tf') == 0 and not tf
    finally:
        ros.close()

"""The nodes as managed (lifecycle) nodes: active by default, driven by change_state."""

import gc
import os

from geometry_msgs.msg import Twist, Vector3
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from mpc_walking.harness.ros_graph import RosHarness
from mpc_walking.ros.leg_ik_node import LegIkNode
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
import numpy as np
import pytest
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger


def _state(ros, node):
    return ros.call(GetState, f'/{node}/get_state', GetState.Request()).current_state.id


def _transition(ros, node, transition):
    request = ChangeState.Request()
    request.transition.id = transition
    return ros.call(ChangeState, f'/{node}/change_state', request).success


def _advance(ros, seconds, period=0.1):
    """Advance the sim clock without waiting for plans (an inactive node sends none)."""
    for _ in range(round(seconds / period)):
        ros.sim_time += period
        ros.publish_clock()
        ros.spin_for(0.02)


def test_the_planner_comes_up_active_by_default():
    ros = RosHarness(WalkPlannerNode)
    try:
        assert _state(ros, 'walk_planner') == State.PRIMARY_STATE_ACTIVE
    finally:
        ros.close()


def test_without_autostart_the_planner_plans_only_once_activated():
    ros = RosHarness(WalkPlannerNode, autostart=False)
    try:
        ros.listen_to_plans()
        plans = ros.received['walk/com_trajectory']
        assert _state(ros, 'walk_planner') == State.PRIMARY_STATE_UNCONFIGURED
        _advance(ros, 0.5)
        assert not plans
        assert _transition(ros, 'walk_planner', Transition.TRANSITION_CONFIGURE)
        _advance(ros, 0.5)
        assert not plans and _state(ros, 'walk_planner') == State.PRIMARY_STATE_INACTIVE
        assert _transition(ros, 'walk_planner', Transition.TRANSITION_ACTIVATE)
        ros.tick(3)
        assert len(plans) >= 3
    finally:
        ros.close()


def test_the_planner_refuses_to_deactivate_while_walking_and_stops_planning_standing():
    ros = RosHarness(WalkPlannerNode)
    try:
        ros.listen_to_plans()
        for _ in range(12):
            ros.send(Twist(linear=Vector3(x=0.1)))
            ros.tick()
        assert not _transition(ros, 'walk_planner', Transition.TRANSITION_DEACTIVATE)
        assert _state(ros, 'walk_planner') == State.PRIMARY_STATE_ACTIVE
        assert ros.call(Trigger, 'walk/stop', Trigger.Request()).success
        for _ in range(60):
            ros.tick()
            if _transition(ros, 'walk_planner', Transition.TRANSITION_DEACTIVATE):
                break
        assert _state(ros, 'walk_planner') == State.PRIMARY_STATE_INACTIVE
        plans = ros.received['walk/com_trajectory']
        count = len(plans)
        _advance(ros, 0.5)
        assert len(plans) == count
        # Active again: planning resumes, no deadline miss counted for the time inactive.
        misses = ros.node.counters.deadline_misses
        assert _transition(ros, 'walk_planner', Transition.TRANSITION_ACTIVATE)
        ros.tick(3)
        assert ros.node.counters.deadline_misses == misses
    finally:
        ros.close()


def test_leg_ik_inactive_sends_no_command_and_resumes_without_a_jump():
    ros = RosHarness(LegIkNode, startup_ramp_time=0.0, startup_wait=0.0,
                     command_type='forward_position', servo_compensation=False)
    try:
        commands = ros.listen('forward_position_controller/commands', Float64MultiArray)
        ros.tick(count=20, period=0.005, topic='forward_position_controller/commands')
        standing = np.array(commands[-1].data)
        assert _transition(ros, 'leg_ik', Transition.TRANSITION_DEACTIVATE)
        count = len(commands)
        _advance(ros, 0.2, period=0.005)
        assert len(commands) == count
        assert _transition(ros, 'leg_ik', Transition.TRANSITION_ACTIVATE)
        ros.tick(count=5, period=0.005, topic='forward_position_controller/commands')
        np.testing.assert_allclose(commands[-1].data, standing, atol=1e-9)
        assert ros.node.late_ticks == 0
    finally:
        ros.close()


@pytest.mark.parametrize('node_class', [WalkPlannerNode, LegIkNode])
def test_a_destroyed_node_leaves_nothing_a_forked_child_cannot_free(node_class):
    # rclpy's lifecycle services hold the node's bound methods: left to the garbage
    # collector, that cycle was freed in a forked child (flake8's workers) and crashed it.
    # Earlier tests' garbage is collected first: the child must free this node's alone.
    gc.collect()
    ros = RosHarness(node_class)
    ros.close()
    gc.disable()
    try:
        pid = os.fork()
        if pid == 0:
            gc.collect()
            os._exit(0)
        _, status = os.waitpid(pid, 0)
    finally:
        gc.enable()
    assert status == 0


@pytest.mark.parametrize('make_node', [WalkPlannerNode, LegIkNode])
def test_publishers_add_nothing_to_the_executors_wait_set(make_node):
    # rclpy's default QoS event handlers (two per publisher) are walked at every wake-up;
    # the nodes' publishers have none, their subscriptions keep theirs (two each).
    ros = RosHarness(make_node)
    try:
        node = ros.node
        assert len(list(node.publishers)) >= 3
        assert len(list(node.waitables)) == 2 * len(list(node.subscriptions))
    finally:
        ros.close()

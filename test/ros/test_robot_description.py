"""The robot description on the latched robot_description topic, published and read."""

import threading
import time

from mpc_walking.harness.ros_graph import RosHarness
from mpc_walking.ros import qos
from mpc_walking.ros.leg_ik_node import LegIkNode
from mpc_walking.ros.robot_description import robot_description_path
from mpc_walking.ros.robot_description_publisher_node import RobotDescriptionPublisherNode
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
import pytest
import rclpy
from rclpy.parameter import Parameter
from std_msgs.msg import String

PACKAGE_URDF = robot_description_path('').read_text()


@pytest.fixture
def context():
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(time.monotonic_ns()) % 90 + 5)
    yield context
    rclpy.shutdown(context=context)


def _overrides(**values):
    return [Parameter(name, value=value) for name, value in values.items()]


def test_the_publisher_latches_the_file_for_late_subscribers():
    ros = RosHarness(RobotDescriptionPublisherNode)
    try:
        late = ros.listen('robot_description', String, qos.DESCRIPTION)
        assert ros.spin_until(lambda: late)
        assert late[-1].data == PACKAGE_URDF
    finally:
        ros.close()


@pytest.mark.parametrize('node_class', [WalkPlannerNode, LegIkNode])
def test_with_no_file_the_nodes_read_the_topic(context, node_class):
    # A robot whose torso link has another name: only the topic says so.
    renamed = PACKAGE_URDF.replace('"body_link"', '"pelvis_link"')
    publisher_node = rclpy.create_node('robot_state_publisher', context=context)
    publisher_node.create_publisher(String, 'robot_description', qos.DESCRIPTION).publish(
        String(data=renamed))
    node = node_class(context=context, parameter_overrides=_overrides(
        robot_description_file='', robot_description_wait=10.0))
    try:
        assert node.robot_model.root_link == 'pelvis_link'
    finally:
        node.destroy_node()
        publisher_node.destroy_node()


@pytest.mark.parametrize('node_class', [WalkPlannerNode, LegIkNode])
def test_by_default_the_nodes_wait_for_a_description_that_comes_late(context, node_class):
    # robot_state_publisher up 1.5 s after the node (seen on a loaded 2-core machine): with
    # the shipped parameters the node waits for it, it never runs the package's URDF.
    renamed = PACKAGE_URDF.replace('"body_link"', '"pelvis_link"')
    publisher_node = rclpy.create_node('robot_state_publisher', context=context)

    def publish_late():
        time.sleep(1.5)
        publisher_node.create_publisher(String, 'robot_description', qos.DESCRIPTION).publish(
            String(data=renamed))

    late = threading.Thread(target=publish_late)
    late.start()
    start = time.monotonic()
    node = node_class(context=context)
    try:
        assert time.monotonic() - start >= 1.5
        assert node.robot_model.root_link == 'pelvis_link'
    finally:
        late.join()
        node.destroy_node()
        publisher_node.destroy_node()


def test_nothing_on_the_topic_the_package_urdf_after_a_wait_configured(context):
    start = time.monotonic()
    node = WalkPlannerNode(context=context, parameter_overrides=_overrides(
        robot_description_file='', robot_description_wait=0.3))
    try:
        assert time.monotonic() - start >= 0.3
        assert node.robot_model.root_link == 'body_link'
    finally:
        node.destroy_node()


def test_an_unreadable_file_is_a_clear_error(context):
    with pytest.raises(ValueError, match='robot_description_file'):
        RobotDescriptionPublisherNode(context=context, parameter_overrides=_overrides(
            robot_description_file='/nonexistent/robot.urdf'))


def test_a_package_uri_names_a_file_in_the_packages_share_directory():
    from mpc_walking.core.errors import ConfigError
    import pytest

    path = robot_description_path('package://mpc_walking/urdf/tall_kid.urdf')
    assert path.name == 'tall_kid.urdf' and path.is_file()
    with pytest.raises(ConfigError, match='installed package'):
        robot_description_path('package://no_such_package/urdf/x.urdf')

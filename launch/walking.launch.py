"""
Start walk_planner and leg_ik with their parameter files, and the robot description (ros2 launch).

The URDF goes out on the latched ``robot_description`` topic, from robot_state_publisher
where it is installed (it also publishes the URDF's TF tree from joint_states), else from
the package's ``robot_description_publisher`` (then walk_planner publishes the soles' TF
itself, ``tf_soles``). Both nodes read the robot from that topic, so every node, RViz and
the TF tree see the same robot.
"""

import os

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import Command, LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def _installed(package):
    try:
        get_package_share_directory(package)
    except PackageNotFoundError:
        return False
    return True


def generate_launch_description():
    share = get_package_share_directory('mpc_walking')
    use_sim_time = LaunchConfiguration('use_sim_time')
    urdf = LaunchConfiguration('robot_description_file')
    with_state_publisher = _installed('robot_state_publisher')
    if with_state_publisher:
        description = Node(
            package='robot_state_publisher', executable='robot_state_publisher',
            output='screen',
            parameters=[{'use_sim_time': use_sim_time,
                         'robot_description': ParameterValue(Command(['cat ', urdf]),
                                                             value_type=str)}])
    else:
        description = Node(
            package='mpc_walking', executable='robot_description_publisher', output='screen',
            parameters=[{'robot_description_file': urdf}])
    # The robot from the topic: no file, and waiting for it as long as it takes (never the
    # package's URDF on another robot).
    from_topic = {'use_sim_time': use_sim_time, 'robot_description_file': '',
                  'robot_description_wait': 0.0}
    return LaunchDescription([
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='follow /clock (simulation or bag replay)'),
        DeclareLaunchArgument(
            'planner_params_file',
            default_value=os.path.join(share, 'config', 'walk_planner.yaml'),
            description='walk_planner parameters'),
        DeclareLaunchArgument(
            'leg_ik_params_file', default_value=os.path.join(share, 'config', 'leg_ik.yaml'),
            description='leg_ik parameters'),
        DeclareLaunchArgument(
            'robot_description_file',
            default_value=os.path.join(share, 'urdf', 'op3_like.urdf'),
            description='URDF of the robot, published on robot_description'),
        description,
        Node(package='mpc_walking', executable='walk_planner', name='walk_planner',
             output='screen',
             parameters=[LaunchConfiguration('planner_params_file'),
                         {**from_topic, 'tf_soles': not with_state_publisher}]),
        Node(package='mpc_walking', executable='leg_ik', name='leg_ik', output='screen',
             parameters=[LaunchConfiguration('leg_ik_params_file'), from_topic]),
    ])

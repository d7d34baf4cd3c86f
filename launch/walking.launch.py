"""Start walk_planner and leg_ik with their parameter files (ros2 launch)."""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    share = get_package_share_directory('mpc_walking')
    use_sim_time = LaunchConfiguration('use_sim_time')
    robot_description = LaunchConfiguration('robot_description_file')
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
            description='URDF of the robot'),
        Node(package='mpc_walking', executable='walk_planner', name='walk_planner',
             output='screen',
             parameters=[LaunchConfiguration('planner_params_file'),
                         {'use_sim_time': use_sim_time,
                          'robot_description_file': robot_description}]),
        Node(package='mpc_walking', executable='leg_ik', name='leg_ik', output='screen',
             parameters=[LaunchConfiguration('leg_ik_params_file'),
                         {'use_sim_time': use_sim_time,
                          'robot_description_file': robot_description}]),
    ])

"""Quality-of-service profiles of every topic, in one place."""

from rclpy.qos import (
    qos_profile_sensor_data,
    QoSDurabilityPolicy,
    QoSHistoryPolicy,
    QoSProfile,
    QoSReliabilityPolicy,
)

COMMAND = QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE,
                     history=QoSHistoryPolicy.KEEP_LAST, durability=QoSDurabilityPolicy.VOLATILE)
"""cmd_vel: reliable, as `ros2 topic pub` and teleop nodes publish by default."""

SENSOR = qos_profile_sensor_data
"""joint_states and imu/data: best effort, keep last 5; compatible with any publisher."""

PLAN = QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE,
                  history=QoSHistoryPolicy.KEEP_LAST, durability=QoSDurabilityPolicy.VOLATILE)
"""walk/com_trajectory, walk/footsteps, walk/markers: reliable, keep last 10."""

DIAGNOSTICS = QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE,
                         history=QoSHistoryPolicy.KEEP_LAST)
"""/diagnostics, as diagnostic_aggregator expects."""

JOINT_COMMAND = QoSProfile(depth=1, reliability=QoSReliabilityPolicy.RELIABLE,
                           history=QoSHistoryPolicy.KEEP_LAST)
"""Joint commands: only the newest matters to a servo driver."""

STATE = QoSProfile(depth=1, reliability=QoSReliabilityPolicy.RELIABLE,
                   history=QoSHistoryPolicy.KEEP_LAST,
                   durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
"""Latched state (walk/state, emergency_stop): a late subscriber gets the last one."""

TF = QoSProfile(depth=100, reliability=QoSReliabilityPolicy.RELIABLE,
                history=QoSHistoryPolicy.KEEP_LAST, durability=QoSDurabilityPolicy.VOLATILE)
"""/tf, as tf2_ros's TransformBroadcaster publishes it."""

DESCRIPTION = STATE
"""robot_description: latched, as robot_state_publisher publishes it."""

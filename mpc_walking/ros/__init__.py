"""
Thin ROS 2 wrappers around the core: conversions, parameters, QoS and one module per node.

Only this package imports rclpy and message packages.
"""

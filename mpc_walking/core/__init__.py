"""
Pure walking-pattern-generator core.

Nothing under this package imports rclpy or ROS message packages, so it runs and is tested
without ROS.
"""

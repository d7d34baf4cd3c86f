"""
Pure walking-pattern-generator core.

Nothing under this package imports rclpy, ROS message packages or MuJoCo, so it runs and is
tested without ROS. ``walk_types`` and ``geometry`` are shared by every sub-package;
``trajectory`` is the walk trajectory from the planner to the legs; ``planning``, ``legs`` and
``estimation`` depend on those and not on each other, except that estimation reads the robot
model of ``legs``.
"""

"""
Running the nodes for tests, tools and benches.

An in-process ROS graph on simulated time, a kinematic robot, the closed loop, bag replays
and the invariants of published plans. Not part of the runtime: the nodes never import it.
"""

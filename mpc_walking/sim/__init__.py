"""A MuJoCo simulation of the robot, for trials and the demo (never imported by the nodes)."""

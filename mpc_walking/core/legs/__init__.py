"""
Legs: from a walk trajectory to joint commands.

The robot model (the only Pinocchio import), analytic leg IK, the swing, the trajectory
sampler, the whole-body pelvis placement, the joint limiter and the servo-side supervisor.
"""

"""
Legs: from a walk trajectory to joint commands.

The swing, the trajectory sampler, the whole-body pelvis placement, the balance feedback,
the servo compensation, the joint limiter and the servo-side supervisor, on the robot model
of :mod:`mpc_walking.core.robot`.
"""

"""
Planning: from velocity commands to walk plans.

The LIPM, the gait schedule, the walking and standing QPs, the solver, the command filter
and the receding-horizon planner.
"""

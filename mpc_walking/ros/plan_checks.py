"""Invariants of published plans, computed from the messages alone (tests, bag checks)."""

from __future__ import annotations

import math

from mpc_walking.core.footsteps import double_support_rectangle, SupportRectangle
from mpc_walking.ros.conversions import com_trajectory_from_msg, footsteps_from_msg


def diagnostic_values(msg) -> dict[str, str]:
    """Return the key/values of the walk planner's status in a DiagnosticArray."""
    (status,) = [s for s in msg.status if s.name == 'walk_planner: MPC']
    return {kv.key: kv.value for kv in status.values}


def zmp_violation(com_msg, footsteps_msg, mode: str, length: float, width: float,
                  step_duration: float) -> float:
    """
    Return the largest distance of the planned ZMP outside the published support polygons.

    The support at time t is the foot that moved at the last touchdown before t, else the
    foot that does not move at the first one. While standing, and during the weight-shift
    start before the first support foot takes the weight, it is both feet's hull.
    """
    com = com_trajectory_from_msg(com_msg)
    steps = footsteps_from_msg(footsteps_msg)
    left, right = steps.feet[0]
    hull = double_support_rectangle(left, right, length, width)
    worst = 0.0
    for t, zmp in zip(com.times, com.zmp):
        touched = [i for i in range(1, len(steps.times)) if steps.times[i] <= t + 1e-9]
        if mode == 'standing' or (mode == 'starting' and len(steps.times) > 1
                                  and t < steps.times[1] - step_duration - 1e-9):
            polygon = hull
        elif touched:
            i = touched[-1]
            before, after = steps.feet[i - 1], steps.feet[i]
            moved = 0 if (before[0].x, before[0].y) != (after[0].x, after[0].y) else 1
            polygon = SupportRectangle.of_foot(after[moved], length, width)
        else:
            first = steps.feet[1] if len(steps.feet) > 1 else steps.feet[0]
            moving = 0 if (first[0].x, first[0].y) != (left.x, left.y) else 1
            polygon = SupportRectangle.of_foot(steps.feet[0][1 - moving], length, width)
        worst = max(worst, polygon.distance_outside(zmp))
    return worst


def min_separation_margin(footsteps_msg, separation: float) -> float:
    """Return the smallest lateral clearance beyond y_sep at the published touchdowns."""
    steps = footsteps_from_msg(footsteps_msg)
    worst = math.inf
    for i in range(1, len(steps.feet)):
        for moved in (0, 1):
            before, after = steps.feet[i - 1][moved], steps.feet[i][moved]
            if (before.x, before.y) == (after.x, after.y):
                continue
            other = steps.feet[i][1 - moved]
            lateral = float(after.side) * other.lateral_offset_of(after.position)
            worst = min(worst, lateral - separation)
    return worst


def lipm_residual(com_msg, com_height: float, gravity: float) -> float:
    """Return max |ZMP - (CoM - h/g a)| over the published points [m]."""
    com = com_trajectory_from_msg(com_msg)
    predicted = com.position[:, :2] - com_height / gravity * com.acceleration[:, :2]
    return float(abs(predicted - com.zmp).max())

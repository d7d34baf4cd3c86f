"""Invariants of published plans, computed from the messages alone (tests, bag checks)."""

from __future__ import annotations

import math

from mpc_walking.core.footsteps import double_support_rectangle, SupportRectangle
from mpc_walking.ros.conversions import com_trajectory_from_msg, footsteps_from_msg


def diagnostic_values(msg) -> dict[str, str]:
    """Return the key/values of the walk planner's status in a DiagnosticArray."""
    (status,) = [s for s in msg.status if s.name == 'walk_planner: MPC']
    return {kv.key: kv.value for kv in status.values}


def _moved(before, after) -> int | None:
    """Return which foot (0 left, 1 right) moved between two points, None if neither."""
    for k in (0, 1):
        if (before[k].x, before[k].y, before[k].yaw) != (after[k].x, after[k].y, after[k].yaw):
            return k
    return None


def zmp_violation(com_msg, footsteps_msg, mode: str, length: float, width: float,
                  step_duration: float) -> float:
    """
    Return the largest distance of the planned ZMP outside the published support polygons.

    The support at time t is the foot that moved at the last touchdown before t, else the
    foot that does not move at the first one; a step that lands exactly where it lifted off
    moves no foot, and then the other foot than at the previous touchdown is taken (both
    feet are tried where that cannot be told). While standing, and during the weight-shift
    start before the first support foot takes the weight, it is both feet's hull.
    """
    com = com_trajectory_from_msg(com_msg)
    steps = footsteps_from_msg(footsteps_msg)
    left, right = steps.feet[0]
    hull = double_support_rectangle(left, right, length, width)
    # Which foot lands at each touchdown, by pose change, else by alternation.
    landing: list[int | None] = [None]
    for i in range(1, len(steps.feet)):
        moved = _moved(steps.feet[i - 1], steps.feet[i])
        if moved is None and landing[-1] is not None:
            moved = 1 - landing[-1]
        landing.append(moved)
    worst = 0.0
    for t, zmp in zip(com.times, com.zmp):
        touched = [i for i in range(1, len(steps.times)) if steps.times[i] <= t + 1e-9]
        if mode == 'standing' or (mode == 'starting' and len(steps.times) > 1
                                  and t < steps.times[1] - step_duration - 1e-9):
            candidates = [hull]
        elif touched:
            feet, k = steps.feet[touched[-1]], landing[touched[-1]]
            candidates = [SupportRectangle.of_foot(feet[j], length, width)
                          for j in ((k,) if k is not None else (0, 1))]
        else:
            k = landing[1] if len(landing) > 1 else None
            support = (1 - k,) if k is not None else (0, 1)
            candidates = [SupportRectangle.of_foot(steps.feet[0][j], length, width)
                          for j in support]
        worst = max(worst, min(c.distance_outside(zmp) for c in candidates))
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

"""Invariants of published plans, computed from the trajectory alone (tests, bag checks)."""

from __future__ import annotations

import math
from typing import Any

from mpc_walking.core.trajectory import WalkTrajectory
from mpc_walking.core.walk_types import Side


def diagnostic_values(msg: Any, task: str = 'MPC') -> dict[str, str]:
    """
    Return the key/values of one status in a DiagnosticArray.

    :param msg: the diagnostic_msgs/DiagnosticArray.
    :param task: the status name after the node's name (``/walk_planner: MPC``).
    :return: key -> value.
    """
    (status,) = [s for s in msg.status if s.name.endswith(f': {task}')]
    return {kv.key: kv.value for kv in status.values}


def zmp_violation(trajectory: WalkTrajectory, length: float, width: float) -> float:
    """
    Return the largest distance of the planned ZMP outside its support polygon [m].

    The polygon at each sample is the trajectory's own (the foot that landed last, both
    feet's hull while standing or shifting the weight), so nothing is guessed. Sample 0 is
    not planned: it is the state the plan starts from (measured when the state feedback
    corrects it), so the check starts at sample 1, where the QP's constraints apply.

    :param trajectory: the trajectory.
    :param length: foot length l [m].
    :param width: foot width w [m].
    :return: 0 when the ZMP is inside at every sample.
    """
    worst = 0.0
    for at, zmp in zip(trajectory.sample_times.tolist()[1:], trajectory.zmp[1:]):
        polygon = trajectory.support_polygon(trajectory.start + at, length, width)
        worst = max(worst, polygon.distance_outside(zmp))
    return worst


def min_separation_margin(trajectory: WalkTrajectory, separation: float) -> float:
    """
    Return the smallest lateral clearance beyond y_sep at the planned touchdowns [m].

    :param trajectory: the trajectory.
    :param separation: y_sep [m].
    :return: inf when no step is planned.
    """
    worst = math.inf
    for step in trajectory.steps:
        left, right = trajectory.feet_on_ground(step.touchdown)
        other = right if step.side is Side.LEFT else left
        lateral = float(step.side) * other.lateral_offset_of(step.target.position)
        worst = min(worst, lateral - separation)
    return worst


def lipm_residual(trajectory: WalkTrajectory, com_height: float, gravity: float) -> float:
    """
    Return max |ZMP - (CoM - h/g a)| over the samples [m].

    :param trajectory: the trajectory.
    :param com_height: h [m].
    :param gravity: g [m/s^2].
    :return: the residual.
    """
    predicted = (trajectory.com_position[:, :2]
                 - com_height / gravity * trajectory.com_acceleration[:, :2])
    return float(abs(predicted - trajectory.zmp).max())

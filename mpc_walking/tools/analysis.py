"""
Closed-loop simulation of the planner on its own prediction, and the metrics of a walk.

Pure (numpy and the core only): used by the experiments command, the benchmark and the
tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any

from mpc_walking.core.geometry import SupportRectangle
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.walk_plan import WalkPlan
from mpc_walking.core.walk_types import Footstep, Side, VelocityCommand
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

EDGE_BAND = 1e-3
"""A ZMP closer than this to an edge of its polygon counts as on the edge [m]."""
SETTLING_TIME = 2.0
"""Velocities are averaged after this time [s]."""


@dataclass(frozen=True)
class Experiment:
    """
    One of the paper's gait generation experiments.

    :param number: experiment number (1-4).
    :param command: the constant velocity command.
    :param zmp_weight: gamma.
    """

    number: int
    command: VelocityCommand
    zmp_weight: float


PAPER_EXPERIMENTS = (
    Experiment(1, VelocityCommand(0.2, 0.0, 0.0), 1e-6),
    Experiment(2, VelocityCommand(0.2, 0.0, 0.0), 1e3),
    Experiment(3, VelocityCommand(0.1, -0.2, 0.0), 1e-6),
    Experiment(4, VelocityCommand(0.2, 0.0, math.radians(10.0)), 1e-6),
)


def standing_feet(config: MpcConfig) -> tuple[Footstep, Footstep]:
    """
    Return the initial left and right feet, y_sep apart about the origin, facing +x.

    :param config: gives the separation.
    :return: left foot, right foot.
    """
    half = config.foot_separation / 2.0
    return Footstep(0.0, half, 0.0, Side.LEFT), Footstep(0.0, -half, 0.0, Side.RIGHT)


@dataclass
class ExecutedWalk:
    """
    What the robot did, one entry per executed sample (after each MPC cycle).

    :param config: the configuration used.
    :param command: the command used.
    """

    config: MpcConfig
    command: VelocityCommand
    time: list[float] = field(default_factory=list)
    com: list[FloatArray] = field(default_factory=list)
    zmp: list[FloatArray] = field(default_factory=list)
    heading: list[float] = field(default_factory=list)
    polygon: list[SupportRectangle] = field(default_factory=list)
    starting: list[bool] = field(default_factory=list)
    landings: list[tuple[Footstep, Footstep]] = field(default_factory=list)
    reach_violation: list[float] = field(default_factory=list)
    plans: list[WalkPlan] = field(default_factory=list)


def reach_violation(plan: WalkPlan, config: MpcConfig) -> float:
    """
    Return how far a plan's first footstep is beyond the swing foot's reach (eq. 25) [m].

    :param plan: a plan (the first, pinned step is measured against a zero reach).
    :param config: gives the speed limits.
    :return: 0 when the constraint holds.
    """
    t_touch = 0.0 if plan.starting else float(plan.touchdown_times[0] - plan.time)
    rect = SupportRectangle(plan.swing_foot.x, plan.swing_foot.y, plan.support_foot.yaw,
                            t_touch * config.max_foot_speed_x, t_touch * config.max_foot_speed_y)
    along, across = np.abs(rect.local(plan.footsteps[0].position))
    return max(float(along) - rect.half_length, float(across) - rect.half_width, 0.0)


def simulate(config: MpcConfig, command: VelocityCommand, iterations: int) -> ExecutedWalk:
    """
    Run the planner closed loop on its own predicted state.

    :param config: MPC configuration.
    :param command: constant velocity command.
    :param iterations: number of MPC cycles.
    :return: the executed walk.
    """
    planner = WalkPlanner(config, *standing_feet(config))
    walk = ExecutedWalk(config, command)
    for _ in range(iterations):
        support_before = planner.state.support
        plan = planner.step(command)
        walk.plans.append(plan)
        walk.reach_violation.append(reach_violation(plan, config))
        walk.time.append(planner.state.time)
        walk.com.append(planner.com_state)
        walk.zmp.append(planner.zmp)
        walk.heading.append(planner.state.heading)
        walk.polygon.append(planner.support_polygon)
        walk.starting.append(planner.state.starting)
        if planner.state.support != support_before and not plan.starting:
            walk.landings.append((support_before, planner.state.support))
    return walk


def _stats(values: list[float]) -> dict[str, float]:
    data = np.asarray(values) * 1e3
    return {'median': float(np.median(data)), 'p99': float(np.percentile(data, 99)),
            'max': float(np.max(data))}


def foot_separation_margins(walk: ExecutedWalk) -> list[float]:
    """
    Return, per landing, the lateral clearance beyond y_sep from the support foot [m].

    :param walk: an executed walk.
    :return: one margin per landed step (>= 0 when eq. 26 holds).
    """
    margins = []
    for support, landed in walk.landings:
        lateral = float(landed.side) * support.lateral_offset_of(landed.position)
        margins.append(lateral - walk.config.foot_separation)
    return margins


def walk_metrics(walk: ExecutedWalk, experiment_id: int) -> dict[str, Any]:
    """
    Return the metrics of an executed walk, as written to metrics.json.

    ZMP statistics skip the weight-shifting first step, whose polygon is both feet's hull.

    :param walk: the walk.
    :param experiment_id: written as ``id``.
    :return: a JSON-serialisable dictionary.
    """
    walking = [i for i, starting in enumerate(walk.starting) if not starting]
    violations = [walk.polygon[i].distance_outside(walk.zmp[i]) for i in range(len(walk.zmp))]
    edges = [walk.polygon[i].distance_to_edge(walk.zmp[i]) <= EDGE_BAND for i in walking]
    offsets = [walk.polygon[i].offset_ratio(walk.zmp[i]) for i in walking]
    settled = [i for i, t in enumerate(walk.time) if t > SETTLING_TIME]
    robot_velocity = []
    for i in settled:
        c, s = math.cos(walk.heading[i]), math.sin(walk.heading[i])
        vx, vy = walk.com[i][1]
        robot_velocity.append([c * vx + s * vy, -s * vx + c * vy])
    margins = foot_separation_margins(walk)
    return {
        'id': experiment_id,
        'command': [walk.command.forward, walk.command.lateral, walk.command.yaw_rate],
        'zmp_weight': walk.config.zmp_weight,
        'mean_velocity_window_s': walk.config.mean_velocity_window,
        'max_zmp_violation_m': float(max(violations)),
        'min_foot_separation_margin_m': float(min(margins)) if margins else float('nan'),
        'max_reach_violation_m': float(max(walk.reach_violation)),
        'mean_velocity_mps': np.mean(robot_velocity, axis=0).tolist() if settled else [],
        'zmp_edge_fraction': float(np.mean(edges)) if edges else 0.0,
        'mean_zmp_offset_ratio': float(np.mean(offsets)) if offsets else 0.0,
        'final_yaw_rad': float(walk.landings[-1][1].yaw) if walk.landings else 0.0,
        'final_heading_rad': float(walk.heading[-1]),
        'steps': len(walk.landings),
        'fallback_plans': sum(p.status.value != 'optimal' for p in walk.plans),
        'setup_time_ms': _stats([p.setup_time for p in walk.plans]),
        'solve_time_ms': _stats([p.solve_time for p in walk.plans]),
    }

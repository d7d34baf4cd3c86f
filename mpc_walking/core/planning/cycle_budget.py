"""
Whether this machine can run a configuration at its rate: measured at configuration.

A horizon can be valid and still too long for the computer it runs on (every cycle would miss
its deadline). The planner is timed on a few walking cycles before the node starts; a
configuration whose median cycle exceeds the budget is refused with the figure.
"""

from __future__ import annotations

import time

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import Footstep, Side, VelocityCommand
import numpy as np

CYCLE_BUDGET = 0.5
"""Share of the sample period one MPC cycle may take (the rest: messages, other nodes) [-]."""
TIMED_CYCLES = 6
"""Walking cycles timed (the first one, the cold start, is not counted)."""


class CycleBudgetError(ConfigError):
    """
    A horizon this machine cannot plan within its budget.

    :param horizon: the refused ``horizon_samples``.
    :param bound: the requirement, with the measured time.
    :param cycle_time: the measured median cycle [s].
    """

    def __init__(self, horizon: int, bound: str, cycle_time: float) -> None:
        super().__init__('horizon_samples', horizon, bound)
        self.cycle_time = cycle_time


def median_cycle_time(config: MpcConfig, stance_width: float) -> float:
    """
    Return the median time of one MPC cycle while walking forward, on this machine.

    :param config: the MPC configuration.
    :param stance_width: distance between the feet at start [m].
    :return: the median [s].
    """
    half = stance_width / 2.0
    planner = WalkPlanner(config, Footstep(0.0, half, 0.0, Side.LEFT),
                          Footstep(0.0, -half, 0.0, Side.RIGHT))
    times = []
    for _ in range(TIMED_CYCLES + 1):
        start = time.perf_counter()
        planner.step(VelocityCommand(0.1, 0.0, 0.0))
        times.append(time.perf_counter() - start)
    return float(np.median(times[1:]))


def require_cycle_budget(config: MpcConfig, stance_width: float,
                         budget: float = CYCLE_BUDGET) -> float:
    """
    Refuse a configuration this machine cannot plan within its budget.

    :param config: the MPC configuration.
    :param stance_width: distance between the feet at start [m].
    :param budget: share of the sample period a cycle may take [-].
    :return: the measured median cycle time [s].
    :raises CycleBudgetError: naming the horizon and the measured time.
    """
    median = median_cycle_time(config, stance_width)
    if median > budget * config.sample_period:
        raise CycleBudgetError(
            config.horizon_samples,
            f'a horizon planned within {budget:.0%} of the {config.sample_period} s period on '
            f'this machine (a cycle takes {median * 1e3:.1f} ms)', median)
    return median

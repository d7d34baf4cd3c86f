"""
A cycle's solution turned into the plan it publishes: the horizon and the legs' trajectory.

The CoM and ZMP over the horizon, sampled from the jerks, and the
:class:`~mpc_walking.core.trajectory.WalkTrajectory` the legs query at any time: the CoM
with its height, the ZMP, and every step with its lift-off and touchdown.
"""

from __future__ import annotations

from mpc_walking.core.geometry import SupportRectangle
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.lipm import PredictionMatrices
from mpc_walking.core.planning.planner_state import PlannerState
from mpc_walking.core.planning.qp_solver import QpSolution
from mpc_walking.core.planning.walk_plan import PlanStatus, WalkPlan
from mpc_walking.core.trajectory import Step, WalkTrajectory
from mpc_walking.core.walk_types import Footstep, GaitMode, Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class PlanAssembly:
    """
    Builds the plans of one configuration.

    :param config: MPC configuration.
    :param sample_times: the horizon's sample times after the current one, (N,) [s].
    """

    def __init__(self, config: MpcConfig, sample_times: FloatArray) -> None:
        self.config = config
        self._sample_times = sample_times

    def plan(self, state: PlannerState, interval: float, jerks: FloatArray,
             footsteps: tuple[Footstep, ...], touchdown: FloatArray,
             polygon: SupportRectangle, status: PlanStatus, solution: QpSolution,
             setup_time: float, prediction: PredictionMatrices) -> WalkPlan:
        """
        Return the plan of a cycle.

        :param state: the state planned from.
        :param interval: the time to the next sample [s].
        :param jerks: CoM jerks, world (N, 2) [m/s^3].
        :param footsteps: the planned footsteps (none standing).
        :param touchdown: when each lands [s].
        :param polygon: the rectangle the ZMP is in now.
        :param status: how the plan was obtained.
        :param solution: the solver's answer.
        :param setup_time: time spent building the QP [s].
        :param prediction: the prediction matrices of the QP solved.
        :return: the plan.
        """
        cfg = self.config
        positions, velocities, accelerations = prediction.trajectory(state.com, jerks)
        zmp = positions - cfg.com_height / cfg.gravity * accelerations
        trajectory = self.trajectory(state, interval, positions, velocities, accelerations,
                                     zmp, footsteps, touchdown)
        return WalkPlan(
            time=state.time, sample_period=cfg.sample_period, status=status,
            solve_status=solution.status, com_position=positions, com_velocity=velocities,
            com_acceleration=accelerations, zmp=zmp, jerks=jerks, footsteps=footsteps,
            touchdown_times=touchdown, support_foot=state.support, swing_foot=state.swing,
            lift_off_foot=state.lift_off, support_polygon=polygon,
            samples_into_step=state.samples_into_step, mode=state.mode,
            trajectory=trajectory, setup_time=setup_time, solve_time=solution.solve_time,
            iterations=solution.iterations)

    def trajectory(self, state: PlannerState, interval: float, positions: FloatArray,
                   velocities: FloatArray, accelerations: FloatArray, zmp: FloatArray,
                   footsteps: tuple[Footstep, ...], touchdown: FloatArray) -> WalkTrajectory:
        """
        Return the plan as the legs see it: CoM with z, ZMP and the steps.

        :param state: the state planned from.
        :param interval: the time to the next sample [s].
        :param positions: CoM at samples 0..N, (N+1, 2) [m].
        :param velocities: (N+1, 2) [m/s].
        :param accelerations: (N+1, 2) [m/s^2].
        :param zmp: (N+1, 2) [m].
        :param footsteps: the planned footsteps.
        :param touchdown: when each lands [s].
        :return: the trajectory.
        """
        cfg = self.config
        count = positions.shape[0]
        feet = {state.support.side: state.support, state.lift_off.side: state.lift_off}
        start_feet = (feet[Side.LEFT], feet[Side.RIGHT])
        planned = list(zip(footsteps, touchdown))
        weight_shift_end = None
        if state.mode is GaitMode.STARTING and planned:
            # Footstep 1 is the first support foot pinned in place: a weight shift, no step.
            weight_shift_end = float(planned.pop(0)[1])
        steps = []
        for foot, landing in planned:
            # (A quicker step than a whole one, after a push, lifts off when decided.)
            lift_off = max(float(landing) - cfg.swing_duration, state.lift_off_after)
            steps.append(Step(foot.side, lift_off, float(landing), feet[foot.side], foot))
            feet[foot.side] = foot
        # Sample 1 is the next sample instant (sooner after a rewind), then every T.
        sample_times = np.empty(count)
        sample_times[0] = 0.0
        np.add(interval, self._sample_times[:count - 1] - cfg.sample_period,
               out=sample_times[1:])
        com = np.zeros((3, count, 3))
        com[0, :, :2], com[1, :, :2], com[2, :, :2] = positions, velocities, accelerations
        com[0, :, 2] = cfg.com_height
        return WalkTrajectory(
            start=state.time, sample_times=sample_times, com_position=com[0],
            com_velocity=com[1], com_acceleration=com[2], zmp=zmp,
            zmp_lag=cfg.com_height / cfg.gravity, feet=start_feet, steps=tuple(steps),
            weight_shift_end=weight_shift_end)

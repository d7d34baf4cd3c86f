"""
The receding-horizon walking pattern generator.

Each :meth:`WalkPlanner.step` builds and solves the QP at the current state, applies the
first jerk on both axes, advances the state one sample and, when a step completes, lands
the swing foot on the planned first footstep and swaps the feet.

The robot starts standing, CoM above the middle of both feet. Its first step is a weight
shift: the ZMP may use both feet's hull while the first support foot is pinned in place as
footstep 1, so walking starts without the sideways lurch that a full single-support step
from rest would cause.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math
import time

from mpc_walking.core.config import MpcConfig
from mpc_walking.core.footsteps import double_support_rectangle, Footstep, Side, SupportRectangle
from mpc_walking.core.gait_schedule import GaitSchedule
from mpc_walking.core.lipm import LipmAxis
from mpc_walking.core.mpc_qp import MpcInputs, WalkingQp, WalkingQpBuilder
from mpc_walking.core.qp_solver import ProxQpSolver, QpSolution
from mpc_walking.core.walk_plan import PlanStatus, VelocityCommand, WalkPlan
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def _rotate(yaw: FloatArray, vector: FloatArray) -> FloatArray:
    """Return ``vector`` rotated by each yaw, (M, 2)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


@dataclass
class _Previous:
    """The last plan's decision variables in the world frame, for warm start and fallback."""

    jerks: FloatArray
    footsteps: FloatArray
    multipliers: FloatArray | None


class WalkPlanner:
    """
    The MPC walking pattern generator of Maximo et al. (after Herdt et al. 2010).

    :param config: MPC configuration.
    :param left_foot: initial left foot pose.
    :param right_foot: initial right foot pose.
    :param start_time: time of the first sample [s].
    """

    def __init__(self, config: MpcConfig, left_foot: Footstep, right_foot: Footstep,
                 start_time: float = 0.0) -> None:
        self.config = config
        self._builder = WalkingQpBuilder(config)
        self._solver = ProxQpSolver(config.solver)
        self._axis = LipmAxis(config.sample_period, config.com_height, config.gravity)
        midpoint = (left_foot.position + right_foot.position) / 2.0
        self._com = np.zeros((3, 2))
        self._com[0] = midpoint
        self._heading = math.atan2(math.sin(left_foot.yaw) + math.sin(right_foot.yaw),
                                   math.cos(left_foot.yaw) + math.cos(right_foot.yaw))
        self._feet = {Side.LEFT: left_foot, Side.RIGHT: right_foot}
        self._time = start_time
        self._samples_into_step = 0
        self._starting = True
        # During the start step, "support" is the foot that will swing first and the pinned
        # "swing" foot is the first support: landing it swaps them like any other step.
        self._support: Footstep = left_foot
        self._swing: Footstep = right_foot
        self._lift_off: Footstep = right_foot
        window = config.mean_velocity_samples
        self._history: deque[FloatArray] = deque(
            [midpoint.copy() for _ in range(max(window - 1, 0))], maxlen=max(window - 1, 1))
        self._previous: _Previous | None = None

    # State, read by the experiments and the ROS node.
    @property
    def time(self) -> float:
        """Return the time of the current sample [s]."""
        return self._time

    @property
    def com_state(self) -> FloatArray:
        """Return the CoM state, rows ``[position, velocity, acceleration]``, columns x, y."""
        return self._com.copy()

    @property
    def zmp(self) -> FloatArray:
        """Return the current ZMP ``[x, y]`` [m]."""
        return self._axis.C @ self._com

    @property
    def heading(self) -> float:
        """Return the integrated commanded heading [rad]."""
        return self._heading

    @property
    def support_foot(self) -> Footstep:
        """Return the foot supporting the robot now."""
        return self._support

    @property
    def swing_foot(self) -> Footstep:
        """Return the current pose of the other foot."""
        return self._swing

    @property
    def starting(self) -> bool:
        """Return True during the weight-shifting first step."""
        return self._starting

    @property
    def support_polygon(self) -> SupportRectangle:
        """Return the rectangle the ZMP must be in now."""
        cfg = self.config
        if self._starting:
            return double_support_rectangle(self._swing, self._support, cfg.foot_length,
                                            cfg.foot_width)
        return SupportRectangle.of_foot(self._support, cfg.foot_length, cfg.foot_width)

    def choose_first_support(self, command: VelocityCommand) -> None:
        """
        Pick the first support foot before the first step, from the command direction.

        Stepping right first with the right foot (and left otherwise) keeps the first step
        from crossing the feet.

        :param command: the first walking command.
        """
        if not self._starting or self._samples_into_step:
            return
        first = Side.LEFT if command.lateral < 0.0 else Side.RIGHT
        self._swing = self._lift_off = self._feet[first]
        self._support = self._feet[first.other]

    # The MPC cycle.
    def step(self, command: VelocityCommand) -> WalkPlan:
        """
        Plan at the current state, then advance the state by one sample.

        Never raises on a solver failure: the previous plan, shifted, is used instead and the
        plan's status says so.

        :param command: the velocity reference, robot frame; must be finite.
        :return: the plan computed at the current sample.
        """
        setup_start = time.perf_counter()
        schedule = GaitSchedule(self._samples_into_step, self.config.samples_per_step,
                                self.config.horizon_samples)
        inputs = self._inputs(schedule, command)
        qp = self._builder.build(inputs)
        setup_time = time.perf_counter() - setup_start
        guess, dual_guess = self._shifted_previous(qp)
        solution = self._solver.solve(qp.problem, guess, dual_guess)
        if not solution.found and guess is not None:
            retry = self._solver.solve(qp.problem)
            solution = QpSolution(retry.status, retry.x, retry.z, solution.iterations
                                  + retry.iterations, solution.solve_time + retry.solve_time)
        if solution.x is not None:
            status = PlanStatus.OPTIMAL
            jerks, footsteps = qp.jerks(solution.x), qp.footsteps(solution.x)
        else:
            status = PlanStatus.PREVIOUS_SHIFTED
            jerks, footsteps = self._fallback(qp)
        self._previous = _Previous(jerks, footsteps, solution.z)
        plan = self._plan(schedule, inputs, jerks, footsteps, status, solution, setup_time)
        self._advance(plan, command.yaw_rate)
        return plan

    def _inputs(self, schedule: GaitSchedule, command: VelocityCommand) -> MpcInputs:
        cfg = self.config
        n = cfg.horizon_samples
        touchdown = schedule.touchdown_offsets(cfg.sample_period)
        yaws = self._heading + command.yaw_rate * touchdown
        support, swing = self._support, self._swing
        if self._starting:
            yaws[0] = swing.yaw
            polygon = self.support_polygon
            separation = None
            reach = np.zeros(4)
        else:
            polygon = SupportRectangle.of_foot(support, cfg.foot_length, cfg.foot_width)
            separation = (support.x, support.y, support.yaw)
            t_touch = schedule.samples_to_touchdown * cfg.sample_period
            reach = t_touch * np.array([cfg.max_foot_speed_x, cfg.max_foot_speed_x,
                                        cfg.max_foot_speed_y, cfg.max_foot_speed_y])
        sample_yaws = self._heading + command.yaw_rate * cfg.sample_period * np.arange(
            1.0, n + 1.0)
        velocity = _rotate(sample_yaws, np.array([command.forward, command.lateral]))
        past = np.array(self._history) if cfg.mean_velocity_samples > 1 else np.zeros((0, 2))
        return MpcInputs(
            com_x=self._com[:, 0].copy(), com_y=self._com[:, 1].copy(), schedule=schedule,
            support=polygon, separation_reference=separation, swing_position=swing.position,
            reach_yaw=support.yaw, reach=reach, footstep_yaws=yaws, first_side=swing.side,
            velocity_reference=velocity, past_positions=past)

    def _shifted_previous(self, qp: WalkingQp) -> tuple[FloatArray | None, FloatArray | None]:
        """Return the last solution moved one sample on, in this QP's variables."""
        if self._previous is None:
            return None, None
        step_completed = self._samples_into_step == 0
        jerks = np.vstack([self._previous.jerks[1:], self._previous.jerks[-1:]])
        footsteps = self._previous.footsteps
        if step_completed:
            # A step just completed: footstep 1 is now the support foot; extrapolate one
            # more footstep of the same side as the last but one.
            extra = footsteps[-2] + (footsteps[-1] - footsteps[-3])
            footsteps = np.vstack([footsteps[1:], extra])
        multipliers = self._previous.multipliers
        if multipliers is not None:
            multipliers = self._builder.shift_multipliers(multipliers, step_completed)
        self._previous = _Previous(jerks, footsteps, multipliers)
        return qp.pack(jerks, footsteps), multipliers

    def _fallback(self, qp: WalkingQp) -> tuple[FloatArray, FloatArray]:
        if self._previous is not None:
            return self._previous.jerks, self._previous.footsteps
        # No plan yet: hold still; footsteps stay where the feet are.
        n_f = self.config.footstep_count
        feet = [self._swing.position, self._support.position]
        return (np.zeros((self.config.horizon_samples, 2)),
                np.array([feet[j % 2] for j in range(n_f)]))

    def _plan(self, schedule: GaitSchedule, inputs: MpcInputs, jerks: FloatArray,
              footsteps: FloatArray, status: PlanStatus, solution: QpSolution,
              setup_time: float) -> WalkPlan:
        cfg = self.config
        pred = self._builder.prediction
        states = self._com
        positions = np.vstack([states[0], pred.p_s @ states + pred.p_u @ jerks])
        velocities = np.vstack([states[1], pred.v_s @ states + pred.v_u @ jerks])
        accelerations = np.vstack([states[2], pred.a_s @ states + pred.a_u @ jerks])
        zmp = positions - cfg.com_height / cfg.gravity * accelerations
        side = inputs.first_side
        planned = []
        for j, (x, y) in enumerate(footsteps):
            planned.append(Footstep(float(x), float(y), float(inputs.footstep_yaws[j]), side))
            side = side.other
        touchdown = self._time + schedule.touchdown_offsets(cfg.sample_period)
        return WalkPlan(
            time=self._time, sample_period=cfg.sample_period, status=status,
            solve_status=solution.status, com_position=positions, com_velocity=velocities,
            com_acceleration=accelerations, zmp=zmp, jerks=jerks, footsteps=tuple(planned),
            touchdown_times=touchdown, support_foot=self._support, swing_foot=self._swing,
            lift_off_foot=self._lift_off, support_polygon=inputs.support,
            samples_into_step=self._samples_into_step, starting=self._starting,
            setup_time=setup_time, solve_time=solution.solve_time,
            iterations=solution.iterations)

    def _advance(self, plan: WalkPlan, yaw_rate: float) -> None:
        cfg = self.config
        if cfg.mean_velocity_samples > 1:
            self._history.append(self._com[0].copy())
        for axis in (0, 1):
            self._com[:, axis] = self._axis.step(self._com[:, axis], plan.jerks[0, axis])
        self._heading += yaw_rate * cfg.sample_period
        self._time += cfg.sample_period
        target = plan.footsteps[0]
        remaining = cfg.samples_per_step - self._samples_into_step
        # The swing foot moves at constant speed towards the planned footstep and lands on it.
        step = (target.position - self._swing.position) / remaining
        yaw = self._swing.yaw + _wrap(target.yaw - self._swing.yaw) / remaining
        self._swing = Footstep(float(self._swing.x + step[0]), float(self._swing.y + step[1]),
                               yaw, self._swing.side)
        self._samples_into_step += 1
        if self._samples_into_step == cfg.samples_per_step:
            landed = Footstep(target.x, target.y, target.yaw, target.side)
            self._feet[landed.side] = landed
            self._swing = self._lift_off = self._support
            self._support = landed
            self._samples_into_step = 0
            self._starting = False


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))

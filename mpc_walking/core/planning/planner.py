"""
The receding-horizon walking pattern generator.

Each :meth:`WalkPlanner.step` builds and solves a QP at the current state, applies the
first jerk on both axes, advances the state one sample and, when a step completes, lands
the swing foot on the planned first footstep and swaps the feet.

The robot starts standing, CoM above both feet. The first non-zero command starts walking
with a weight-shift step: the ZMP may use both feet's hull while the first support foot is
pinned as footstep 1, so walking starts without the sideways lurch that a full
single-support step from rest would cause. After a whole step of zero command, at a
touchdown with the feet side by side and the capture point well inside both feet's hull,
the robot stands again and the CoM is brought to rest over both feet.
"""

from __future__ import annotations

from collections import deque
import copy
from dataclasses import dataclass, replace
import math
import time

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.geometry import (
    double_support_rectangle,
    rotate_planar,
    SupportRectangle,
    wrap_angle,
)
from mpc_walking.core.planning.active_set_solver import solver_for
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.core.planning.gait_schedule import GaitSchedule
from mpc_walking.core.planning.lipm import LipmAxis, PredictionMatrices
from mpc_walking.core.planning.qp_problem import QpProblem
from mpc_walking.core.planning.qp_solver import QpSolution, SolveStatus
from mpc_walking.core.planning.standing_qp import StandingQpBuilder
from mpc_walking.core.planning.walk_plan import PlanStatus, WalkPlan
from mpc_walking.core.planning.walking_qp import MpcInputs, WalkingQp, WalkingQpBuilder
from mpc_walking.core.trajectory import Step, WalkTrajectory
from mpc_walking.core.walk_types import Footstep, GaitMode, Side, VelocityCommand
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

STOP_MAX_YAW_DIFFERENCE = 0.02
"""Feet must be this parallel to stop walking [rad]."""
STOP_HULL_SHARE = 0.9
"""The capture point must be inside this share of the double-support rectangle to stop."""
REST_TOLERANCE = 1e-6
"""Below this CoM speed [m/s] and acceleration [m/s^2] a standing robot is at rest."""
_STRUCTURAL_FIELDS = ('sample_period', 'horizon_samples', 'step_duration',
                      'mean_velocity_window')


@dataclass
class _Previous:
    """The last plan's decision variables in the world frame, for warm start and fallback."""

    jerks: FloatArray
    footsteps: FloatArray
    multipliers: FloatArray | None


@dataclass
class _SampleState:
    """The planner as it was when it last planned, for a re-plan before the next sample."""

    state: dict[str, object]
    first_jerk: FloatArray
    interval: float


_SAMPLE_FIELDS = ('_com', '_time', '_mode', '_samples_into_step', '_idle_samples', '_support',
                  '_swing', '_lift_off', '_feet', '_heading', '_history', '_previous',
                  'steps_taken', '_lift_off_after', '_recovery_step')
"""What a step changes: restored by :meth:`WalkPlanner.rewind`."""
SAGITTAL_PUSH = 0.5
"""A push with less sideways than this share of its forward part may be stepped after with
either foot (a sideways one: with the foot on its side, the other would cross) [-]."""
CORRECTION_SHARES = (0.5, 0.25, 0.0)
"""When this cycle's measured correction makes the QP infeasible, the shares of it tried,
in turn, before the footstep rows are softened [-]. A pushed state the ZMP rectangles
and the step spans cannot hold was otherwise "solved" with the spans soft: a step 0.45 m
wide (logged, 1.75 N s right in single support), which the swing leg chased while the
stance foot still carried the robot, and it fell. The share left out stays for the legs'
stabiliser, and the next cycle measures what is left of it."""
MIN_INTERVAL = 1e-3
"""A re-plan closer than this to the next sample is not worth one [s]."""


class WalkPlanner:
    """
    The MPC walking pattern generator of Maximo et al. (after Herdt et al. 2010).

    :param config: MPC configuration.
    :param left_foot: initial left foot pose.
    :param right_foot: initial right foot pose.
    :param start_time: time of the first sample [s].
    :param correction_shares: the shares of a measured correction the QP cannot hold that
        are tried before softening, largest first, each in [0, 1] (default
        :data:`CORRECTION_SHARES`; empty: softened at once) [-].
    :raises ConfigError: when a share is outside [0, 1].
    """

    def __init__(self, config: MpcConfig, left_foot: Footstep, right_foot: Footstep,
                 start_time: float = 0.0,
                 correction_shares: tuple[float, ...] = CORRECTION_SHARES) -> None:
        for share in correction_shares:
            if not 0.0 <= share <= 1.0:
                raise ConfigError('correction_shares', correction_shares, 'each in [0, 1]')
        self.correction_shares = tuple(correction_shares)
        self.config = config
        self._solver = solver_for(config.solver)
        self._build_problems(config)

        self._stance_width = float(np.hypot(*(left_foot.position - right_foot.position)))
        self.steps_taken = 0
        """Steps landed since construction (a restart standing keeps counting)."""
        self._stand_on(left_foot, right_foot, start_time)

    def _stand_on(self, left_foot: Footstep, right_foot: Footstep, at: float) -> None:
        """Set the state: standing at rest over these feet at this time."""
        config = self.config
        midpoint = (left_foot.position + right_foot.position) / 2.0
        self._com = np.zeros((3, 2))
        self._com[0] = midpoint
        self._heading = math.atan2(math.sin(left_foot.yaw) + math.sin(right_foot.yaw),
                                   math.cos(left_foot.yaw) + math.cos(right_foot.yaw))
        self._feet = {Side.LEFT: left_foot, Side.RIGHT: right_foot}
        self._time = at
        self._mode = GaitMode.STANDING
        self._samples_into_step = 0
        self._idle_samples = 0
        self._support: Footstep = right_foot
        self._swing: Footstep = left_foot
        self._lift_off: Footstep = left_foot
        window = config.mean_velocity_samples
        self._history: deque[FloatArray] = deque(
            [midpoint.copy() for _ in range(max(window - 1, 0))], maxlen=max(window - 1, 1))
        self._previous: _Previous | None = None
        self._recover_until = -math.inf
        self._recovery_step = False
        self._push_toward: FloatArray | None = None
        self._pushed_state: FloatArray | None = None
        self._interval = config.sample_period
        self._last_sample: _SampleState | None = None
        self._lift_off_after = -math.inf
        self._uncorrected: FloatArray | None = None

    def stand_again(self) -> None:
        """
        Start over standing at rest about the current CoM.

        The feet side by side at the first stance width, facing the current heading. For a
        robot whose legs stopped following the plan (they closed their stance while
        the plan walked on): its legs take only a plan that starts from a stance.
        """
        lateral = rotate_planar(self._heading, np.array([0.0, self._stance_width / 2.0]))
        centre = self._com[0]
        self._stand_on(Footstep(float(centre[0] + lateral[0]), float(centre[1] + lateral[1]),
                                self._heading, Side.LEFT),
                       Footstep(float(centre[0] - lateral[0]), float(centre[1] - lateral[1]),
                                self._heading, Side.RIGHT), self._time)

    def _build_problems(self, config: MpcConfig) -> None:
        # The ZMP row depends on the CoM height, which a reconfiguration may change.
        self._axis = LipmAxis(config.sample_period, config.com_height, config.gravity)
        self._transition, self._input = self._axis.A, self._axis.B
        self._sample_times = config.sample_period * np.arange(1.0, config.horizon_samples + 1.0)
        self._foot_speeds = np.array([config.max_foot_speed_x, config.max_foot_speed_x,
                                      config.max_foot_speed_y, config.max_foot_speed_y])
        self._no_history = np.zeros((0, 2))
        self._no_step_reference = np.zeros((config.footstep_count, 2))
        self._walking_qp = WalkingQpBuilder(config)
        # A mean velocity of zero does not stop a robot that rocks back and forth (the
        # feet stay a stride apart): a zero command tracks the instantaneous velocity.
        self._idle_qp = (WalkingQpBuilder(config.with_changes(mean_velocity_window=0.0))
                         if config.mean_velocity_samples else self._walking_qp)
        self._standing_qp = StandingQpBuilder(config)
        self._between: dict[float, tuple[WalkingQpBuilder, StandingQpBuilder]] = {}
        # Pushed, the footsteps go where the state needs them (a low footstep weight).
        self._recovery_qp = (
            WalkingQpBuilder(config.with_changes(footstep_weight=config.recovery_footstep_weight,
                                                 mean_velocity_window=0.0))
            if config.recovery_footstep_weight != config.footstep_weight
            or config.mean_velocity_samples else self._idle_qp)
        # Every phase's terms and factorisation now, not in the first walking cycles.
        for builder in {id(b): b for b in (self._walking_qp, self._idle_qp,
                                           self._recovery_qp)}.values():
            for hessian in builder.hessians():
                self._solver.prepare(hessian)
        self._solver.prepare(self._standing_qp.hessian)

    def reconfigure(self, config: MpcConfig) -> None:
        """
        Use new weights, limits or geometry from the next cycle on.

        :param config: the new configuration.
        :raises ConfigError: when it changes the timing (sample period, horizon, step
            duration, velocity window), which the planner state depends on.
        """
        for name in _STRUCTURAL_FIELDS:
            if getattr(config, name) != getattr(self.config, name):
                raise ConfigError(name, getattr(config, name),
                                  f'unchanged at run time ({getattr(self.config, name)})')
        self.config = config
        self._solver = solver_for(config.solver)
        self._build_problems(config)
        self._previous = None

    # State, read by the experiments and the ROS node.
    @property
    def time(self) -> float:
        """Return the time of the current sample [s]."""
        return self._time

    @property
    def mode(self) -> GaitMode:
        """Return what the robot is doing."""
        return self._mode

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
        """Return the foot supporting the robot now (one of both while standing)."""
        return self._support

    @property
    def swing_foot(self) -> Footstep:
        """Return the current pose of the other foot."""
        return self._swing

    @property
    def starting(self) -> bool:
        """Return True during the weight-shifting first step."""
        return self._mode is GaitMode.STARTING

    @property
    def support_polygon(self) -> SupportRectangle:
        """Return the rectangle the ZMP must be in now."""
        cfg = self.config
        if self._mode is GaitMode.WALKING:
            return SupportRectangle.of_foot(self._support, cfg.foot_length, cfg.foot_width)
        return double_support_rectangle(self._support, self._swing, cfg.foot_length,
                                        cfg.foot_width)

    def correct_com(self, position: FloatArray, gain: float,
                    velocity: FloatArray | None = None, velocity_gain: float = 0.0) -> None:
        """
        Blend a measured CoM position (and velocity) into the predicted state.

        The state before the cycle's first correction is kept until its plan: when the QP
        cannot hold the corrected state, a share of the correction is tried
        (``correction_shares``).

        :param position: measured CoM ``[x, y]`` [m]; ignored unless finite.
        :param gain: blend gain in [0, 1]; 0 keeps the prediction, 1 takes the measurement.
        :param velocity: measured CoM velocity ``[vx, vy]`` [m/s], or None.
        :param velocity_gain: its blend gain in [0, 1].
        """
        if not (np.all(np.isfinite(position)) and 0.0 <= gain <= 1.0):
            return
        if self._uncorrected is None:
            self._uncorrected = self._com.copy()
        self._com[0] += gain * (np.asarray(position) - self._com[0])
        if (velocity is not None and np.all(np.isfinite(velocity))
                and 0.0 <= velocity_gain <= 1.0):
            self._com[1] += velocity_gain * (np.asarray(velocity) - self._com[1])

    def begin_recovery(self, toward: FloatArray | None = None,
                       measured: tuple[FloatArray, FloatArray] | None = None) -> None:
        """
        Plan the next ``recovery_time`` with the recovery footstep weight (a push).

        Standing, the ankles hold what they can: the robot steps only when the standing QP
        cannot keep the ZMP in the feet, then with the foot on the side the push sends the
        CoM to. The measured state decides when given: the state feedback's blend reaches
        a pushed CoM only over several samples (0.4 s for a 1.7 N s push forward, the
        feet tipping on their toes by then), and the step must not wait for it.

        :param toward: where the push sends the CoM, world ``[x, y]``, or None.
        :param measured: the measured CoM position and velocity, world ``[x, y]`` [m],
            ``[vx, vy]`` [m/s], or None.
        """
        self._recover_until = self._time + self.config.recovery_time
        if toward is not None and np.all(np.isfinite(toward)):
            self._push_toward = np.asarray(toward, dtype=float)
        self._pushed_state = None
        if measured is not None and all(np.all(np.isfinite(m)) for m in measured):
            self._pushed_state = np.vstack([measured[0], measured[1], self._com[2]])

    @property
    def recovering(self) -> bool:
        """
        Return True while planning a recovery from a push.

        A recovery lasts ``recovery_time`` after the last push, and to the end of the step
        it is in then: the footstep weight changes at a touchdown only, so it never pulls
        a foot in the air back towards the command's footstep (logged: a foot placed wide
        to catch the CoM's sway pulled 2 cm in mid-swing, the ZMP then on the sole's edge
        and the next measurement past what the plan can hold).
        """
        return self._time < self._recover_until or self._recovery_step

    @property
    def swing_foot_in_air(self) -> bool:
        """Return True when the plan has the swing foot off the ground now."""
        if self._mode is not GaitMode.WALKING:
            return False
        cfg = self.config
        elapsed = self._time - self._sample_start + self._samples_into_step * cfg.sample_period
        return elapsed >= cfg.step_duration - cfg.swing_duration - 1e-9

    def planned_foot(self, side: Side) -> Footstep:
        """
        Return where the plan has a foot on the ground now.

        :param side: which foot.
        :return: the support foot, or the other foot's last landing (in the air: where it
            lifted off).
        """
        return self._support if side is self._support.side else self._feet[side]

    # The MPC cycle.
    def step(self, command: VelocityCommand) -> WalkPlan:
        """
        Plan at the current state, then advance the state by one sample.

        Never raises on a solver failure: an infeasible QP is re-solved from the state with
        a share of this cycle's measured correction (when there is one), then with its
        footstep constraints softened, and when even that fails the previous plan, shifted,
        is used; the plan's status says which.

        :param command: the velocity reference, robot frame; must be finite (see
            :class:`~mpc_walking.core.planning.command_filter.CommandFilter`).
        :return: the plan computed at the current sample (or, after :meth:`rewind`, at
            the time rewound to, with its first interval shortened to the next sample).
        """
        # The fields a cycle changes in place are copied; the others are replaced, not
        # changed (frozen footsteps, numbers), so a reference keeps them.
        before = {name: getattr(self, name) for name in _SAMPLE_FIELDS}
        before['_com'] = self._com.copy()
        before['_history'] = self._history.copy()
        before['_feet'] = dict(self._feet)
        interval = self._interval
        plan = self._plan_cycle(command)
        self._uncorrected = None
        self._last_sample = _SampleState(before, plan.jerks[0].copy(), interval)
        self._interval = self.config.sample_period
        return plan

    def _plan_cycle(self, command: VelocityCommand) -> WalkPlan:
        # This cycle's measured state after a push, if any; used once, standing only.
        pushed, self._pushed_state = self._pushed_state, None
        if self._mode is GaitMode.STANDING:
            if command.is_zero and pushed is not None and not self._holds(pushed):
                # The ankles cannot hold the measured state: step now, from it.
                self._com = pushed
                self._resume_walking(command)
                return self._walk(command)
            if command.is_zero:
                plan = self._stand()
                if plan.status is PlanStatus.OPTIMAL:
                    return plan
                # The CoM cannot be stopped over both feet: step to catch it.
                self._resume_walking(command)
                return self._walk(command)
            self._start_walking(command)
        return self._walk(command)

    # Re-planning between samples (a push).
    def state_at(self, offset: float) -> FloatArray | None:
        """
        Return the planned CoM state ``offset`` seconds after the last plan's time.

        :param offset: time since the last plan [s], within its first interval.
        :return: rows ``[position, velocity, acceleration]``, columns x, y; None before
            the first plan or outside its first interval.
        """
        last = self._last_sample
        if last is None or not 0.0 <= offset <= last.interval:
            return None
        com = last.state['_com']
        assert isinstance(com, np.ndarray)
        return np.column_stack([self._axis.evaluate(com[:, axis], float(last.first_jerk[axis]),
                                                    offset) for axis in (0, 1)])

    def rewind(self, offset: float) -> bool:
        """
        Go back to ``offset`` seconds after the last plan, to re-plan from there.

        The state is the last plan's at that time; the next :meth:`step` plans from it
        with the first interval shortened to the time left to the sample the last plan
        led to, so the later samples (and the steps' timing) stay where they were.
        Correct the state (:meth:`correct_com`) between the two.

        :param offset: time since the last plan [s].
        :return: False (nothing done) before the first plan, or too close to a sample.
        """
        last = self._last_sample
        state = self.state_at(offset)
        if last is None or state is None or last.interval - offset < MIN_INTERVAL:
            return False
        for name, value in last.state.items():
            setattr(self, name, copy.copy(value))
        self._feet = dict(self._feet)
        self._com = state
        self._time += offset
        self._interval = last.interval - offset
        return True

    @property
    def between_samples(self) -> bool:
        """Return True after :meth:`rewind`, until the next step."""
        return self._interval < self.config.sample_period

    def _between_builders(self) -> tuple[WalkingQpBuilder, StandingQpBuilder]:
        """Return the recovery and standing QPs with the first interval shortened."""
        interval = round(self._interval, 6)
        builders = self._between.get(interval)
        if builders is None:
            # Between samples only for a push: the recovery QP (no velocity window).
            config = self._recovery_qp.config.with_changes(mean_velocity_window=0.0)
            builders = (WalkingQpBuilder(config, interval),
                        StandingQpBuilder(self.config, interval))
            if len(self._between) > 16:
                self._between.clear()
            self._between[interval] = builders
        return builders

    def build_qp(self, command: VelocityCommand
                 ) -> tuple[WalkingQp, FloatArray | None, FloatArray | None]:
        """
        Return the walking QP this cycle would solve, and its warm start, without solving.

        For inspection, tests and benchmarks: the planner's state is left as it was.

        :param command: the velocity reference, robot frame.
        :return: the QP, the primal guess and the multiplier guess (None for a cold start).
        """
        schedule = GaitSchedule(self._samples_into_step, self.config.samples_per_step,
                                self.config.horizon_samples)
        qp = self._builder(command).build(self._inputs(schedule, command))
        previous = self._previous
        guess, dual = self._shifted_previous(qp)
        self._previous = previous
        return qp, guess, dual

    def _builder(self, command: VelocityCommand) -> WalkingQpBuilder:
        if self.between_samples:
            return self._between_builders()[0]
        if self.recovering:
            return self._recovery_qp
        return self._idle_qp if command.is_zero else self._walking_qp

    def _start_walking(self, command: VelocityCommand) -> None:
        # Stepping right first with the right foot (left otherwise) never crosses the feet.
        first_support = Side.LEFT if command.lateral < 0.0 else Side.RIGHT
        # During the start step, "support" is the foot that will swing first and the pinned
        # "swing" foot is the first support: landing it swaps them like any other step.
        self._swing = self._lift_off = self._feet[first_support]
        self._support = self._feet[first_support.other]
        self._mode = GaitMode.STARTING
        self._samples_into_step = 0
        self._idle_samples = 0
        self._previous = None

    def _resume_walking(self, command: VelocityCommand) -> None:
        # Pushed, the foot on the side the CoM goes steps; otherwise the last landed foot
        # supports, the other one swings next.
        sides = [self._swing.side]
        timings = (min(self.config.recovery_step_timings, self.config.samples_per_step)
                   if self.recovering else 1)
        if self.recovering and self._push_toward is not None:
            forward, lateral = rotate_planar(-self._heading, self._push_toward)
            if lateral != 0.0:
                sides = [Side.LEFT if lateral > 0.0 else Side.RIGHT]
            if timings > 1 and abs(lateral) < SAGITTAL_PUSH * abs(forward):
                # Mostly forward or backward: either foot may step (the cheaper QP).
                sides = [Side.LEFT, Side.RIGHT]
        self._mode = GaitMode.WALKING
        self._previous = None
        # Step timing: a quicker step (the current one entered some samples in) with
        # either foot, whichever QP costs least. The foot lifts off now at the latest.
        best: tuple[float, Side, int] | None = None
        for stepping in sides:
            for into in range(timings):
                self._step_with(stepping, into)
                if len(sides) * timings == 1:
                    break
                qp = self._builder(command).build(self._inputs(self._schedule(), command))
                solution = self._solver.solve(qp.problem)
                if solution.x is not None:
                    cost = qp.problem.objective(solution.x)
                    if best is None or cost < best[0]:
                        best = (cost, stepping, into)
        if best is not None:
            self._step_with(best[1], best[2])
        self._lift_off_after = self._time

    def _step_with(self, stepping: Side, samples_into_step: int) -> None:
        self._support = self._feet[stepping.other]
        self._swing = self._lift_off = self._feet[stepping]
        self._samples_into_step = samples_into_step

    def _schedule(self) -> GaitSchedule:
        return GaitSchedule(self._samples_into_step, self.config.samples_per_step,
                            self.config.horizon_samples)

    def _solve(self, problem: QpProblem, guess: FloatArray | None,
               dual_guess: FloatArray | None) -> QpSolution:
        solution = self._solver.solve(problem, guess, dual_guess)
        if solution.found or guess is None:
            return solution
        retry = self._solver.solve(problem)
        return QpSolution(retry.status, retry.x, retry.z, solution.iterations + retry.iterations,
                          solution.solve_time + retry.solve_time)

    def _walk(self, command: VelocityCommand) -> WalkPlan:
        setup_start = time.perf_counter()
        schedule = GaitSchedule(self._samples_into_step, self.config.samples_per_step,
                                self.config.horizon_samples)
        inputs = self._inputs(schedule, command)
        builder = self._builder(command)
        self._recovery_step = self.recovering and self._mode is GaitMode.WALKING
        qp = builder.build(inputs)
        setup_time = time.perf_counter() - setup_start
        guess, dual_guess = self._shifted_previous(qp)
        solution = self._solve(qp.problem, guess, dual_guess)
        status = PlanStatus.OPTIMAL
        if solution.x is None and self._uncorrected is not None:
            solution, reduced = self._solve_with_less_correction(builder, schedule, command,
                                                                 solution)
            if reduced is not None:
                qp, inputs = reduced
                status = PlanStatus.CORRECTION_REDUCED
        if solution.x is None:
            softened = self._solver.solve(builder.soften(qp).problem)
            if softened.x is not None:
                status = PlanStatus.SOFTENED
                solution = QpSolution(solution.status, softened.x[:qp.layout.size], None,
                                      solution.iterations + softened.iterations,
                                      solution.solve_time + softened.solve_time)
        if solution.x is not None:
            jerks, footsteps = qp.jerks(solution.x), qp.footsteps(solution.x)
        else:
            status = PlanStatus.PREVIOUS_SHIFTED
            jerks, footsteps = self._fallback()
        self._previous = _Previous(jerks, footsteps, solution.z)
        side = inputs.first_side
        planned = []
        for (x, y), yaw in zip(footsteps.tolist(), inputs.footstep_yaws.tolist()):
            planned.append(Footstep(x, y, yaw, side))
            side = side.other
        touchdown = self._sample_start + builder.touchdown_offsets(schedule.samples_into_step)
        plan = self._plan(jerks, tuple(planned), touchdown, inputs.support, status, solution,
                          setup_time, builder.prediction)
        self._idle_samples = self._idle_samples + 1 if command.is_zero else 0
        self._advance(plan, command.yaw_rate)
        return plan

    def _solve_with_less_correction(
            self, builder: WalkingQpBuilder, schedule: GaitSchedule, command: VelocityCommand,
            failed: QpSolution) -> tuple[QpSolution, tuple[WalkingQp, MpcInputs] | None]:
        """
        Re-solve from the state with a share of this cycle's correction, the largest first.

        :param builder: this cycle's QP builder.
        :param schedule: this cycle's gait schedule.
        :param command: this cycle's command.
        :param failed: the infeasible solution from the corrected state.
        :return: the first share's solution (or the failed one when none solved), with every
            attempt's iterations and time, and that share's QP and inputs (None: none
            solved, the corrected state kept).
        """
        assert self._uncorrected is not None
        corrected = self._com
        iterations, solve_time = failed.iterations, failed.solve_time
        for share in self.correction_shares:
            self._com = self._uncorrected + share * (corrected - self._uncorrected)
            inputs = self._inputs(schedule, command)
            qp = builder.build(inputs)
            solution = self._solver.solve(qp.problem)
            iterations += solution.iterations
            solve_time += solution.solve_time
            if solution.x is not None:
                return replace(solution, iterations=iterations, solve_time=solve_time), (
                    qp, inputs)
        self._com = corrected
        return replace(failed, iterations=iterations, solve_time=solve_time), None

    def _stand(self) -> WalkPlan:
        setup_start = time.perf_counter()
        hull = self.support_polygon
        at_rest = (np.all(np.abs(self._com[1:]) < REST_TOLERANCE)
                   and hull.distance_outside(self.zmp) == 0.0)
        n = self.config.horizon_samples
        if at_rest:
            # Snap the residue of the solver's tolerance (< 1 um/s) to an exact rest.
            self._com[1:] = 0.0
            solution = QpSolution(SolveStatus.NOT_RUN, None, None, 0, 0.0)
            jerks, status = np.zeros((n, 2)), PlanStatus.OPTIMAL
            setup_time = time.perf_counter() - setup_start
        else:
            qp = self._standing_builder().build(self._com, hull)
            setup_time = time.perf_counter() - setup_start
            guess = dual = None
            if self._previous is not None:
                previous = self._previous.jerks
                guess = qp.pack(np.vstack([previous[1:], previous[-1:]]))
                if self._previous.multipliers is not None:
                    dual = qp.shift_multipliers(self._previous.multipliers)
            solution = self._solve(qp.problem, guess, dual)
            if solution.x is None:
                # Nothing is applied: the caller steps instead.
                return self._plan(np.zeros((n, 2)), (), np.zeros(0), hull,
                                  PlanStatus.PREVIOUS_SHIFTED, solution, setup_time,
                                  self._standing_qp.prediction)
            jerks, status = qp.jerks(solution.x), PlanStatus.OPTIMAL
        self._previous = _Previous(jerks, np.zeros((0, 2)), solution.z)
        plan = self._plan(jerks, (), np.zeros(0), hull, status, solution, setup_time,
                          self._standing_builder().prediction)
        self._advance_com(plan)
        return plan

    def _standing_builder(self) -> StandingQpBuilder:
        """Return this cycle's standing QP (the first interval shortened between samples)."""
        return self._between_builders()[1] if self.between_samples else self._standing_qp

    def _holds(self, state: FloatArray) -> bool:
        """Return whether the standing QP keeps the ZMP in the feet from this CoM state."""
        qp = self._standing_builder().build(state, self.support_polygon)
        return self._solver.solve(qp.problem).x is not None

    def _inputs(self, schedule: GaitSchedule, command: VelocityCommand) -> MpcInputs:
        cfg = self.config
        touchdown = self._walking_qp.touchdown_offsets(schedule.samples_into_step)
        yaws = self._heading + command.yaw_rate * touchdown
        support, swing = self._support, self._swing
        polygon = self.support_polygon
        if self._mode is GaitMode.STARTING:
            yaws[0] = swing.yaw
            separation = None
            reach = np.zeros(4)
        else:
            separation = (support.x, support.y, support.yaw)
            t_touch = (self._sample_start - self._time
                       + schedule.samples_to_touchdown * cfg.sample_period)
            reach = t_touch * self._foot_speeds
        # The command turns with the heading over the horizon.
        velocity = np.empty((cfg.horizon_samples, 2))
        if command.yaw_rate:
            sample_yaws = self._heading + command.yaw_rate * self._sample_times
            cos, sin = np.cos(sample_yaws), np.sin(sample_yaws)
            velocity[:, 0] = cos * command.forward - sin * command.lateral
            velocity[:, 1] = sin * command.forward + cos * command.lateral
        else:
            c, s = math.cos(self._heading), math.sin(self._heading)
            velocity[:] = (c * command.forward - s * command.lateral,
                           s * command.forward + c * command.lateral)
        past = np.array(self._history) if cfg.mean_velocity_samples > 1 else self._no_history
        step_reference = (self._step_reference(command, support.yaw, yaws, swing.side)
                          if self._builder(command).config.footstep_weight
                          else self._no_step_reference)
        return MpcInputs(
            com_x=self._com[:, 0].copy(), com_y=self._com[:, 1].copy(), schedule=schedule,
            support=polygon, separation_reference=separation, swing_position=swing.position,
            reach_yaw=support.yaw, reach=reach, footstep_yaws=yaws, first_side=swing.side,
            velocity_reference=velocity, past_positions=past, step_origin=support.position,
            step_reference=step_reference)

    def _step_reference(self, command: VelocityCommand, support_yaw: float,
                        yaws: FloatArray, first_side: Side) -> FloatArray:
        """Return the displacements f_j - f_(j-1) the command asks of the footsteps [m]."""
        cfg = self.config
        # A few footsteps: scalar arithmetic, cheaper than arrays this small.
        half_separation = cfg.foot_separation / 2.0
        forward = command.forward * cfg.step_duration
        wanted = np.empty((cfg.footstep_count, 2))
        before = support_yaw
        side = float(first_side)
        for j, yaw in enumerate(yaws.tolist()):
            turn = yaw - before
            heading = before + math.atan2(math.sin(turn), math.cos(turn)) / 2.0
            # The feet cannot come closer than y_sep: a sideways command is carried by the
            # leading foot's steps alone (2 T_step v_y each), the trailing foot closes to y_sep.
            lateral = (2.0 * command.lateral * cfg.step_duration
                       if side * command.lateral > 0.0 else 0.0)
            c, s = math.cos(heading), math.sin(heading)
            # Feet sit y_sep / 2 each side of the path: the stepping foot's side sets the
            # offset.
            offset = side * half_separation
            wanted[j, 0] = (c * forward - s * lateral
                            + offset * (-math.sin(yaw) - math.sin(before)))
            wanted[j, 1] = (s * forward + c * lateral
                            + offset * (math.cos(yaw) + math.cos(before)))
            before = yaw
            side = -side
        return wanted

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
            multipliers = self._walking_qp.shift_multipliers(multipliers, step_completed)
        self._previous = _Previous(jerks, footsteps, multipliers)
        return qp.pack(jerks, footsteps), multipliers

    def _fallback(self) -> tuple[FloatArray, FloatArray]:
        if self._previous is not None:
            return self._previous.jerks, self._previous.footsteps
        # No plan yet: hold still; footsteps stay where the feet are.
        n_f = self.config.footstep_count
        feet = [self._swing.position, self._support.position]
        return (np.zeros((self.config.horizon_samples, 2)),
                np.array([feet[j % 2] for j in range(n_f)]))

    @property
    def _sample_start(self) -> float:
        """Return the sample instant the current cycle belongs to (before a rewind's time)."""
        return self._time + self._interval - self.config.sample_period

    def _plan(self, jerks: FloatArray, footsteps: tuple[Footstep, ...], touchdown: FloatArray,
              polygon: SupportRectangle, status: PlanStatus, solution: QpSolution,
              setup_time: float, pred: PredictionMatrices) -> WalkPlan:
        cfg = self.config
        positions, velocities, accelerations = pred.trajectory(self._com, jerks)
        zmp = positions - cfg.com_height / cfg.gravity * accelerations
        trajectory = self._trajectory(positions, velocities, accelerations, zmp, footsteps,
                                      touchdown)
        return WalkPlan(
            time=self._time, sample_period=cfg.sample_period, status=status,
            solve_status=solution.status, com_position=positions, com_velocity=velocities,
            com_acceleration=accelerations, zmp=zmp, jerks=jerks, footsteps=footsteps,
            touchdown_times=touchdown, support_foot=self._support, swing_foot=self._swing,
            lift_off_foot=self._lift_off, support_polygon=polygon,
            samples_into_step=self._samples_into_step, mode=self._mode, trajectory=trajectory,
            setup_time=setup_time, solve_time=solution.solve_time,
            iterations=solution.iterations)

    def _trajectory(self, positions: FloatArray, velocities: FloatArray,
                    accelerations: FloatArray, zmp: FloatArray,
                    footsteps: tuple[Footstep, ...], touchdown: FloatArray) -> WalkTrajectory:
        """Return the plan as the legs see it: CoM with z, ZMP and the steps."""
        cfg = self.config
        count = positions.shape[0]
        feet = {self._support.side: self._support, self._lift_off.side: self._lift_off}
        start_feet = (feet[Side.LEFT], feet[Side.RIGHT])
        planned = list(zip(footsteps, touchdown))
        weight_shift_end = None
        if self._mode is GaitMode.STARTING and planned:
            # Footstep 1 is the first support foot pinned in place: a weight shift, no step.
            weight_shift_end = float(planned.pop(0)[1])
        steps = []
        for foot, landing in planned:
            # (A quicker step than a whole one, after a push, lifts off when decided.)
            lift_off = max(float(landing) - cfg.swing_duration, self._lift_off_after)
            steps.append(Step(foot.side, lift_off, float(landing),
                              feet[foot.side], foot))
            feet[foot.side] = foot
        # Sample 1 is the next sample instant (sooner after a rewind), then every T.
        sample_times = np.empty(count)
        sample_times[0] = 0.0
        np.add(self._interval, self._sample_times[:count - 1] - cfg.sample_period,
               out=sample_times[1:])
        com = np.zeros((3, count, 3))
        com[0, :, :2], com[1, :, :2], com[2, :, :2] = positions, velocities, accelerations
        com[0, :, 2] = cfg.com_height
        return WalkTrajectory(
            start=self._time, sample_times=sample_times, com_position=com[0],
            com_velocity=com[1], com_acceleration=com[2], zmp=zmp,
            zmp_lag=cfg.com_height / cfg.gravity, feet=start_feet, steps=tuple(steps),
            weight_shift_end=weight_shift_end)

    def _advance_com(self, plan: WalkPlan) -> None:
        if self.config.mean_velocity_samples > 1:
            self._history.append(self._com[0].copy())
        if self.between_samples:
            for axis in (0, 1):
                self._com[:, axis] = self._axis.evaluate(self._com[:, axis],
                                                         plan.jerks[0, axis], self._interval)
        else:
            # Both axes at once: x(k+1) = A x(k) + B u(k), a column per axis.
            self._com = self._transition @ self._com + self._input[:, None] * plan.jerks[0]
        self._time += self._interval

    def _advance(self, plan: WalkPlan, yaw_rate: float) -> None:
        cfg = self.config
        self._advance_com(plan)
        self._heading += yaw_rate * cfg.sample_period
        target = plan.footsteps[0]
        remaining = cfg.samples_per_step - self._samples_into_step
        # The swing foot moves at constant speed towards the planned footstep and lands on it.
        step = (target.position - self._swing.position) / remaining
        yaw = self._swing.yaw + wrap_angle(target.yaw - self._swing.yaw) / remaining
        self._swing = Footstep(float(self._swing.x + step[0]), float(self._swing.y + step[1]),
                               yaw, self._swing.side)
        self._samples_into_step += 1
        if self._samples_into_step < cfg.samples_per_step:
            return
        landed = Footstep(target.x, target.y, target.yaw, target.side)
        if self._mode is not GaitMode.STARTING:
            self.steps_taken += 1  # (the starting step's footstep is a weight shift)
        self._feet[landed.side] = landed
        self._swing = self._lift_off = self._support
        self._support = landed
        self._samples_into_step = 0
        self._recovery_step = False
        was_starting = self._mode is GaitMode.STARTING
        self._mode = GaitMode.WALKING
        if not was_starting and self._can_stop():
            self._mode = GaitMode.STANDING
            self._previous = None

    def _can_stop(self) -> bool:
        """Return True when the robot may stand still now, at a touchdown."""
        if self._idle_samples < self.config.samples_per_step:
            return False
        if abs(wrap_angle(self._support.yaw - self._swing.yaw)) > STOP_MAX_YAW_DIFFERENCE:
            return False
        hull = double_support_rectangle(self._support, self._swing, self.config.foot_length,
                                        self.config.foot_width)
        if hull.half_width <= self.config.foot_width / 2.0:
            return False  # not side by side: no double-support polygon to stand on
        inner = SupportRectangle(hull.x, hull.y, hull.yaw, STOP_HULL_SHARE * hull.half_length,
                                 STOP_HULL_SHARE * hull.half_width)
        capture_point = self._com[0] + self._com[1] / self.config.omega
        return inner.distance_outside(capture_point) == 0.0

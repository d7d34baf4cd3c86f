"""
The servo-side supervisor: what leg_ik commands in every state, at every tick.

States: waiting for the first joint state; ramping from the measured joints to the standing
pose; standing before any trajectory; tracking the latest trajectory; finishing the current
step after the trajectories stopped; returning to the standing pose with a closing step of
its own (no foot slides). A plan is taken when it continues the tracked one, standing when
it starts from the stance, and during the start-up ramp when it has the robot where the
measured joints are (a leg_ik restarted mid-walk; :mod:`~mpc_walking.core.legs.stance`).
Each tick yields one command through the joint limiter, so whatever the state, the command
is finite, within the joint limits and one period's worth of motion from the last one.
Pure: the leg_ik node feeds it the time, the measured joints and the trajectories it
receives.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import enum
from typing import Protocol

from mpc_walking.core.errors import MpcWalkingError
from mpc_walking.core.legs.balance import TorsoAttitude
from mpc_walking.core.legs.joint_limiter import JointLimiter
from mpc_walking.core.legs.sampler import BodyTargets, TrajectorySampler
from mpc_walking.core.legs.servo_compensation import ServoCompensation
from mpc_walking.core.legs.stance import (
    closing_step,
    continues,
    matches_measured,
    MeasuredLegs,
    starts_from_stance,
)
from mpc_walking.core.legs.whole_body import PoseCommand
from mpc_walking.core.timing import is_fresh
from mpc_walking.core.trajectory import WalkTrajectory
from mpc_walking.core.validation import require_non_negative, require_positive
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
MAX_PENDING = 4
"""Plans kept between two ticks (more only arrive when the servo loop stalls)."""
COMMAND_RATE_FACTOR = 2.0
"""With the servo compensation, a command moves at most this many joint speed limits."""
SILENT_PLANNER = 0.3
"""A tracked plan not renewed for this long, while for as long only plans that do not
continue it arrive: its planner is gone (a planner sends one every 0.1 s) and another speaks
that did not take it over (a restarted planner plans on from it at its first refusal). The
tracked plan is then over, as after ``plan_timeout``: the step ends, the stance closes
[s]."""


class PoseSolver(Protocol):
    """Body targets, the torso attitude and the measured joints to joint targets."""

    def __call__(self, targets: BodyTargets, attitude: TorsoAttitude | None,
                 measured: FloatArray | None) -> PoseCommand:
        """Return the pose for these targets."""

    def restart(self) -> None:
        """Forget what was tied to the previous plan."""


class PlanDecision(enum.Enum):
    """What the supervisor did with a received plan."""

    ACCEPTED = 'accepted'
    NOT_CONTINUOUS = 'not_continuous'
    """It does not continue the tracked plan: a second planner, or a restarted one."""
    NOT_AT_STANCE = 'not_at_stance'
    """Standing, and the plan does not start from the stance (e.g. mid-stride)."""
    CLOSING_STANCE = 'closing_stance'
    """The robot is closing its stance after the plans stopped; plans wait for the end."""
    STOPPED = 'stopped'
    """The emergency stop holds the joints: plans are dropped."""


class ServoState(enum.Enum):
    """What the supervisor is doing."""

    WAITING = 'waiting'
    """No joint state yet (within ``startup_wait``): nothing is commanded."""
    RAMPING = 'ramping'
    """Moving from the measured joints to the standing pose."""
    STANDING = 'standing'
    """Holding the standing pose; no trajectory received yet."""
    TRACKING = 'tracking'
    """Following a fresh trajectory."""
    FINISHING_STEP = 'finishing_step'
    """Trajectories stopped mid-step: landing the swing foot on the last one."""
    RETURNING = 'returning'
    """Trajectories stopped: closing the stance with a step of its own, then standing."""
    HOLDING = 'holding'
    """The pose could not be computed: holding the last command."""
    EMERGENCY_STOP = 'emergency_stop'
    """Stopped: the last command held exactly until :meth:`LegSupervisor.reset_stop`."""


@dataclass(frozen=True)
class SupervisorConfig:
    """
    Timing of the supervisor.

    :param period: servo period [s].
    :param plan_timeout: a trajectory older than this is stale [s]. 1.5 s, half the
        plan's horizon: a planner stalled for up to about a second (a 1 s outage) is
        tracked on its last plan and continued by its next one, without closing the
        stance; at 0.5 s such an outage stopped the walk for 2.3 s (the closing step and
        a start from standing; ``docs/faults.md``).
    :param startup_ramp_time: duration of the start-up ramp to standing, at most [s].
    :param startup_ramp_speed: the start-up ramp's peak joint speed: the ramp lasts what
        the joint farthest from standing needs at this speed, plus what the servo
        compensation's largest offset (which the ramp brings in) needs, up to
        ``startup_ramp_time`` (0: always ``startup_ramp_time``) [rad/s]. A leg_ik
        restarted mid-walk finds the joints near standing: a fixed 2 s ramp kept the
        robot from walking for 2.9 s after the restart (docs/faults.md).
    :param startup_wait: how long to wait for a joint state before starting from the
        standing pose itself [s].
    """

    period: float = 0.005
    plan_timeout: float = 1.5
    startup_ramp_time: float = 2.0
    startup_ramp_speed: float = 1.0
    startup_wait: float = 0.5

    def __post_init__(self) -> None:
        require_positive('period', self.period)
        require_positive('plan_timeout', self.plan_timeout)
        require_non_negative('startup_ramp_time', self.startup_ramp_time)
        require_non_negative('startup_ramp_speed', self.startup_ramp_speed)
        require_non_negative('startup_wait', self.startup_wait)


@dataclass(frozen=True)
class ServoCommand:
    """
    One tick's joint command.

    :param positions: joint position commands, the configured joint order [rad] (with
        the servo compensation, when configured).
    :param velocities: the joint velocities the targets move at [rad/s].
    :param limited: True when the limiter changed the target.
    :param state: what the supervisor did.
    :param error: why the pose could not be computed (state HOLDING), else None.
    """

    positions: FloatArray
    velocities: FloatArray
    limited: bool
    state: ServoState
    error: str | None = None


def _smoothstep(x: float) -> float:
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


class LegSupervisor:
    """
    Decide every tick's joint command.

    :param config: timing.
    :param sampler: evaluates the trajectories.
    :param solve_pose: body targets and torso attitude -> joint targets (configured
        order).
    :param standing: the standing pose, configured order [rad].
    :param stance: the standing pose's body targets (feet and CoM relative to each other).
    :param limiter: the joint limiter.
    :param compensation: turns joint targets into servo commands (sag and lag), or None
        to command the targets themselves.
    :param measure_legs: the measured joints (configured order) to the legs' geometry, or
        None: a supervisor started mid-walk always ramps to standing first. With it, during
        the start-up ramp, a plan whose feet and CoM are where the joints have them
        (:func:`~mpc_walking.core.legs.stance.matches_measured`) is taken over at once: a
        leg_ik restarted while the planner walks on picks up the step the robot is in.
    """

    def __init__(self, config: SupervisorConfig, sampler: TrajectorySampler,
                 solve_pose: PoseSolver, standing: FloatArray, stance: BodyTargets,
                 limiter: JointLimiter, compensation: ServoCompensation | None = None,
                 measure_legs: Callable[[FloatArray], MeasuredLegs] | None = None) -> None:
        self.config = config
        self.sampler = sampler
        self.standing = standing
        self.stance = stance
        self.limiter = limiter
        self.compensation = compensation
        self._solve_pose = solve_pose
        self._measure_legs = measure_legs
        self._may_take_over = measure_legs is not None
        """Until the start-up ramp ends or a plan is decided: a plan may be taken over."""
        self._takeover_checked: WalkTrajectory | None = None
        self._refused_since: float | None = None
        """The first of the plans refused as not continuous since the last one accepted."""
        self._pending: list[WalkTrajectory] = []
        self._received_at: float | None = None
        self._started_at: float | None = None
        self._ramp_from: tuple[float, FloatArray] | None = None
        self._ramp_time = config.startup_ramp_time
        """This ramp's duration [s] (:meth:`_start_ramp`)."""
        self._closing: WalkTrajectory | None = None
        self.plan_decision: PlanDecision | None = None
        """What was done with the last plan received."""
        self.decisions = dict.fromkeys(PlanDecision, 0)
        """How many received plans ended each way."""
        self._last_tick: float | None = None
        self._last_command: FloatArray | None = None
        self._stopped = False
        self.state = ServoState.WAITING

    def emergency_stop(self) -> None:
        """
        Freeze the joints where they are commanded, from the next tick until a reset.

        The last command is repeated exactly (no limiter, no compensation, no plan): the
        servos hold their positions. Plans received meanwhile are dropped.
        """
        self._stopped = True

    @property
    def stopped(self) -> bool:
        """Return True while the emergency stop holds the joints."""
        return self._stopped

    @property
    def tracked_plan(self) -> WalkTrajectory | None:
        """
        Return the plan the legs follow (tracking it or finishing its step), or None.

        None while closing the stance (the legs' own step), standing or ramping. A planner
        whose plans are refused as not continuous takes it over, to plan its continuation.
        """
        if self._closing is not None or self._received_at is None:
            return None
        return self.sampler.trajectory

    def is_stepping(self, now: float) -> bool:
        """
        Return True while a step is under way or planned: the legs must not stop now.

        :param now: time [s].
        """
        if self.state is ServoState.RETURNING:
            return True
        trajectory = self.sampler.trajectory
        return (self.state in (ServoState.TRACKING, ServoState.FINISHING_STEP)
                and trajectory is not None and trajectory.next_step(now) is not None)

    def reset_stop(self, now: float) -> None:
        """
        Leave the emergency stop: ramp from the frozen pose to the standing one, then stand.

        The tracked plan is dropped; only a plan that starts from the stance is taken next.

        :param now: time [s].
        """
        if not self._stopped:
            return
        self._stopped = False
        self._may_take_over = False
        self._pending.clear()
        self._received_at = None
        self._closing = None
        self.sampler.reset()
        self._solve_pose.restart()
        if self.limiter.last is not None:
            self._start_ramp(now, self.limiter.last)

    def receive(self, trajectory: WalkTrajectory) -> None:
        """
        Take a trajectory; it is used from the next tick on.

        :param trajectory: a validated trajectory.
        """
        # Every plan is decided in arrival order (a second planner's must be seen to be
        # refused, not overwritten by the next one); a stalled servo loop keeps the last few.
        self._pending = [*self._pending[-(MAX_PENDING - 1):], trajectory]

    def tick(self, now: float, measured: FloatArray | None,
             attitude: TorsoAttitude | None = None,
             measured_velocity: FloatArray | None = None) -> ServoCommand | None:
        """
        Return this tick's command, or None while waiting for a first joint state.

        :param now: time [s].
        :param measured: the measured joints (configured order, finite) or None.
        :param attitude: the torso's measured attitude (fresh), or None: no balance
            feedback.
        :param measured_velocity: the measured joint velocities (configured order,
            finite) [rad/s], or None.
        :return: the command.
        """
        if self._started_at is None:
            self._started_at = now
        if self._stopped:
            return self._frozen(now)
        if self.limiter.last is None:
            if measured is None and now - self._started_at < self.config.startup_wait:
                return None
            self.limiter.reset(self.standing if measured is None else measured)
            assert self.limiter.last is not None
            self._start_ramp(now, self.limiter.last)
        # Never more than one period's worth of motion per command: after a stall (or the
        # first jump of a simulated clock) the joints must not leap towards the target.
        period = self.config.period
        elapsed = period if self._last_tick is None else now - self._last_tick
        dt = min(max(elapsed, 0.0), period)
        self._last_tick = now
        error = None
        try:
            pose = self._target(now, attitude, measured)
            target = pose.positions
        except MpcWalkingError as exc:
            self.state, error = ServoState.HOLDING, str(exc)
            pose = None
            assert self.limiter.last is not None
            target = self.limiter.last
        positions, velocities, limited = self.limiter.limit(target, dt)
        if self.compensation is not None:
            # The servo's own command leads the (limited) target and holds it against
            # gravity; the joint limits bound it too.
            plan, share = (positions, 0.5) if pose is None else (pose.plan, pose.left_share)
            acceleration = None if pose is None else pose.com_acceleration
            command = np.clip(
                self.compensation.command(positions, plan, share, self._ramp_progress(now),
                                          measured, acceleration, measured_velocity),
                self.limiter.lower, self.limiter.upper)
            if self._last_command is not None:
                # The lead lets the command outrun the joint, never by more than this.
                step = COMMAND_RATE_FACTOR * self.limiter.velocity * dt
                command = np.clip(command, self._last_command - step,
                                  self._last_command + step)
            self._last_command = positions = command
        return ServoCommand(positions, velocities, limited, self.state, error)

    def _frozen(self, now: float) -> ServoCommand | None:
        """Return the emergency stop's command: the last one, exactly (None before any)."""
        self._last_tick = now
        self.state = ServoState.EMERGENCY_STOP
        for _ in self._pending:
            self.decisions[PlanDecision.STOPPED] += 1
        if self._pending:
            self.plan_decision = PlanDecision.STOPPED
        self._pending.clear()
        held = self._last_command if self._last_command is not None else self.limiter.last
        if held is None:
            return None
        return ServoCommand(held.copy(), np.zeros_like(held), False, self.state)

    def _start_ramp(self, now: float, q0: FloatArray) -> None:
        """Begin the ramp from ``q0`` to standing, as long as its largest move needs."""
        self._ramp_from = (now, q0.copy())
        config = self.config
        self._ramp_time = config.startup_ramp_time
        if config.startup_ramp_speed > 0.0:
            distance = float(np.max(np.abs(self.standing - q0), initial=0.0))
            if self.compensation is not None:
                servo = self.compensation.servo
                distance += servo.torque_limit / servo.stiffness
            # A smoothstep peaks at 1.5 times its mean speed.
            self._ramp_time = min(self._ramp_time,
                                  1.5 * distance / config.startup_ramp_speed)

    def _ramp_progress(self, now: float) -> float:
        """Return how far the start-up ramp is, 1 after it."""
        if self._ramp_from is None or self._ramp_time <= 0.0:
            return 1.0
        return _smoothstep((now - self._ramp_from[0]) / self._ramp_time)

    def _target(self, now: float, attitude: TorsoAttitude | None,
                measured: FloatArray | None) -> PoseCommand:
        if self._ramp_from is not None:
            start, q0 = self._ramp_from
            ramp = self._ramp_time
            if ramp > 0.0 and now - start < ramp and not self._take_over(now, measured):
                self.state = ServoState.RAMPING
                return PoseCommand.joint_space(
                    q0 + _smoothstep((now - start) / ramp) * (self.standing - q0))
            self._ramp_from = None
            self._may_take_over = False
        for plan in self._pending:
            self.plan_decision = self._decide(plan, now)
            self.decisions[self.plan_decision] += 1
        self._pending.clear()
        if self._closing is not None:
            targets = self.sampler.sample(now)
            if now < self._closing.end and targets is not None:
                self.state = ServoState.RETURNING
                return self._solve_pose(targets, attitude, measured)
            self._closing = None
            self.sampler.reset()
        if self._received_at is None:
            self.state = ServoState.STANDING
            return PoseCommand.joint_space(self.standing)
        fresh = is_fresh(self._received_at, now, self.config.plan_timeout)
        swing_end = self.sampler.current_touchdown()
        finishing = swing_end is not None and self._received_at <= now < swing_end
        targets = self.sampler.sample(now) if fresh or finishing else None
        if targets is not None:
            self.state = ServoState.TRACKING if fresh else ServoState.FINISHING_STEP
            return self._solve_pose(targets, attitude, measured)
        # The plans stopped and the last step has landed: close the stance with a step.
        self._received_at = None
        last = self.sampler.sample(now)
        if last is None or last.swing is not None:
            self.sampler.reset()
            self.state = ServoState.STANDING
            return PoseCommand.joint_space(self.standing)
        self._closing = closing_step(now, last, self.stance)
        self.sampler.set_trajectory(self._closing, now)
        self.state = ServoState.RETURNING
        targets = self.sampler.sample(now)
        assert targets is not None
        return self._solve_pose(targets, attitude, measured)

    def _take_over(self, now: float, measured: FloatArray | None) -> bool:
        """
        During the start-up ramp: take the latest plan if the robot is where it has it.

        Each plan is checked once, on the tick after it arrived. Taken, the ramp ends (the
        limiter goes on from the measured joints) and the plans before it are not entered.
        """
        if (not self._may_take_over or self._measure_legs is None or measured is None
                or not self._pending or self._pending[-1] is self._takeover_checked):
            return False
        plan = self._takeover_checked = self._pending[-1]
        self.sampler.reset()
        self.sampler.set_trajectory(plan, now)
        targets = self.sampler.sample(now)
        if targets is None or not matches_measured(targets, self._measure_legs(measured)):
            self.sampler.reset()
            return False
        for _older in self._pending[:-1]:
            self.decisions[PlanDecision.NOT_AT_STANCE] += 1
        self._pending.clear()
        self._solve_pose.restart()
        self._received_at = now
        self.plan_decision = PlanDecision.ACCEPTED
        self.decisions[PlanDecision.ACCEPTED] += 1
        self._may_take_over = False
        return True

    def _decide(self, plan: WalkTrajectory, now: float) -> PlanDecision:
        """Accept a plan that continues the tracked one, or that starts from the stance."""
        if self._closing is not None:
            # Not even a plan that takes the closing step over: started from its moving CoM
            # (a weight shift against it) the robot fell in the physics soak (docs/faults.md).
            return PlanDecision.CLOSING_STANCE
        tracked = self.sampler.trajectory
        if self._received_at is not None and tracked is not None:
            if not continues(tracked, plan, now):
                if self._refused_since is None:
                    self._refused_since = now
                if (now - self._received_at > SILENT_PLANNER
                        and now - self._refused_since >= SILENT_PLANNER):
                    self._received_at = min(self._received_at,
                                            now - self.config.plan_timeout)
                return PlanDecision.NOT_CONTINUOUS
            self.sampler.set_trajectory(plan, now)
        else:
            if not starts_from_stance(plan, now, self.stance):
                return PlanDecision.NOT_AT_STANCE
            # A new stance: the plan's world frame is its own; nothing carries over.
            self.sampler.reset()
            self._solve_pose.restart()
            self.sampler.set_trajectory(plan, now)
        self._received_at = now
        self._refused_since = None
        return PlanDecision.ACCEPTED

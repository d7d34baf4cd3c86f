"""
The walk planner's state-feedback policy: when and how the measured CoM corrects the plan.

The measurement is :class:`~mpc_walking.core.estimation.state_estimator.StateEstimator`'s:
the CoM position and velocity relative to the sole that really supports the robot, from
the latest joint state (positions, velocities) and IMU (orientation, gyro). It is put in
the plan's world at the plan's pose of that foot (so the plan's own footsteps anchor it)
and blended into the predicted state with fixed gains, through an
:class:`~mpc_walking.core.estimation.innovation_gate.InnovationGate` (a persistent bias
taken out, the rest bounded). Stale, missing or invalid measurements leave the prediction
alone, and the status says why.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import enum
import math

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.estimation.innovation_gate import innovation_gate, InnovationGate
from mpc_walking.core.estimation.state_estimator import Contact, StateEstimate, StateEstimator
from mpc_walking.core.geometry import rotate_planar
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.timing import is_fresh
from mpc_walking.core.validation import require_non_negative, require_positive
from mpc_walking.core.walk_types import Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class FeedbackStatus(enum.Enum):
    """What the state feedback did this cycle."""

    OFF = 'off'
    OK = 'ok'
    NO_MEASUREMENTS = 'no measurements: prediction only'
    STALE = 'stale measurements: prediction only'
    INVALID = 'invalid measurements: prediction only'
    NOT_FOLLOWING = 'the robot does not follow the plan'
    """The capture point error lasted longer than a push: not a push, no recovery."""

    @property
    def is_fault(self) -> bool:
        """Return True when feedback is on but could not be applied."""
        return self not in (FeedbackStatus.OFF, FeedbackStatus.OK)


@dataclass(frozen=True)
class JointMeasurement:
    """
    A joint state as received.

    :param time: when it was received [s].
    :param positions: joint name -> position [rad]; may hold NaN (then invalid).
    :param velocities: joint name -> velocity [rad/s] (empty when not measured).
    """

    time: float
    positions: dict[str, float]
    velocities: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class ImuMeasurement:
    """
    An IMU orientation as received.

    :param time: when it was received [s].
    :param orientation: torso quaternion ``(x, y, z, w)`` in the world frame.
    :param angular_velocity: gyro, torso frame [rad/s].
    """

    time: float
    orientation: FloatArray
    angular_velocity: FloatArray = field(default_factory=lambda: np.zeros(3))


@dataclass(frozen=True)
class StateFeedbackConfig:
    """
    How the measured CoM state corrects the plan (:class:`StateFeedback`).

    :param gain: blend gain of the measured CoM position into the prediction [-].
    :param velocity_gain: blend gain of the measured CoM velocity [-].
    :param timeout: measurements older than this are stale: the prediction is used [s].
    :param push_threshold: a measured capture point this far from the predicted one is a
        push, and the planner recovers (0: never) [m].
    :param push_gain: the blend gain (position and velocity) while a push is detected, if
        higher than the others [-].
    :param bias_time: time constant of the innovation's bias estimate, which is not blended
        in (0: none) [s]. 0.3 s, with the bound, from the kinematic soak with leg_ik's
        servo compensation on (fallback plans in its first 41 s: 155 without the gate, 58
        at 1 s, 3 at 0.3 s with a 10 mm bound, 0 with 5 mm). With leg_ik's servo loop of
        2026-12-24 the randomized robots need it too: 2 falls in the first 40 draws (30 s)
        with the gate, 14 without (``docs/robustness.md``).
    :param innovation_bound: the largest capture-point innovation blended in (0: no bound)
        [m]. 3 mm: with 5 mm the kinematic soak with leg_ik's servo compensation still had
        2 plans of 600 s from a reduced correction on one seed of three (the lead, which
        changes with the pose within a step, left at the bound in one direction cycle
        after cycle); with 3 mm none on four seeds, and the randomized robots no worse
        (``docs/timing.md``, ``docs/robustness.md``). The price: the nominal robot's
        largest torso tilt in the trial table 1.6 deg, 0.9 with 5 mm (``docs/physics.md``).
    :raises ConfigError: when a gain is outside [0, 1] or the timeout is not positive.
    """

    gain: float = 0.3
    velocity_gain: float = 0.3
    timeout: float = 0.2
    push_threshold: float = 0.0
    push_gain: float = 0.0
    bias_time: float = 0.3
    innovation_bound: float = 0.003

    def __post_init__(self) -> None:
        for name in ('gain', 'velocity_gain', 'push_gain'):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ConfigError(name, value, 'within [0, 1]')
        require_positive('timeout', self.timeout)
        for name in ('push_threshold', 'bias_time', 'innovation_bound'):
            require_non_negative(name, getattr(self, name))


def fresh_estimate(estimator: StateEstimator, now: float, timeout: float,
                   joints: JointMeasurement | None, imu: ImuMeasurement | None
                   ) -> StateEstimate | FeedbackStatus:
    """
    Return the state estimate from the latest measurements, or why there is none.

    :param estimator: the estimator.
    :param now: the time [s].
    :param timeout: measurements older than this are stale [s].
    :param joints: the latest joint state, if any.
    :param imu: the latest IMU reading, if any.
    :return: the estimate; NO_MEASUREMENTS, STALE or INVALID.
    """
    if joints is None or imu is None:
        return FeedbackStatus.NO_MEASUREMENTS
    if not is_fresh(min(joints.time, imu.time), now, timeout):
        return FeedbackStatus.STALE
    estimate = estimator.estimate(joints.positions, joints.velocities, imu.orientation,
                                  imu.angular_velocity)
    return FeedbackStatus.INVALID if estimate is None else estimate


class StateFeedback:
    """
    Correct the planner's CoM state from measurements.

    :param estimator: the state estimator.
    :param gain: blend gain of the measured position into the prediction, in [0, 1] [-].
    :param timeout: measurements older than this are stale [s].
    :param velocity_gain: blend gain of the measured velocity, in [0, 1] [-].
    :param push_threshold: a measured capture point this far from the predicted one is a
        push: the planner recovers (:meth:`WalkPlanner.begin_recovery`); None: never [m].
        Walking undisturbed on the simulated robot it stays under 21 mm.
    :param push_gain: the blend gain (position and velocity) when a push is detected, if
        higher than the others, in [0, 1] [-].
    :param gate: what of the innovation is blended in outside a push (default: all of it).
    """

    def __init__(self, estimator: StateEstimator, gain: float, timeout: float,
                 velocity_gain: float = 0.0, push_threshold: float | None = None,
                 push_gain: float = 0.0, gate: InnovationGate | None = None) -> None:
        require_positive('measurement_timeout', timeout)
        if push_threshold is not None:
            require_positive('push_threshold', push_threshold)
        self.gate = gate
        self.estimator = estimator
        self.gain = gain
        self.velocity_gain = velocity_gain
        self.timeout = timeout
        self.push_threshold = push_threshold
        self.push_gain = push_gain
        self.capture_error = 0.0
        """The last distance between the measured and the predicted capture point [m]."""
        self.pushes = 0
        """Cycles a push was detected in."""
        self._pushed_cycles = 0.0
        self.restarts = 0
        """Times the plan started over standing (the robot did not follow it)."""
        self.replans = 0
        """Re-plans between samples (:meth:`check`)."""
        self.contact: Contact | None = None
        self.estimate: StateEstimate | None = None
        self._frame = (Side.LEFT, 0.0)
        """The last measurement's support foot and its heading in the plan [rad]."""

    @classmethod
    def from_config(cls, estimator: StateEstimator, config: StateFeedbackConfig,
                    omega: float) -> StateFeedback:
        """
        Return the state feedback a configuration describes.

        :param estimator: the state estimator.
        :param config: gains, timeout, push detection and the innovation gate.
        :param omega: the LIPM's natural frequency sqrt(g / h) (the gate's capture point)
            [1/s].
        :return: the feedback.
        """
        return cls(estimator, config.gain, config.timeout, config.velocity_gain,
                   config.push_threshold or None, config.push_gain,
                   innovation_gate(config.bias_time, config.innovation_bound, omega))

    def set_gains(self, config: StateFeedbackConfig) -> None:
        """
        Take the blend gains of a new configuration (the others are read-only).

        :param config: the configuration.
        """
        self.gain = config.gain
        self.velocity_gain = config.velocity_gain
        self.push_gain = config.push_gain

    def correct(self, planner: WalkPlanner, now: float, joints: JointMeasurement | None,
                imu: ImuMeasurement | None) -> FeedbackStatus:
        """
        Blend the measured CoM into the planner's state, or say why it cannot.

        :param planner: the planner, corrected in place.
        :param now: time [s].
        :param joints: the latest joint state, or None.
        :param imu: the latest IMU reading, or None.
        :return: what was done.
        """
        measured = self._measure(planner, now, joints, imu)
        if isinstance(measured, FeedbackStatus):
            return measured
        position, velocity = measured
        error = self._capture_error(planner, planner.com_state, position, velocity)
        status = FeedbackStatus.OK
        pushed = self.push_threshold is not None and self.capture_error > self.push_threshold
        # Cycles with the error, fading at half the rate without it (a push's error dips as
        # the robot sways back, and rises again).
        self._pushed_cycles = (self._pushed_cycles + 1.0 if pushed
                               else max(0.0, self._pushed_cycles - 0.5))
        if pushed:
            # A push is over within the recovery; an error that outlasts it is a robot that
            # does not follow the plan (legs standing while the plan walks): recovering from
            # it would only free the footsteps for ever.
            if not self._outlasted(planner):
                self.pushes += 1
                planner.begin_recovery(error, (position, velocity))
                self._blend(planner, position, velocity, pushed=True)
                return status
            else:
                status = FeedbackStatus.NOT_FOLLOWING
                if self._pushed_cycles * planner.config.sample_period > (
                        2.0 * planner.config.recovery_time):
                    # The legs stand while the plan walks on: start over from a stance
                    # about the measured CoM, which the legs will take.
                    planner.correct_com(position, 1.0, velocity, 1.0)
                    planner.stand_again()
                    if self.gate is not None:
                        self.gate.reset()
                    self.restarts += 1
                    self._pushed_cycles = 0.0
                    return status
        if self.gate is not None and not planner.recovering:
            # In a push's recovery the plan needs the robot's real state, all of it.
            predicted = planner.com_state
            admitted = self.gate.admit(position - predicted[0], velocity - predicted[1],
                                       planner.config.sample_period, *self._frame)
            position = predicted[0] + admitted.position
            velocity = predicted[1] + admitted.velocity
        self._blend(planner, position, velocity, pushed=False)
        return status

    def check(self, planner: WalkPlanner, now: float, offset: float,
              joints: JointMeasurement | None, imu: ImuMeasurement | None) -> bool:
        """
        Between two MPC samples, look for a push; when there is one, prepare a re-plan.

        The measured capture point is compared with the last plan's at ``offset``; beyond
        the push threshold the planner is rewound to that time (:meth:`WalkPlanner.rewind`),
        corrected and put in recovery: the caller then calls ``planner.step`` at once, and
        the QP's first interval ends at the next sample.

        :param planner: the planner.
        :param now: time [s].
        :param offset: time since the planner's last plan [s].
        :param joints: the latest joint state, or None.
        :param imu: the latest IMU reading, or None.
        :return: True when the planner is ready for the re-plan.
        """
        if self.push_threshold is None:
            return False
        predicted = planner.state_at(offset)
        measured = self._measure(planner, now, joints, imu)
        if predicted is None or isinstance(measured, FeedbackStatus):
            return False
        position, velocity = measured
        error = self._capture_error(planner, predicted, position, velocity)
        if self.capture_error <= self.push_threshold or self._outlasted(planner):
            return False
        if not planner.rewind(offset):
            return False
        self.replans += 1
        self._blend(planner, position, velocity, pushed=True)
        planner.begin_recovery(error, (position, velocity))
        return True

    @property
    def support(self) -> Side:
        """Return the foot the last measurement was taken from (in the plan's terms)."""
        return self._frame[0]

    def _blend(self, planner: WalkPlanner, position: FloatArray, velocity: FloatArray,
               pushed: bool) -> None:
        """Move the planner's state towards the measured one (more when pushed)."""
        boost = self.push_gain if pushed else 0.0
        planner.correct_com(position, max(self.gain, boost), velocity,
                            max(self.velocity_gain, boost))

    def _measure(self, planner: WalkPlanner, now: float, joints: JointMeasurement | None,
                 imu: ImuMeasurement | None
                 ) -> FeedbackStatus | tuple[FloatArray, FloatArray]:
        """Return the measured CoM position and velocity in the plan's world, or why not."""
        estimate = fresh_estimate(self.estimator, now, self.timeout, joints, imu)
        if isinstance(estimate, FeedbackStatus):
            return estimate
        self.contact, self.estimate = estimate.contact, estimate
        com, com_velocity = estimate.com[:2], estimate.com_velocity[:2]
        side = estimate.support
        if planner.swing_foot_in_air and side is not planner.state.support.side:
            # The weight is on the foot the plan has in the air (it touches down early):
            # where it is, the plan does not say (its lift-off pose is a step behind). The
            # plan's support foot has not moved: the CoM from there, through the legs'
            # kinematics. (Before its lift-off, the plan's pose of that foot holds.)
            turn = -estimate.other_yaw
            com = rotate_planar(turn, com - estimate.other_sole[:2])
            com_velocity = rotate_planar(turn, com_velocity)
            side = side.other
        foot = planner.state.planned_foot(side)
        self._frame = (side, foot.yaw)
        position = foot.position + rotate_planar(foot.yaw, com)
        velocity = rotate_planar(foot.yaw, com_velocity)
        return position, velocity

    def _capture_error(self, planner: WalkPlanner, predicted: FloatArray, position: FloatArray,
                       velocity: FloatArray) -> FloatArray:
        """Return the measured minus the predicted capture point, and keep its length [m]."""
        omega = math.sqrt(planner.config.gravity / planner.config.com_height)
        error = (position - predicted[0]) + (velocity - predicted[1]) / omega
        self.capture_error = float(np.hypot(*error))
        return np.asarray(error, dtype=np.float64)

    def _outlasted(self, planner: WalkPlanner) -> bool:
        """Return True when the error has lasted longer than a push's recovery."""
        return self._pushed_cycles * planner.config.sample_period > planner.config.recovery_time

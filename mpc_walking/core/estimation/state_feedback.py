"""
The walk planner's state-feedback policy: when and how the measured CoM corrects the plan.

The measurement is :class:`~mpc_walking.core.estimation.state_estimator.StateEstimator`'s:
the CoM position and velocity relative to the sole that really supports the robot, from
the latest joint state (positions, velocities) and IMU (orientation, gyro). It is put in
the plan's world at the plan's pose of that foot (so the plan's own footsteps anchor it)
and blended into the predicted state with fixed gains. Stale, missing or invalid
measurements leave the prediction alone, and the status says why.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import enum
import math

from mpc_walking.core.estimation.state_estimator import Contact, StateEstimate, StateEstimator
from mpc_walking.core.geometry import rotate_planar
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.timing import is_fresh
from mpc_walking.core.validation import require_positive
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
    """

    def __init__(self, estimator: StateEstimator, gain: float, timeout: float,
                 velocity_gain: float = 0.0, push_threshold: float | None = None) -> None:
        require_positive('measurement_timeout', timeout)
        if push_threshold is not None:
            require_positive('push_threshold', push_threshold)
        self.estimator = estimator
        self.gain = gain
        self.velocity_gain = velocity_gain
        self.timeout = timeout
        self.push_threshold = push_threshold
        self.capture_error = 0.0
        """The last distance between the measured and the predicted capture point [m]."""
        self.pushes = 0
        """Cycles a push was detected in."""
        self._pushed_cycles = 0.0
        self.restarts = 0
        """Times the plan started over standing (the robot did not follow it)."""
        self.contact: Contact | None = None
        self.estimate: StateEstimate | None = None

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
        if joints is None or imu is None:
            return FeedbackStatus.NO_MEASUREMENTS
        if not is_fresh(min(joints.time, imu.time), now, self.timeout):
            return FeedbackStatus.STALE
        estimate = self.estimator.estimate(joints.positions, joints.velocities,
                                           imu.orientation, imu.angular_velocity)
        if estimate is None:
            return FeedbackStatus.INVALID
        self.contact, self.estimate = estimate.contact, estimate
        foot = planner.planned_foot(estimate.support)
        position = foot.position + rotate_planar(foot.yaw, estimate.com[:2])
        velocity = rotate_planar(foot.yaw, estimate.com_velocity[:2])
        predicted = planner.com_state
        omega = math.sqrt(planner.config.gravity / planner.config.com_height)
        error = (position - predicted[0]) + (velocity - predicted[1]) / omega
        self.capture_error = float(np.hypot(*error))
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
            lasted = self._pushed_cycles * planner.config.sample_period
            if lasted <= planner.config.recovery_time:
                self.pushes += 1
                planner.begin_recovery(error)
            else:
                status = FeedbackStatus.NOT_FOLLOWING
                if lasted > 2.0 * planner.config.recovery_time:
                    # The legs stand while the plan walks on: start over from a stance
                    # about the measured CoM, which the legs will take.
                    planner.correct_com(position, 1.0, velocity, 1.0)
                    planner.stand_again()
                    self.restarts += 1
                    self._pushed_cycles = 0.0
                    return status
        planner.correct_com(position, self.gain, velocity, self.velocity_gain)
        return status

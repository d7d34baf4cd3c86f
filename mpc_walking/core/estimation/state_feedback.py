"""
The walk planner's state-feedback policy: when and how a measured CoM corrects the plan.

The measurement is the forward-kinematics CoM of :class:`ComEstimator`, from the latest joint
state and IMU orientation; it is used only when both are fresh and valid, and blended into
the planner's predicted CoM position with a fixed gain. Otherwise the planner runs on its
prediction and the status says why.
"""

from __future__ import annotations

from dataclasses import dataclass
import enum

from mpc_walking.core.estimation.com_estimator import ComEstimator
from mpc_walking.core.planning.planner import WalkPlanner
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
    """

    time: float
    positions: dict[str, float]


@dataclass(frozen=True)
class ImuMeasurement:
    """
    An IMU orientation as received.

    :param time: when it was received [s].
    :param orientation: torso quaternion ``(x, y, z, w)`` in the world frame.
    """

    time: float
    orientation: FloatArray


class StateFeedback:
    """
    Correct the planner's CoM from measurements.

    :param estimator: the forward-kinematics CoM estimator.
    :param gain: blend gain of the measurement into the prediction, in [0, 1] [-].
    :param timeout: measurements older than this are stale [s].
    """

    def __init__(self, estimator: ComEstimator, gain: float, timeout: float) -> None:
        require_positive('measurement_timeout', timeout)
        self.estimator = estimator
        self.gain = gain
        self.timeout = timeout

    def correct(self, planner: WalkPlanner, now: float, joints: JointMeasurement | None,
                imu: ImuMeasurement | None) -> FeedbackStatus:
        """
        Blend the measured CoM into the planner's state, or say why it cannot.

        :param planner: the planner, corrected in place.
        :param now: time [s].
        :param joints: the latest joint state, or None.
        :param imu: the latest IMU orientation, or None.
        :return: what was done.
        """
        if joints is None or imu is None:
            return FeedbackStatus.NO_MEASUREMENTS
        if now - min(joints.time, imu.time) > self.timeout:
            return FeedbackStatus.STALE
        estimate = self.estimator.estimate(joints.positions, imu.orientation,
                                           planner.support_foot)
        if estimate is None:
            return FeedbackStatus.INVALID
        planner.correct_com(estimate, self.gain)
        return FeedbackStatus.OK

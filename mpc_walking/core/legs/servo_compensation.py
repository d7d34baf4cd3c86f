"""
Joint commands a position servo can follow: its sag and its lag accounted for.

A hobby position servo is a spring to its target, ``tau = k (q_cmd - q) - b dq/dt``,
driving the link and its rotor inertia J. Commanded the pose itself it sags under gravity
(a 1 N m knee load is 0.05 rad on a 21 N m/rad servo) and lags by ``b / k`` (51 ms on
the OP3's). The command adds the torque the servo must make, divided by its stiffness:

    q_cmd = q + (tau_static + b dq/dt + J d2q/dt2) / k

``tau_static`` holds the commanded configuration against gravity with the weight shared
between the soles as planned. The velocity is the targets' finite difference, the
acceleration the planned joints' second difference (the balance feedback's would amplify
sensor noise). Where joint_states carry velocities, ``tracking_damping`` times the
velocity error (target rate minus measured) is added too: damping the servo may lack. The
added torque is bounded by the servo's torque limit: the command is the target plus at
most ``torque_limit / k`` (0.24 rad here).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.validation import require_non_negative, require_positive
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ServoModel:
    """
    The position servos, as a spring and damper on a rotor inertia.

    :param stiffness: k [N m/rad].
    :param damping: b [N m s/rad].
    :param armature: J, reflected rotor inertia [kg m^2].
    :param torque_limit: the torque the compensation may add at most [N m].
    :param torque_filter_time: time constant smoothing the static torques (they change
        step-wise at lift-off and touchdown) [s].
    :param tracking_gain: share of the measured tracking error (last target minus the
        measured joint) added to the command: an outer loop that makes the servo stiffer
        than the model assumes, and corrects a stiffness the model gets wrong [-].
    :param tracking_filter_time: time constant of the low-pass on that error (0: none) [s].
    :param tracking_lag: how long the measured joints are taken to lag behind their
        targets (command latency, sensor age, the servo's own lag): the tracking error
        compares them with the target of that long ago, at least the last one [s].
    :param tracking_damping: damping added through the command on the joint velocity
        error (the targets' rate minus the measured velocity) [N m s/rad]: a servo less
        damped than the model otherwise rings at its own frequency in the swing. (The
        tracking loop above, 0 by default, closes on a measurement some milliseconds old
        and takes about ``tracking_gain x stiffness x delay`` of damping away instead;
        docs/robustness.md.)
    """

    stiffness: float = 21.1
    damping: float = 1.084
    armature: float = 0.045
    torque_limit: float = 5.0
    torque_filter_time: float = 0.02
    tracking_gain: float = 0.0
    tracking_filter_time: float = 0.0
    tracking_lag: float = 0.0
    tracking_damping: float = 0.5

    def __post_init__(self) -> None:
        require_positive('stiffness', self.stiffness)
        require_positive('torque_limit', self.torque_limit)
        for name in ('damping', 'armature', 'torque_filter_time', 'tracking_gain',
                     'tracking_filter_time', 'tracking_lag', 'tracking_damping'):
            require_non_negative(name, getattr(self, name))


class ServoCompensation:
    """
    Turn joint targets into servo commands that reach them.

    :param model: the robot model (for the static torques).
    :param joint_order: names of the commanded joints.
    :param servo: the servo model.
    :param period: command period [s].
    """

    def __init__(self, model: RobotModel, joint_order: tuple[str, ...], servo: ServoModel,
                 period: float) -> None:
        require_positive('period', period)
        self.model = model
        self.joint_order = joint_order
        self.servo = servo
        self.period = period
        self._velocity_index = model.velocity_indices(joint_order)
        self._plan: list[FloatArray] = []
        # The last targets, ``tracking_lag`` of them (at least one): the newest is
        # differentiated, the oldest is the one the measured joints answer.
        self._targets: deque[FloatArray] = deque(
            maxlen=max(1, round(servo.tracking_lag / period)))
        self._torque: FloatArray | None = None
        self._tracking: FloatArray | None = None

    def reset(self) -> None:
        """Forget the history (after a jump of the targets: nothing to differentiate)."""
        self._plan.clear()
        self._targets.clear()
        self._torque = None
        self._tracking = None

    def command(self, target: FloatArray, plan: FloatArray, left_share: float,
                scale: float = 1.0, measured: FloatArray | None = None,
                com_acceleration: FloatArray | None = None,
                measured_velocity: FloatArray | None = None) -> FloatArray:
        """
        Return the servo command for this period.

        :param target: the joint targets (plan and feedback, through the limiter),
            configured order [rad].
        :param plan: the planned part of them (their second difference is smooth) [rad].
        :param left_share: share of the weight on the left sole [0, 1].
        :param scale: share of the compensation applied, in [0, 1] (ramped in at start-up:
            the servos' previous command is unknown).
        :param measured: the measured joints, configured order [rad], or None.
        :param com_acceleration: the planned CoM acceleration, torso heading frame
            [m/s^2], or None (static).
        :param measured_velocity: the measured joint velocities, configured order
            [rad/s], or None (no damping added).
        :return: the command [rad] (not clipped to the joint limits).
        """
        servo, dt = self.servo, self.period
        self._plan = [plan.copy(), *self._plan[:2]]
        torque = self._static_torque(target, left_share, com_acceleration)
        if measured is not None and self._targets and servo.tracking_gain > 0.0:
            # Against the target it answers: compared with the last one, a moving joint's
            # lag reads as an error, and fed back it leads the command by as much.
            error = self._targets[0] - measured
            if self._tracking is not None and servo.tracking_filter_time > 0.0:
                # Low-passed: the outer loop corrects a stiffness the model gets wrong
                # (a slow sag); at the servo's own frequencies, with a measurement's age,
                # it made every servo stiffer, and stiff servos with latency fall.
                error = self._tracking + min(1.0, dt / servo.tracking_filter_time) * (
                    error - self._tracking)
            self._tracking = error
            torque = torque + servo.tracking_gain * servo.stiffness * error
        if self._targets:
            rate = (target - self._targets[-1]) / dt
            torque = torque + servo.damping * rate
            if measured_velocity is not None and servo.tracking_damping > 0.0:
                torque = torque + servo.tracking_damping * (rate - measured_velocity)
        if len(self._plan) == 3:
            acceleration = (self._plan[0] - 2.0 * self._plan[1] + self._plan[2]) / dt ** 2
            torque = torque + servo.armature * acceleration
        self._targets.append(target.copy())
        torque = scale * np.clip(torque, -servo.torque_limit, servo.torque_limit)
        return np.asarray(target + torque / servo.stiffness, dtype=np.float64)

    def _static_torque(self, target: FloatArray, left_share: float,
                       com_acceleration: FloatArray | None) -> FloatArray:
        model = self.model
        q = model.set_joint_positions(model.neutral, self.joint_order, target)
        torque = model.static_torques(q, left_share, com_acceleration)[self._velocity_index]
        tau = self.servo.torque_filter_time
        if self._torque is not None and tau > 0.0:
            torque = self._torque + (torque - self._torque) * min(1.0, self.period / tau)
        self._torque = torque
        return torque

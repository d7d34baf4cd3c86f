"""
The robot's CoM relative to the foot that really supports it, from encoders and the IMU.

Forward kinematics with the torso attitude from the IMU puts both soles and the CoM in a
gravity-aligned frame at the torso. The support foot is the lower sole (a robot without
foot sensors has no better evidence); both feet support when their heights differ by
less than ``contact_band``, with hysteresis so that a foot rolling on an edge does not
chatter, and in double support after a step the CoM stays expressed from the sole that
supported last (before any step, the lower one). The CoM velocity relative to the support
sole comes from the joint velocities and the gyro through the Jacobians (the unknown base
velocity cancels: the sole does not move), not from differences of positions, so it does
not lag.

Everything is expressed in the support sole's heading frame (yaw of the sole, gravity
up): that is what the planner, which knows where it planned that foot, needs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import enum
import math

from mpc_walking.core.geometry import quaternion_rotation, yaw_rotation
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.validation import require_positive
from mpc_walking.core.walk_types import Side
import numpy as np
from numpy.typing import NDArray
import pinocchio as pin

FloatArray = NDArray[np.float64]


class Contact(enum.Enum):
    """Which feet carry the robot, as measured."""

    LEFT = 'left'
    RIGHT = 'right'
    BOTH = 'both'

    @property
    def sides(self) -> tuple[Side, ...]:
        """Return the supporting sides."""
        if self is Contact.LEFT:
            return (Side.LEFT,)
        if self is Contact.RIGHT:
            return (Side.RIGHT,)
        return (Side.LEFT, Side.RIGHT)


@dataclass(frozen=True)
class StateEstimate:
    """
    The measured CoM state relative to a support sole.

    :param contact: which feet support.
    :param support: the sole the CoM is expressed from (in double support, the one that
        supported last; before any step, the lower one).
    :param com: CoM position in the support sole's heading frame [m].
    :param com_velocity: CoM velocity relative to that sole, same frame [m/s].
    :param other_sole: the other sole's position in that frame [m].
    :param other_yaw: the other sole's yaw relative to the support sole [rad].
    :param support_normal: the support sole's normal in the torso's heading frame (gravity
        up): the floor's slope when that sole is flat on it.
    :param support_yaw: the support sole's heading, the IMU's world [rad].
    :param base: the torso origin (the URDF root) in the support sole's frame [m].
    :param base_yaw: the torso's heading relative to the support sole [rad].
    :param base_tilt: the torso's attitude without its heading, ``R_z(-yaw) R`` of the IMU's
        orientation ``R`` (its roll and pitch).
    """

    contact: Contact
    support: Side
    com: FloatArray
    com_velocity: FloatArray
    other_sole: FloatArray
    other_yaw: float
    support_normal: FloatArray
    support_yaw: float = 0.0
    base: FloatArray = field(default_factory=lambda: np.zeros(3))
    base_yaw: float = 0.0
    base_tilt: FloatArray = field(default_factory=lambda: np.eye(3))


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


class StateEstimator:
    """
    Estimate the CoM state and the contacts from one joint state and one IMU reading.

    :param model: the robot model.
    :param contact_band: soles closer in height than this both support [m].
    """

    def __init__(self, model: RobotModel, contact_band: float = 0.004) -> None:
        require_positive('contact_band', contact_band)
        self.model = model
        self.contact_band = contact_band
        self._names = tuple(n for spec in model.legs.values() for n in spec.joints)
        self._velocity_index = model.velocity_indices(self._names)
        self._sole_frames = {side: model.model.getFrameId(spec.sole_frame)
                             for side, spec in model.legs.items()}
        self._contact = Contact.BOTH
        self._support: Side | None = None

    def estimate(self, positions: dict[str, float], velocities: dict[str, float],
                 orientation_xyzw: FloatArray, angular_velocity: FloatArray
                 ) -> StateEstimate | None:
        """
        Return the estimate, or None when a measurement is missing or not finite.

        :param positions: joint name -> position [rad] (every leg joint).
        :param velocities: joint name -> velocity [rad/s] (missing ones count as 0).
        :param orientation_xyzw: torso orientation from the IMU.
        :param angular_velocity: gyro, torso frame [rad/s].
        :return: the estimate.
        """
        if not all(n in positions and math.isfinite(positions[n]) for n in self._names):
            return None
        rates = np.array([velocities.get(n, 0.0) for n in self._names], dtype=float)
        quaternion = np.asarray(orientation_xyzw, dtype=float)
        gyro = np.asarray(angular_velocity, dtype=float)
        if not (np.all(np.isfinite(rates)) and np.all(np.isfinite(quaternion))
                and np.all(np.isfinite(gyro))):
            return None
        norm = float(np.linalg.norm(quaternion))
        if not 0.5 < norm < 1.5:
            return None
        return self.estimate_from_rotation(positions, rates, quaternion_rotation(
            quaternion / norm), gyro)

    def estimate_from_rotation(self, positions: dict[str, float], rates: FloatArray,
                               rotation: FloatArray, gyro: FloatArray) -> StateEstimate:
        """
        Return the estimate from validated measurements.

        :param positions: joint name -> position [rad] (every leg joint, finite).
        :param rates: the leg joints' velocities, the model's leg order [rad/s].
        :param rotation: the torso's orientation (any heading).
        :param gyro: torso-frame angular velocity [rad/s].
        :return: the estimate.
        """
        model, data = self.model.model, self.model.data
        q = self.model.set_joint_positions(
            self.model.neutral, self._names, np.array([positions[n] for n in self._names]))
        q = self.model.configuration(np.zeros(3), rotation, {}, q)
        v = np.zeros(model.nv)
        v[3:6] = gyro
        v[self._velocity_index] = rates
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        com = pin.centerOfMass(model, data, q)
        com_jacobian = pin.jacobianCenterOfMass(model, data, q, False)
        soles = {side: data.oMf[frame] for side, frame in self._sole_frames.items()}
        contact = self._contact_from(soles[Side.LEFT].translation[2],
                                     soles[Side.RIGHT].translation[2])
        if contact is not Contact.BOTH:
            lower = self._support = contact.sides[0]
        elif self._support is not None:
            # Standing, the soles' heights cross at every sway: re-expressing the CoM from
            # the other sole moved it by the feet's placement error (mm) in one period,
            # and the CoM tracking turned that into a joint step.
            lower = self._support
        else:
            lower = Side.LEFT if soles[Side.LEFT].translation[2] <= soles[
                Side.RIGHT].translation[2] else Side.RIGHT
        sole = soles[lower]
        sole_jacobian = pin.getFrameJacobian(model, data, self._sole_frames[lower],
                                             pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
        yaw = math.atan2(sole.rotation[1, 0], sole.rotation[0, 0])
        heading = yaw_rotation(yaw)
        other = soles[lower.other]
        other_yaw = math.atan2(other.rotation[1, 0], other.rotation[0, 0]) - yaw
        torso_yaw = math.atan2(rotation[1, 0], rotation[0, 0])
        return StateEstimate(
            contact=contact, support=lower,
            com=heading.T @ (np.asarray(com) - sole.translation),
            com_velocity=heading.T @ ((com_jacobian - sole_jacobian) @ v),
            other_sole=heading.T @ (other.translation - sole.translation),
            other_yaw=math.atan2(math.sin(other_yaw), math.cos(other_yaw)),
            support_normal=yaw_rotation(torso_yaw).T @ sole.rotation[:, 2],
            support_yaw=yaw, base=heading.T @ -sole.translation,
            base_yaw=_wrap(torso_yaw - yaw), base_tilt=yaw_rotation(torso_yaw).T @ rotation)

    def _contact_from(self, left_z: float, right_z: float) -> Contact:
        # Hysteresis: leaving double support needs the full band, entering half of it.
        difference = left_z - right_z
        band = self.contact_band if self._contact is Contact.BOTH else self.contact_band / 2
        if abs(difference) < band:
            self._contact = Contact.BOTH
        else:
            self._contact = Contact.LEFT if difference < 0.0 else Contact.RIGHT
        return self._contact

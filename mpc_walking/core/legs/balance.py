"""
Servo-rate balance feedback from the torso IMU.

The plan assumes an upright torso. When the robot tips about a foot edge (or the servos
give way) the torso tilts, and the tilt, with its rate from the gyro, is the earliest
measurement of it. Two corrections act against it, both expressed as body targets so the
IK turns them into joints for any leg:

- hip strategy: the torso is commanded tilted the other way, ``-tilt_gain e``, so the hips
  push it back upright;
- ankle strategy: the CoM target moves back under the torso by ``com_gain h e``, so the
  stance legs lean against the fall and the ankles move the centre of pressure.

``e = tilt + rate_time * rate`` (a PD on the tilt). Each correction is bounded.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import math

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.geometry import quaternion_rotation, tilt_rotation, yaw_rotation
from mpc_walking.core.legs.sampler import BodyTargets
from mpc_walking.core.validation import require_non_negative, require_positive
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BalanceConfig:
    """
    Gains and bounds of the balance feedback.

    :param tilt_gain: torso counter-rotation per radian of tilt error [-].
    :param com_gain: CoM target shift per CoM-height-times-tilt-error [-]. 0.5 from a sweep
        over the randomized robots: at 1 the ankles' added stiffness made a 3-4 Hz lean
        mode that the servos' lag and the measurements' age left undamped (35 falls of 40
        draws at 1, 17 at 0.5, 20 at 0.25; ``docs/robustness.md``).
    :param rate_time: weight of the tilt rate in the error, a derivative time [s].
    :param max_tilt: bound on the tilt error used [rad].
    :param swing_ramp: a foot in the air is placed from the stance sole through the
        torso's measured tilt over that sole, levelled in the world, not
        through the commanded counter-tilt the stance leg pushes the torso with
        (through that, a torso pitched forward put the swing foot short and toe down by
        about twice the pitch); the swing leg passes between the two over this time
        after lift-off and after touchdown. 0, the default: off, the swing leg through
        the commanded tilt too (on in the walking trials, the swing leg followed
        walking's own sway: 1-9 % of the targets clipped where none were; the push trials
        turn it on, 0.2 s) [s].
    """

    tilt_gain: float = 1.0
    com_gain: float = 0.5
    rate_time: float = 0.05
    max_tilt: float = 0.3
    swing_ramp: float = 0.0

    def __post_init__(self) -> None:
        for name in ('tilt_gain', 'com_gain', 'rate_time', 'swing_ramp'):
            require_non_negative(name, getattr(self, name))
        require_positive('max_tilt', self.max_tilt)
        if self.max_tilt > 1.0:
            raise ConfigError('max_tilt', self.max_tilt, '<= 1 rad')


@dataclass(frozen=True)
class TorsoAttitude:
    """
    The torso's measured tilt and its rate.

    :param roll: rotation about the heading-frame x axis (positive: leaning right) [rad].
    :param pitch: rotation about the heading-frame y axis (positive: leaning forward) [rad].
    :param roll_rate: [rad/s].
    :param pitch_rate: [rad/s].
    :param yaw: the IMU's heading [rad].
    :param tilt: the torso's orientation with the heading removed (3x3).
    :param angular_velocity: the gyro, torso frame [rad/s].
    """

    roll: float
    pitch: float
    roll_rate: float
    pitch_rate: float
    yaw: float
    tilt: FloatArray = field(default_factory=lambda: np.eye(3))
    angular_velocity: FloatArray = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def from_imu(cls, orientation_xyzw: FloatArray, angular_velocity: FloatArray
                 ) -> TorsoAttitude | None:
        """
        Return the attitude an IMU measures, or None when the reading is not usable.

        :param orientation_xyzw: torso orientation quaternion (x, y, z, w).
        :param angular_velocity: gyro, torso frame [rad/s].
        :return: the attitude.
        """
        quaternion = np.asarray(orientation_xyzw, dtype=float)
        gyro = np.asarray(angular_velocity, dtype=float)
        if quaternion.shape != (4,) or gyro.shape != (3,):
            return None
        if not (np.all(np.isfinite(quaternion)) and np.all(np.isfinite(gyro))):
            return None
        norm = float(np.linalg.norm(quaternion))
        if not 0.5 < norm < 1.5:
            return None
        rotation = quaternion_rotation(quaternion / norm)
        yaw = math.atan2(rotation[1, 0], rotation[0, 0])
        tilt = yaw_rotation(-yaw) @ rotation
        roll = math.atan2(tilt[2, 1], tilt[2, 2])
        pitch = -math.asin(max(-1.0, min(1.0, float(tilt[2, 0]))))
        return cls(roll, pitch, float(gyro[0]), float(gyro[1]), yaw, tilt, gyro.copy())


class BalanceFeedback:
    """
    Correct the body targets from the torso attitude.

    :param config: gains and bounds.
    :param com_height: the CoM height the corrections scale with [m].
    """

    def __init__(self, config: BalanceConfig, com_height: float) -> None:
        self.config = config
        self.com_height = com_height

    def correct(self, targets: BodyTargets, attitude: TorsoAttitude
                ) -> tuple[BodyTargets, FloatArray]:
        """
        Return the corrected targets and the torso tilt to command.

        :param targets: the planned targets.
        :param attitude: the measured attitude.
        :return: targets with the CoM moved, and the torso's roll-pitch rotation.
        """
        cfg = self.config
        bound = cfg.max_tilt
        roll = min(max(attitude.roll + cfg.rate_time * attitude.roll_rate, -bound), bound)
        pitch = min(max(attitude.pitch + cfg.rate_time * attitude.pitch_rate, -bound), bound)
        shift = cfg.com_gain * self.com_height * np.array([-pitch, roll, 0.0])
        com = targets.com + yaw_rotation(targets.torso_yaw) @ shift
        torso = tilt_rotation(-cfg.tilt_gain * roll, -cfg.tilt_gain * pitch)
        return replace(targets, com=com), torso

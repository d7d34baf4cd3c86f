"""
The simulated robot and world: servo figures, floor, sensors, and the variations to test.

Defaults are the OP3 figures (``../shared/robot/README.md``: MuJoCo Menagerie's position
servos) on a flat floor with friction 1.0. Each variation of the walking trials is one
field: floor friction and tilt, servo gain and damping scale, command latency, gyro and
accelerometer noise and bias, a payload on the torso.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
import math
from typing import Any

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.validation import require_finite, require_non_negative, require_positive


@dataclass(frozen=True)
class SimConfig:
    """
    Physics, servo and sensor settings of the simulation.

    :param timestep: physics step [s].
    :param friction: floor sliding friction coefficient [-].
    :param floor_tilt: floor slope, rotating the floor about the world y axis (positive:
        the floor rises in +x) [rad].
    :param servo_kp: position servo stiffness [N m/rad].
    :param servo_gain_scale: factor on ``servo_kp`` (a weaker or stiffer servo) [-].
    :param servo_damping: joint damping [N m s/rad].
    :param servo_damping_scale: factor on ``servo_damping`` [-].
    :param servo_torque_limit: servo torque saturation [N m].
    :param armature: reflected rotor inertia of each joint [kg m^2].
    :param frictionloss: dry friction of each joint [N m].
    :param command_latency: delay between a joint command and the servo applying it [s].
    :param gyro_noise: white noise standard deviation of each gyro axis [rad/s].
    :param gyro_bias: constant bias added to each gyro axis [rad/s].
    :param accel_noise: white noise standard deviation of each accelerometer axis [m/s^2].
    :param accel_bias: constant bias added to each accelerometer axis [m/s^2].
    :param payload_mass: extra mass fixed on top of the torso [kg].
    :param seed: seed of the sensor noise [-].
    """

    timestep: float = 0.001
    friction: float = 1.0
    floor_tilt: float = 0.0
    servo_kp: float = 21.1
    servo_gain_scale: float = 1.0
    servo_damping: float = 1.084
    servo_damping_scale: float = 1.0
    servo_torque_limit: float = 5.0
    armature: float = 0.045
    frictionloss: float = 0.03
    command_latency: float = 0.0
    gyro_noise: float = 0.0
    gyro_bias: float = 0.0
    accel_noise: float = 0.0
    accel_bias: float = 0.0
    payload_mass: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ('timestep', 'friction', 'servo_kp', 'servo_gain_scale',
                     'servo_torque_limit'):
            require_positive(name, getattr(self, name))
        for name in ('servo_damping', 'servo_damping_scale', 'armature', 'frictionloss',
                     'command_latency', 'gyro_noise', 'accel_noise', 'payload_mass'):
            require_non_negative(name, getattr(self, name))
        for name in ('gyro_bias', 'accel_bias'):
            require_finite(name, getattr(self, name))
        require_finite('floor_tilt', self.floor_tilt)
        if abs(self.floor_tilt) > math.radians(20.0):
            raise ConfigError('floor_tilt', self.floor_tilt, 'within +-20 deg')
        if not isinstance(self.seed, int):
            raise ConfigError('seed', self.seed, 'an integer')

    def with_changes(self, **changes: Any) -> SimConfig:
        """
        Return a validated copy with some fields replaced.

        :param changes: field names and values.
        :return: the new configuration.
        :raises ConfigError: for an unknown field or a value out of range.
        """
        known = {f.name for f in fields(self)}
        for name, value in changes.items():
            if name not in known:
                raise ConfigError(name, value, f'one of {sorted(known)}')
        return replace(self, **changes)

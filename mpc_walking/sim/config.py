"""
The simulated robot and world: servo figures, floor, sensors, and the variations to test.

Defaults are the OP3 figures (``../shared/robot/README.md``: MuJoCo Menagerie's position
servos) on a flat floor with friction 1.0. Each variation of the walking trials is one
field: floor friction and tilt, servo gain and damping scale, command latency, gyro and
accelerometer noise and bias, a payload on the torso. The randomized trials
(:mod:`mpc_walking.sim.robustness`) also draw the gearbox backlash, the encoder resolution,
the command latency's jitter, the sensors' rates and delays, the links' masses, the torso's
CoM, the contact model and bumps on the floor; every default is the nominal model.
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
    :param seed: seed of the sensor noise, and of the drawn masses and bumps [-].
    :param backlash: gearbox play of each servo, whole width (a dead band of half of it on
        each side of the target) [rad].
    :param encoder_ticks: joint encoder resolution, ticks per revolution (0: exact) [-].
    :param latency_jitter: each command's latency is ``command_latency`` plus up to this
        much more, uniform, in order [s].
    :param joint_state_period: the joint encoders are sampled this often (0: every
        physics step) [s].
    :param joint_state_delay: a joint sample is read this long after it was taken [s].
    :param imu_period: the IMU is sampled this often (0: every physics step) [s].
    :param imu_delay: an IMU sample is read this long after it was taken [s].
    :param link_mass_spread: each link's mass (and inertia) scaled by a factor drawn in
        ``[1 - spread, 1 + spread]`` [-].
    :param torso_com_offset: shift of the torso's CoM in its frame ``(x, y, z)`` [m].
    :param pyramidal_cone: pyramidal friction cones (elliptic otherwise).
    :param contact_condim: contact dimensionality: 3 (sliding), 4 (+ torsion) or 6
        (+ rolling) [-].
    :param contact_timeconst: the contacts' time constant (MuJoCo's solref) [s].
    :param contact_dampratio: their damping ratio [-].
    :param contact_solimp: their impedance ``(d0, dwidth, width)`` (MuJoCo's solimp) [-, -, m].
    :param bump_height: bumps on the floor up to this high (0: none) [m].
    :param bump_count: how many, drawn over 4 m x 4 m about the start [-].
    :param suspended: the torso held fixed in the air, the feet free (a servo
        identification's set-up: no free joint).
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
    backlash: float = 0.0
    encoder_ticks: int = 0
    latency_jitter: float = 0.0
    joint_state_period: float = 0.0
    joint_state_delay: float = 0.0
    imu_period: float = 0.0
    imu_delay: float = 0.0
    link_mass_spread: float = 0.0
    torso_com_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    pyramidal_cone: bool = False
    contact_condim: int = 4
    contact_timeconst: float = 0.02
    contact_dampratio: float = 1.0
    contact_solimp: tuple[float, float, float] = (0.9, 0.95, 0.001)
    bump_height: float = 0.0
    bump_count: int = 40
    suspended: bool = False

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
        for name in ('backlash', 'latency_jitter', 'joint_state_period', 'joint_state_delay',
                     'imu_period', 'imu_delay', 'bump_height'):
            require_non_negative(name, getattr(self, name))
        if not 0.0 <= self.link_mass_spread < 1.0:
            raise ConfigError('link_mass_spread', self.link_mass_spread, 'in [0, 1)')
        if self.contact_condim not in (3, 4, 6):
            raise ConfigError('contact_condim', self.contact_condim, 'one of 3, 4, 6')
        if self.contact_timeconst < 2.0 * self.timestep:
            raise ConfigError('contact_timeconst', self.contact_timeconst,
                              f'at least two physics steps ({2.0 * self.timestep} s)')
        require_positive('contact_dampratio', self.contact_dampratio)
        for name in ('torso_com_offset', 'contact_solimp'):
            if len(getattr(self, name)) != 3:
                raise ConfigError(name, getattr(self, name), 'three values')
        d0, dwidth, width = self.contact_solimp
        if not (0.0 < d0 <= dwidth < 1.0 and width > 0.0):
            raise ConfigError('contact_solimp', self.contact_solimp,
                              '0 < d0 <= dwidth < 1 and width > 0')
        if self.encoder_ticks < 0 or self.bump_count < 0:
            raise ConfigError('encoder_ticks / bump_count',
                              (self.encoder_ticks, self.bump_count), 'non-negative')
        if not all(math.isfinite(v) and abs(v) <= 0.05 for v in self.torso_com_offset):
            raise ConfigError('torso_com_offset', self.torso_com_offset, 'each within 0.05 m')

    @property
    def model_rng_seed(self) -> list[int]:
        """Return the seed of the drawn masses and bumps (apart from the sensor noise's)."""
        return [self.seed, 1]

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


def parse_sim_changes(text: str) -> dict[str, float | int]:
    """
    Read a tool's ``NAME=VALUE,...`` variation of the simulated robot (numeric fields).

    :param text: e.g. ``servo_gain_scale=0.8,command_latency=0.01,seed=3``.
    :return: field -> value, typed like the field (an integer field stays an integer).
    :raises ConfigError: for an unknown field, a value that is not a number of the
        field's type, or a value the configuration refuses.
    """
    nominal = SimConfig()
    known = {f.name for f in fields(SimConfig)}
    values: dict[str, float | int] = {}
    for item in filter(None, text.split(',')):
        name, _, value = item.partition('=')
        current = getattr(nominal, name, None)
        if name not in known or isinstance(current, (bool, tuple)):
            raise ConfigError(name, value, f'a numeric SimConfig field ({sorted(known)})')
        try:
            values[name] = int(value) if isinstance(current, int) else float(value)
        except ValueError as error:
            raise ConfigError(name, value, 'NAME=NUMBER') from error
    nominal.with_changes(**values)   # refused here, not when a run starts
    return values

"""
The physics simulation of the robot: joint commands in, sensor readings out.

What the controller may read (:class:`SensorReading`: joint encoders and servo efforts, a
torso IMU) is kept apart from what only an evaluation may read (:class:`GroundTruth`: base
pose and twist, CoM, each foot's contact force and centre of pressure). The IMU behaves as a
6-axis unit with an attitude filter: roll and pitch are gravity-referenced, the yaw drifts
with the integrated gyro bias and noise. Commands reach the servos after
``command_latency`` (plus a jitter, in order), through the gearbox's backlash. The encoders
and the IMU are sampled at their own periods and read after their delays; the encoders
count whole ticks. Deterministic for a seed.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
import math
from pathlib import Path
from typing import Mapping

from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.model import build_model, DEFAULT_SOLES
import mujoco
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
FALL_HEIGHT = 0.15
"""The torso origin below this height above the floor is a fall [m]."""
FALL_TILT = math.radians(50.0)
"""The torso tilted beyond this is a fall [rad]."""


@dataclass(frozen=True)
class SensorReading:
    """
    What the robot's own sensors measure.

    :param time: simulation time [s].
    :param joint_names: joint names, in the simulator's order.
    :param positions: joint positions [rad].
    :param velocities: joint velocities [rad/s].
    :param efforts: servo torques [N m].
    :param orientation: torso attitude quaternion (x, y, z, w), from the IMU's filter.
    :param angular_velocity: gyro, IMU frame [rad/s].
    :param linear_acceleration: specific force, IMU frame (+9.81 up at rest) [m/s^2].
    """

    time: float
    joint_names: tuple[str, ...]
    positions: FloatArray
    velocities: FloatArray
    efforts: FloatArray
    orientation: FloatArray
    angular_velocity: FloatArray
    linear_acceleration: FloatArray


@dataclass(frozen=True)
class FootContact:
    """
    The floor's action on one foot.

    :param force: total contact force, world [N].
    :param cop: centre of pressure, world [m] (NaN without contact).
    """

    force: FloatArray
    cop: FloatArray

    @property
    def normal_force(self) -> float:
        """Return the vertical contact force [N]."""
        return float(self.force[2])


@dataclass(frozen=True)
class GroundTruth:
    """
    The true state, for evaluation only.

    :param time: simulation time [s].
    :param base_position: torso (``body_link``) origin, world [m].
    :param base_orientation: torso quaternion (x, y, z, w), world.
    :param base_linear_velocity: torso origin velocity, world [m/s].
    :param base_angular_velocity: torso angular velocity, world [rad/s].
    :param com: whole-body CoM, world [m].
    :param com_velocity: whole-body CoM velocity, world [m/s].
    :param feet: 'left' / 'right' -> contact.
    :param soles: 'left' / 'right' -> sole position, world [m].
    :param sole_yaws: 'left' / 'right' -> sole heading, world [rad].
    """

    time: float
    base_position: FloatArray
    base_orientation: FloatArray
    base_linear_velocity: FloatArray
    base_angular_velocity: FloatArray
    com: FloatArray
    com_velocity: FloatArray
    feet: dict[str, FootContact]
    soles: dict[str, FloatArray]
    sole_yaws: dict[str, float]

    @property
    def cop(self) -> FloatArray:
        """Return the centre of pressure of both feet, world [m] (NaN in the air)."""
        total = sum(c.normal_force for c in self.feet.values())
        if total <= 1e-6:
            return np.full(3, np.nan)
        return sum((c.normal_force * np.nan_to_num(c.cop) for c in self.feet.values()),
                   np.zeros(3)) / total


def _xyzw(wxyz: FloatArray) -> FloatArray:
    return np.array([wxyz[1], wxyz[2], wxyz[3], wxyz[0]])


class _SampledChannel:
    """
    A sensor sampled every ``period`` and read ``delay`` after each sample.

    With neither, a read is the sensor now (and nothing is stored).

    :param period: sampling period (0: every physics step) [s].
    :param delay: transport delay [s].
    """

    def __init__(self, period: float, delay: float) -> None:
        self.period, self.delay = period, delay
        self.active = period > 0.0 or delay > 0.0
        self._next = 0.0
        self._samples: deque[tuple[float, tuple[FloatArray, ...]]] = deque()
        self._latest: tuple[FloatArray, ...] | None = None

    def clear(self) -> None:
        """Forget every sample (the clock restarts at 0)."""
        self._next = 0.0
        self._samples.clear()
        self._latest = None

    def due(self, now: float) -> bool:
        """Return True when a sample is to be taken at this time [s]."""
        return self.active and now >= self._next - 1e-9

    def record(self, now: float, sample: tuple[FloatArray, ...]) -> None:
        """Store a sample taken now [s]."""
        self._samples.append((now + self.delay, sample))
        self._next = now + self.period if self.period > 0.0 else now

    def read(self, now: float, current: Callable[[], tuple[FloatArray, ...]]
             ) -> tuple[FloatArray, ...]:
        """Return the newest sample delivered by now; the sensor now before the first."""
        if not self.active:
            return current()
        while self._samples and self._samples[0][0] <= now + 1e-9:
            self._latest = self._samples.popleft()[1]
        return current() if self._latest is None else self._latest


class Simulator:
    """
    Step the robot's physics under position commands.

    :param urdf_path: the robot's URDF.
    :param config: physics, servo, sensor and floor settings.
    :param sole_frames: side ('left', 'right') -> the URDF's sole frame.
    """

    def __init__(self, urdf_path: Path, config: SimConfig | None = None,
                 sole_frames: Mapping[str, str] = DEFAULT_SOLES) -> None:
        self.config = config or SimConfig()
        built = build_model(urdf_path, self.config, sole_frames)
        self.links = built.links
        self.model = built.model
        self.data = mujoco.MjData(self.model)
        self.joint_names = built.joint_names
        self._qpos_address = np.array([self.model.joint(n).qposadr[0] for n in self.joint_names])
        self._dof_address = np.array([self.model.joint(n).dofadr[0] for n in self.joint_names])
        self._root = self.model.body(built.links.root).id
        self._feet = {side: self.model.body(name).id
                      for side, name in built.links.foot_bodies.items()}
        self._sole_sites = {side: self.model.site(name).id
                            for side, name in built.links.sole_sites.items()}
        self._floor = self.model.geom('floor').id
        self._ground = {self._floor} | {
            self.model.geom(f'bump{i}').id for i in range(self.config.bump_count)
            if self.config.bump_height > 0.0}
        self._sensor = {name: self.model.sensor(name).adr[0]
                        for name in ('accelerometer', 'gyro', 'orientation')}
        self._rng = np.random.default_rng(self.config.seed)
        self._pending: deque[tuple[float, FloatArray]] = deque()
        self._push_until = -math.inf
        self._push_at_com = False
        self._yaw_error = 0.0
        self._index = {name: i for i, name in enumerate(self.joint_names)}
        self._target = np.zeros(len(self.joint_names))
        self._last_release = -math.inf
        self._joint_channel = _SampledChannel(self.config.joint_state_period,
                                              self.config.joint_state_delay)
        self._imu_channel = _SampledChannel(self.config.imu_period, self.config.imu_delay)

    @property
    def time(self) -> float:
        """Return the simulation time [s]."""
        return float(self.data.time)

    def reset(self, joints: dict[str, float], settle: float = 1.0) -> None:
        """
        Put the robot in a joint pose with its soles on the floor, and let it settle.

        :param joints: joint name -> position [rad]; the others are at 0.
        :param settle: time to run with the servos holding the pose [s].
        """
        mujoco.mj_resetData(self.model, self.data)
        target = np.zeros(len(self.joint_names))
        for name, value in joints.items():
            target[self._index[name]] = value
        self.data.qpos[self._qpos_address] = target
        self.data.ctrl[:] = target
        self._target = target.copy()
        self._last_release = -math.inf
        if not self.config.suspended:
            mujoco.mj_kinematics(self.model, self.data)
            lowest = min(self.data.site_xpos[s][2] for s in self._sole_sites.values())
            self.data.qpos[2] -= lowest - 0.0005   # the free joint's z
        mujoco.mj_forward(self.model, self.data)
        self._pending.clear()
        self._yaw_error = 0.0
        self.step(settle)
        self.data.time = 0.0
        self._yaw_error = 0.0   # the IMU's attitude filter starts now
        self._joint_channel.clear()
        self._imu_channel.clear()

    def command(self, names: tuple[str, ...] | list[str], positions: FloatArray) -> None:
        """
        Send position targets to some servos; they apply after the command latency.

        :param names: joint names.
        :param positions: targets [rad] (finite).
        :raises ValueError: for an unknown name or a non-finite target.
        """
        if len(names) != len(positions) or not np.all(np.isfinite(positions)):
            raise ValueError('a command needs one finite position per joint name')
        ctrl = (self._pending[-1][1] if self._pending else self._target).copy()
        for name, value in zip(names, positions):
            ctrl[self._index[name]] = value
        release = self.time + self.config.command_latency
        if self.config.latency_jitter > 0.0:
            # A bus delivers in order: a command never overtakes the one before.
            release = max(release + self.config.latency_jitter * float(self._rng.random()),
                          self._last_release)
        self._last_release = release
        self._pending.append((release, ctrl))

    def push(self, force: FloatArray, duration: float, at_com: bool = False) -> None:
        """
        Push the torso with a constant world force.

        :param force: world force [N].
        :param duration: how long [s].
        :param at_com: through the whole robot's CoM (no moment about it: the LIPM's push,
            the same disturbance for robots built differently) rather than at the torso's
            own centre of mass.
        """
        self.data.xfrc_applied[self._root, :3] = force
        self._push_until = self.time + duration
        self._push_at_com = at_com
        self._push_moment()

    def _push_moment(self) -> None:
        """Add the moment that moves the push's line of action through the robot's CoM."""
        data = self.data
        if self._push_at_com:
            lever = data.subtree_com[self._root] - data.xipos[self._root]
            data.xfrc_applied[self._root, 3:] = np.cross(lever, data.xfrc_applied[self._root, :3])
        else:
            data.xfrc_applied[self._root, 3:] = 0.0

    def step(self, duration: float) -> None:
        """
        Advance the physics by ``duration`` (whole physics steps) [s].

        :param duration: time to advance [s].
        """
        cfg = self.config
        dt = cfg.timestep
        play = cfg.backlash / 2.0
        for _ in range(max(1, round(duration / dt))):
            while self._pending and self._pending[0][0] <= self.time + 1e-9:
                self._target = self._pending.popleft()[1]
            if play > 0.0:
                # The servo drives the joint only once the gear's play is taken up: a dead
                # band of half the backlash each side of the target.
                q = self.data.qpos[self._qpos_address]
                error = self._target - q
                self.data.ctrl[:] = q + np.sign(error) * np.maximum(np.abs(error) - play, 0.0)
            else:
                self.data.ctrl[:] = self._target
            if self.time >= self._push_until - 1e-9:
                self.data.xfrc_applied[self._root, :] = 0.0
            elif self._push_at_com:
                self._push_moment()   # the CoM moves under the push
            mujoco.mj_step(self.model, self.data)
            yaw_rate_error = cfg.gyro_bias
            if cfg.gyro_noise > 0.0:
                # Approximating the filter's yaw error by the integrated z-gyro error.
                yaw_rate_error += cfg.gyro_noise * float(self._rng.standard_normal())
            self._yaw_error += yaw_rate_error * dt
            if self._joint_channel.due(self.time):
                self._joint_channel.record(self.time, self._joint_sample())
            if self._imu_channel.due(self.time):
                self._imu_channel.record(self.time, self._imu_sample())

    def sensors(self) -> SensorReading:
        """Return what the robot's encoders, servos and IMU measure (as last delivered)."""
        positions, velocities, efforts = self._joint_channel.read(self.time, self._joint_sample)
        orientation, gyro, accel = self._imu_channel.read(self.time, self._imu_sample)
        return SensorReading(
            time=self.time, joint_names=self.joint_names, positions=positions,
            velocities=velocities, efforts=efforts, orientation=orientation,
            angular_velocity=gyro, linear_acceleration=accel)

    def _joint_sample(self) -> tuple[FloatArray, ...]:
        """Return the encoders and servo torques now: positions, velocities, efforts."""
        d = self.data
        positions = d.qpos[self._qpos_address].copy()
        if self.config.encoder_ticks:
            tick = 2.0 * math.pi / self.config.encoder_ticks
            positions = np.round(positions / tick) * tick
        return positions, d.qvel[self._dof_address].copy(), d.actuator_force.copy()

    def _imu_sample(self) -> tuple[FloatArray, ...]:
        """Return the IMU now: orientation (x, y, z, w), gyro, accelerometer."""
        d, cfg = self.data, self.config
        gyro = d.sensordata[self._sensor['gyro']:self._sensor['gyro'] + 3].copy()
        accel = d.sensordata[self._sensor['accelerometer']:self._sensor['accelerometer'] + 3]
        accel = accel.copy() + cfg.accel_bias
        gyro += cfg.gyro_bias
        if cfg.gyro_noise > 0.0:
            gyro += cfg.gyro_noise * self._rng.standard_normal(3)
        if cfg.accel_noise > 0.0:
            accel += cfg.accel_noise * self._rng.standard_normal(3)
        wxyz = d.sensordata[self._sensor['orientation']:self._sensor['orientation'] + 4]
        half = self._yaw_error / 2.0
        drift = np.array([math.cos(half), 0.0, 0.0, math.sin(half)])
        measured = np.zeros(4)
        mujoco.mju_mulQuat(measured, drift, wxyz.copy())
        return _xyzw(measured), gyro, accel

    def ground_truth(self) -> GroundTruth:
        """Return the true state (evaluation only: a controller must not read it)."""
        d = self.data
        # mj_step leaves the kinematics of the state before its integration: refresh them.
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, d, mujoco.mjtObj.mjOBJ_BODY, self._root,
                                 velocity, 0)
        return GroundTruth(
            time=self.time, base_position=d.xpos[self._root].copy(),
            base_orientation=_xyzw(d.xquat[self._root]),
            base_linear_velocity=velocity[3:].copy(), base_angular_velocity=velocity[:3].copy(),
            com=d.subtree_com[self._root].copy(), com_velocity=self._com_velocity(),
            feet=self._contacts(),
            soles={side: d.site_xpos[s].copy() for side, s in self._sole_sites.items()},
            sole_yaws={side: math.atan2(d.site_xmat[s][3], d.site_xmat[s][0])
                       for side, s in self._sole_sites.items()})

    def fallen(self) -> bool:
        """Return True when the torso is down or tilted beyond recovery."""
        d = self.data
        z_axis = d.xmat[self._root].reshape(3, 3)[:, 2]
        tilt = math.acos(min(1.0, max(-1.0, float(z_axis[2]))))
        return float(d.xpos[self._root][2]) < FALL_HEIGHT or tilt > FALL_TILT

    def _com_velocity(self) -> FloatArray:
        # Total linear momentum over total mass, from each body's CoM velocity.
        m, d = self.model, self.data
        momentum = np.zeros(3)
        velocity = np.zeros(6)
        for body in range(1, m.nbody):
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, body, velocity, 0)
            momentum += m.body_mass[body] * velocity[3:]
        total: float = m.body_subtreemass[self._root]
        return momentum / total

    def _contacts(self) -> dict[str, FootContact]:
        m, d = self.model, self.data
        forces = {side: np.zeros(3) for side in self._feet}
        moments = {side: np.zeros(3) for side in self._feet}
        body_side = {body: side for side, body in self._feet.items()}
        wrench = np.zeros(6)
        for i in range(d.ncon):
            contact = d.contact[i]
            geoms = (contact.geom1, contact.geom2)
            if not self._ground & set(geoms):
                continue
            other = geoms[1] if geoms[0] in self._ground else geoms[0]
            side = body_side.get(int(m.geom_bodyid[other]))
            if side is None:
                continue
            mujoco.mj_contactForce(m, d, i, wrench)
            frame = contact.frame.reshape(3, 3)
            force = frame.T @ wrench[:3]
            if geoms[0] not in self._ground:
                force = -force   # the force is on geom2 from geom1: make it on the foot
            forces[side] += force
            moments[side] += force[2] * contact.pos
        feet = {}
        for side in self._feet:
            fz = forces[side][2]
            cop = moments[side] / fz if fz > 1e-6 else np.full(3, np.nan)
            feet[side] = FootContact(forces[side], cop)
        return feet

"""
The MuJoCo model of the robot, built from the package's URDF.

MuJoCo imports a URDF as a fixed-base tree without actuators; this adds what a physics
simulation of the robot needs: a free joint on the root link, a position servo on every
revolute joint (stiffness, torque limit, damping, armature, dry friction of
:class:`~mpc_walking.sim.config.SimConfig`), a floor (friction and tilt), an IMU site on the
torso, sole sites, and optionally a payload, drawn link masses, a shifted torso CoM and
bumps on the floor. Only robot-floor contacts are simulated: the URDF's boxes are coarse and
self-contacts between them would be artefacts.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Mapping

from mpc_walking.sim.config import SimConfig
import mujoco
import numpy as np

IMU_SITE = 'imu'
DEFAULT_SOLES = {'left': 'l_sole', 'right': 'r_sole'}
"""The OP3-like URDF's sole frames, by side."""
_ROBOT_CONTACT = (1, 0)   # contype, conaffinity: robot geoms touch only the floor
_FLOOR_CONTACT = (0, 1)
BUMP_AREA = 2.0
"""Bumps are drawn within this distance of the start along x and y [m]."""
SUSPENSION_HEIGHT = 1.5
"""Height of a suspended robot's torso: every foot well off the floor [m]."""


@dataclass(frozen=True)
class RobotLinks:
    """
    Where the simulator finds the robot's torso and feet, read from the URDF.

    :param root: the root link (the torso, which gets the free joint and the IMU).
    :param sole_sites: side -> the sole frame's name (a site in the compiled model).
    :param foot_bodies: side -> the moving link that carries the sole (MuJoCo fuses links
        attached by fixed joints into it).
    :param sole_offset: side -> the sole frame's position in that link [m].
    """

    root: str
    sole_sites: dict[str, str]
    foot_bodies: dict[str, str]
    sole_offset: dict[str, tuple[float, float, float]]


def robot_links(urdf: str, sole_frames: Mapping[str, str] = DEFAULT_SOLES) -> RobotLinks:
    """
    Find the root link and each sole's carrying link and offset in a URDF.

    :param urdf: the URDF text.
    :param sole_frames: side -> sole frame (a link attached by fixed joints).
    :return: the links.
    :raises ValueError: when a sole frame is missing or rotated from its carrying link.
    """
    import xml.etree.ElementTree as ElementTree  # noqa: N813 (the stdlib's own name)

    root = ElementTree.fromstring(urdf)
    parent_joint = {}
    for joint in root.iter('joint'):
        child = joint.find('child')
        if child is not None:
            parent_joint[str(child.get('link'))] = joint
    links = [str(link.get('name')) for link in root.iter('link')]
    roots = [name for name in links if name not in parent_joint]
    if len(roots) != 1:
        raise ValueError(f'the URDF has {len(roots)} root links {roots}; one is expected')
    bodies, offsets = {}, {}
    for side, frame in sole_frames.items():
        if frame not in links:
            raise ValueError(f'the URDF has no sole frame {frame!r}')
        link, offset = frame, np.zeros(3)
        while link in parent_joint and parent_joint[link].get('type') == 'fixed':
            joint = parent_joint[link]
            origin = joint.find('origin')
            if origin is not None:
                if any(float(v) != 0.0 for v in str(origin.get('rpy', '0 0 0')).split()):
                    raise ValueError(f'the fixed joint {joint.get("name")!r} to the sole '
                                     f'frame {frame!r} is rotated')
                offset += [float(v) for v in str(origin.get('xyz', '0 0 0')).split()]
            link = str(parent_joint[link].find('parent').get('link'))  # type: ignore[union-attr]
        bodies[side] = link
        offsets[side] = (float(offset[0]), float(offset[1]), float(offset[2]))
    return RobotLinks(roots[0], dict(sole_frames), bodies, offsets)


@dataclass(frozen=True)
class SimModel:
    """
    The compiled model and the names the simulator addresses.

    :param model: the MuJoCo model.
    :param joint_names: actuated joints, in actuator order.
    :param links: the torso and feet.
    """

    model: mujoco.MjModel
    joint_names: tuple[str, ...]
    links: RobotLinks


def build_model(urdf_path: Path, config: SimConfig,
                sole_frames: Mapping[str, str] = DEFAULT_SOLES) -> SimModel:
    """
    Compile the physics model of the robot.

    :param urdf_path: the robot's URDF (primitive collision shapes).
    :param config: physics, servo and floor settings.
    :param sole_frames: side -> the URDF's sole frame.
    :return: the compiled model.
    """
    urdf = urdf_path.read_text()
    links = robot_links(urdf, sole_frames)
    spec = mujoco.MjSpec.from_string(urdf)
    spec.option.timestep = config.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # Elliptic friction cones with a high impedance ratio: MuJoCo's soft contacts otherwise
    # let a loaded foot creep a few millimetres per stance, which a rubber sole does not.
    spec.option.cone = (mujoco.mjtCone.mjCONE_PYRAMIDAL if config.pyramidal_cone
                        else mujoco.mjtCone.mjCONE_ELLIPTIC)
    spec.option.impratio = 10.0
    rng = np.random.default_rng(config.model_rng_seed)
    if config.link_mass_spread > 0.0:
        for body in spec.bodies:
            if body.mass > 0.0:
                factor = rng.uniform(1.0 - config.link_mass_spread, 1.0 + config.link_mass_spread)
                body.mass *= factor
                body.fullinertia = body.fullinertia * factor
    root = spec.body(links.root)
    root.ipos = root.ipos + np.asarray(config.torso_com_offset)
    if config.suspended:
        # Welded to the world, feet in the air; kept a body of its own (not fused away).
        spec.compiler.fusestatic = False
        root.pos = [0.0, 0.0, SUSPENSION_HEIGHT]
    else:
        root.add_freejoint(name='root')
    root.add_site(name=IMU_SITE, pos=[0.0, 0.0, 0.05])
    for sensor, kind in (('accelerometer', mujoco.mjtSensor.mjSENS_ACCELEROMETER),
                         ('gyro', mujoco.mjtSensor.mjSENS_GYRO),
                         ('orientation', mujoco.mjtSensor.mjSENS_FRAMEQUAT)):
        spec.add_sensor(name=sensor, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE,
                        objname=IMU_SITE)
    for side, site in links.sole_sites.items():
        spec.body(links.foot_bodies[side]).add_site(name=site, pos=list(links.sole_offset[side]))
    if config.payload_mass > 0.0:
        payload = root.add_body(name='payload', pos=[-0.01, 0.0, 0.14])
        payload.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.02, 0.03, 0.01],
                         mass=config.payload_mass, contype=_ROBOT_CONTACT[0],
                         conaffinity=_ROBOT_CONTACT[1])
    for geom in spec.geoms:
        geom.contype, geom.conaffinity = _ROBOT_CONTACT
        geom.friction = [config.friction, 0.005, 0.0001]
        geom.condim = config.contact_condim   # 4: a flat foot resists twisting
        _set_contact(geom, config)
    floor = spec.worldbody.add_geom(
        name='floor', type=mujoco.mjtGeom.mjGEOM_PLANE, size=[10.0, 10.0, 0.05],
        friction=[config.friction, 0.005, 0.0001], condim=config.contact_condim)
    floor.contype, floor.conaffinity = _FLOOR_CONTACT
    _set_contact(floor, config)
    half = config.floor_tilt / 2.0
    floor.quat = [math.cos(half), 0.0, -math.sin(half), 0.0]
    if config.bump_height > 0.0:
        _add_bumps(spec, config, rng, floor.quat)
    spec.worldbody.add_light(pos=[0.0, 0.0, 3.0], dir=[0.0, 0.0, -1.0])
    names = []
    kp = config.servo_kp * config.servo_gain_scale
    for joint in spec.joints:
        if joint.type != mujoco.mjtJoint.mjJNT_HINGE:
            continue
        joint.damping = [config.servo_damping * config.servo_damping_scale, 0.0, 0.0]
        joint.armature = config.armature
        joint.frictionloss = config.frictionloss
        actuator = spec.add_actuator(name=joint.name, target=joint.name,
                                     trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=kp)
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.forcerange = [-config.servo_torque_limit, config.servo_torque_limit]
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        names.append(joint.name)
    return SimModel(spec.compile(), tuple(names), links)


def _set_contact(geom: mujoco.MjsGeom, config: SimConfig) -> None:
    """Give a geom the configured contact softness (MuJoCo's defaults are the nominal)."""
    geom.solref = [config.contact_timeconst, config.contact_dampratio]
    geom.solimp = [*config.contact_solimp, 0.5, 2.0]


def _add_bumps(spec: mujoco.MjSpec, config: SimConfig, rng: np.random.Generator,
               floor_quat: list[float]) -> None:
    """Lay thin plates on the floor, up to ``bump_height`` high, where the robot walks."""
    slope = math.tan(config.floor_tilt)
    for index in range(config.bump_count):
        x, y = rng.uniform(-BUMP_AREA, BUMP_AREA, 2)
        half_x, half_y = rng.uniform(0.03, 0.12, 2)
        half_height = rng.uniform(0.2, 1.0) * config.bump_height / 2.0
        bump = spec.worldbody.add_geom(
            name=f'bump{index}', type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[half_x, half_y, half_height], pos=[x, y, x * slope + half_height],
            quat=floor_quat, friction=[config.friction, 0.005, 0.0001],
            condim=config.contact_condim, rgba=[0.3, 0.3, 0.35, 1.0])
        bump.contype, bump.conaffinity = _FLOOR_CONTACT
        _set_contact(bump, config)

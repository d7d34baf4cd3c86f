"""
The robot model (Pinocchio, free-flyer root) and closed-form 6-DoF leg inverse kinematics.

The only module that imports Pinocchio. Each leg is hip yaw, roll, pitch, knee, ankle
pitch, roll, with intersecting hip axes and intersecting ankle axes, so the inverse
kinematics is analytic (after Kajita et al., *Introduction to Humanoid Robotics*). Leg
dimensions, joint axes and limits are read from the URDF: another robot with the same leg
structure works by configuration.
"""

from __future__ import annotations

import math

from mpc_walking.core.geometry import rotation_quaternion
from mpc_walking.core.robot.leg_chain import (
    closest_point,
    IkStatus,
    LEG_ROLES,
    LegGeometry,
    LegSpec,
    ModelError,
    REACH_MARGIN,
    STANDARD_AXES,
)
from mpc_walking.core.walk_types import Side
import numpy as np
from numpy.typing import NDArray
import pinocchio as pin

FloatArray = NDArray[np.float64]


def moving_chain(model: pin.Model, frame: str) -> tuple[str, ...]:
    """
    Return the moving joints from the root link to a frame, root first.

    :param model: a model with a free-flyer root.
    :param frame: the frame (a sole's).
    :return: joint names (the free flyer not among them).
    :raises ModelError: when there is no such frame.
    """
    if not model.existFrame(frame):
        raise ModelError(f'no frame {frame!r}')
    parent = model.frames[model.getFrameId(frame)].parentJoint
    # supports: the joints from the universe (0) and the free flyer (1) to this one.
    return tuple(str(model.names[j]) for j in model.supports[parent] if j > 1)


class RobotModel:
    """
    A humanoid's kinematics: forward kinematics, CoM and analytic leg IK.

    :param urdf: path of the URDF, or the URDF itself (XML text, as on robot_description).
    :param left: the left leg's joints and sole frame.
    :param right: the right leg's joints and sole frame.
    :raises ModelError: when the legs are not of the supported structure.
    """

    def __init__(self, urdf: str, left: LegSpec, right: LegSpec) -> None:
        is_xml = urdf.lstrip().startswith('<')
        try:
            self.model = (pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer()) if is_xml
                          else pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer()))
        except (RuntimeError, ValueError) as error:
            source = 'the robot description' if is_xml else urdf
            raise ModelError(f'cannot load {source}: {error}') from error
        self.data = self.model.createData()
        self.legs = {Side.LEFT: left, Side.RIGHT: right}
        self.joint_names = tuple(self.model.names[i] for i in range(2, self.model.njoints))
        self._q_index = {name: self.model.joints[self.model.getJointId(name)].idx_q
                         for name in self.joint_names}
        self.geometry = {side: self._leg_geometry(spec) for side, spec in self.legs.items()}
        self._leg_q_index = {side: np.array([self._q_index[n] for n in spec.joints])
                             for side, spec in self.legs.items()}
        self.neutral = pin.neutral(self.model)
        self._sole_frame_id = {side: self.model.getFrameId(spec.sole_frame)
                               for side, spec in self.legs.items()}

    @property
    def root_link(self) -> str:
        """Return the URDF's root link (the torso: the free flyer's body)."""
        return str(next(frame.name for frame in self.model.frames
                        if frame.parentJoint == 1 and frame.type == pin.FrameType.BODY))

    def soles_in_base(self, names: tuple[str, ...], values: FloatArray
                      ) -> dict[Side, tuple[FloatArray, FloatArray]]:
        """
        Return both soles' poses in the root link's frame (forward kinematics).

        :param names: joint names (the others at their neutral values).
        :param values: their positions [rad].
        :return: side -> (position [m], rotation).
        """
        return self.sole_poses(self._base_configuration(names, values))

    def body_in_base(self, names: tuple[str, ...], values: FloatArray
                     ) -> tuple[dict[Side, tuple[FloatArray, FloatArray]], FloatArray]:
        """
        Return both soles' poses and the whole-body CoM in the root link's frame.

        :param names: joint names (the others at their neutral values).
        :param values: their positions [rad].
        :return: side -> (sole position [m], rotation), and the CoM ``[x, y, z]`` [m].
        """
        q = self._base_configuration(names, values)
        return self.sole_poses(q), self.com(q)

    def _base_configuration(self, names: tuple[str, ...], values: FloatArray) -> FloatArray:
        """Return the configuration with these joints, the root link at the origin."""
        return self.configuration(np.zeros(3), np.eye(3), {},
                                  self.set_joint_positions(self.neutral, names, values))

    @property
    def total_mass(self) -> float:
        """Return the robot's mass [kg]."""
        return float(pin.computeTotalMass(self.model))

    def _leg_geometry(self, spec: LegSpec) -> LegGeometry:
        model, data = self.model, self.model.createData()
        if not model.existFrame(spec.sole_frame):
            raise ModelError(f'no frame {spec.sole_frame!r}')
        self._check_chain(spec)   # names each joint that is not where a leg has it
        if len(spec.joints) != 6:
            raise ModelError(f'a leg needs 6 joints, got {list(spec.joints)}')
        q = pin.neutral(model)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        origins, axes = [], []
        for name in spec.joints:
            joint_id = model.getJointId(name)
            jacobian = pin.getJointJacobian(model, data, joint_id, pin.ReferenceFrame.WORLD)
            origins.append(data.oMi[joint_id].translation.copy())
            axes.append(jacobian[3:, model.joints[joint_id].idx_v].copy())
        signs = []
        for name, role, axis, standard in zip(spec.joints, LEG_ROLES, axes, STANDARD_AXES):
            dot = float(axis @ np.array(standard))
            if abs(abs(dot) - 1.0) > 1e-9:
                raise ModelError(
                    f'joint {name!r}, the {role} of its leg, turns about '
                    f'{np.round(axis, 3).tolist()} in the base frame; the {role} turns about '
                    f'{"xyz"[standard.index(1)]} (either sign)')
            signs.append(math.copysign(1.0, dot))
        hip, gap = closest_point(origins[0], axes[0], origins[2], axes[2])
        roll_hip, gap_roll = closest_point(origins[1], axes[1], origins[2], axes[2])
        ankle, gap_ankle = closest_point(origins[4], axes[4], origins[5], axes[5])
        if max(gap, gap_roll, gap_ankle, float(np.linalg.norm(hip - roll_hip))) > 1e-9:
            raise ModelError('hip or ankle axes do not intersect')
        knee = origins[3]
        if max(abs(knee[0] - hip[0]), abs(ankle[0] - hip[0]), abs(ankle[1] - hip[1])) > 1e-9:
            raise ModelError('the leg is not straight and vertical at the zero configuration')
        sole = data.oMf[model.getFrameId(spec.sole_frame)]
        if not np.allclose(sole.rotation, np.eye(3), atol=1e-12):
            raise ModelError('the sole frame must be parallel to the base at zero')
        index = [model.joints[model.getJointId(n)].idx_q for n in spec.joints]
        v_index = [model.joints[model.getJointId(n)].idx_v for n in spec.joints]
        return LegGeometry(
            hip=hip, thigh=float(hip[2] - knee[2]), shank=float(knee[2] - ankle[2]),
            sole_from_ankle=sole.translation - ankle, signs=np.array(signs),
            lower=model.lowerPositionLimit[index].copy(),
            upper=model.upperPositionLimit[index].copy(),
            velocity=model.velocityLimit[v_index].copy())

    def _check_chain(self, spec: LegSpec) -> None:
        """Refuse leg joints that are not the sole's kinematic chain from the root link."""
        chain = list(moving_chain(self.model, spec.sole_frame))
        if len(chain) != 6:
            raise ModelError(
                f'the chain from the root link to {spec.sole_frame!r} has {len(chain)} '
                f'moving joints {chain}; a leg needs 6 ({", ".join(LEG_ROLES)})')
        for name, expected, role in zip(spec.joints, chain, LEG_ROLES):
            if name != expected:
                raise ModelError(
                    f'joint {name!r} is given as the {role} of the leg to '
                    f'{spec.sole_frame!r}, whose chain from the root link is {chain}')

    def leg_ik(self, side: Side, p_base_sole: FloatArray, R_base_sole: FloatArray  # noqa: N803
               ) -> tuple[FloatArray, IkStatus]:
        """
        Return the leg joint angles that put a sole at a pose in the base frame.

        :param side: which leg.
        :param p_base_sole: sole position in the base frame [m].
        :param R_base_sole: sole orientation in the base frame.
        :return: six joint angles in the model's conventions [rad] (always finite, within
            limits) and the status.
        """
        geometry = self.geometry[side]
        # Plain floats: these 3x3 products cost more in numpy than the rest of the solve.
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R_base_sole.tolist()
        px, py, pz = p_base_sole.tolist()
        if not math.isfinite(px + py + pz + r00 + r01 + r02 + r10 + r11 + r12 + r20 + r21
                             + r22):
            return np.clip(np.zeros(6), geometry.lower, geometry.upper), IkStatus.INVALID_INPUT
        a, b = geometry.thigh, geometry.shank
        ox, oy, oz = geometry.sole_from_ankle_list
        hx, hy, hz = geometry.hip_list
        # Hip centre seen from the ankle frame: R^T (hip - (p_sole - R offset)).
        dx = hx - px + r00 * ox + r01 * oy + r02 * oz
        dy = hy - py + r10 * ox + r11 * oy + r12 * oz
        dz = hz - pz + r20 * ox + r21 * oy + r22 * oz
        rx = r00 * dx + r10 * dy + r20 * dz
        ry = r01 * dx + r11 * dy + r21 * dz
        rz = r02 * dx + r12 * dy + r22 * dz
        length = math.sqrt(rx * rx + ry * ry + rz * rz)
        status = IkStatus.OK
        longest, shortest = (a + b) * (1.0 - REACH_MARGIN), abs(a - b) + REACH_MARGIN
        if length > longest or length < shortest:
            # Nearest reachable pose: keep the direction, clamp the hip-ankle distance.
            status = IkStatus.UNREACHABLE
            target = min(max(length, shortest), longest)
            if length < 1e-12:
                rx, ry, rz, length = 0.0, 0.0, target, target
            else:
                scale = target / length
                rx, ry, rz, length = rx * scale, ry * scale, rz * scale, target
        cos_knee = (length * length - a * a - b * b) / (2.0 * a * b)
        knee = math.acos(min(1.0, max(-1.0, cos_knee)))
        ankle_pitch_offset = math.asin(min(1.0, a / length * math.sin(math.pi - knee)))
        ankle_roll = math.atan2(ry, rz)
        if ankle_roll > math.pi / 2.0:
            ankle_roll -= math.pi
        elif ankle_roll < -math.pi / 2.0:
            ankle_roll += math.pi
        ankle_pitch = (-math.atan2(rx, math.copysign(math.sqrt(ry * ry + rz * rz), rz))
                       - ankle_pitch_offset)
        # Hip rotation Rz Rx Ry = R_base_sole Rx(-roll) Ry(-(pitch + knee)): the entries used.
        cr, sr = math.cos(ankle_roll), math.sin(ankle_roll)
        cp, sp = math.cos(ankle_pitch + knee), math.sin(ankle_pitch + knee)
        # M = R Rx(-roll): columns m0 = R e0, m1 = R (0, cr, -sr), m2 = R (0, sr, cr).
        m01, m11, m21 = r01 * cr - r02 * sr, r11 * cr - r12 * sr, r21 * cr - r22 * sr
        m22 = r21 * sr + r22 * cr
        # H = M Ry(-q): column 0 = cp m0 + sp m2, column 1 = m1, column 2 = -sp m0 + cp m2.
        h01, h11, h21 = m01, m11, m21
        h20 = cp * r20 + sp * m22
        h22 = -sp * r20 + cp * m22
        hip_yaw = math.atan2(-h01, h11)
        cz, sz = math.cos(hip_yaw), math.sin(hip_yaw)
        hip_roll = math.atan2(h21, -h01 * sz + h11 * cz)
        hip_pitch = math.atan2(-h20, h22)
        angles = (hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll)
        q = []
        for angle, (sign, low, high) in zip(angles, geometry.bounds):
            value = sign * angle
            if value < low or value > high:
                value = low if value < low else high
                if status is IkStatus.OK:
                    status = IkStatus.JOINT_LIMIT
            q.append(value)
        return np.array(q), status

    def configuration(self, p_world_base: FloatArray, R_world_base: FloatArray,  # noqa: N803
                      legs: dict[Side, FloatArray], q: FloatArray | None = None) -> FloatArray:
        """
        Return a full configuration vector (free flyer, then joints).

        :param p_world_base: base position [m].
        :param R_world_base: base orientation.
        :param legs: side -> six leg joint angles [rad].
        :param q: configuration to start from (other joints kept), default neutral.
        :return: the configuration, Pinocchio order (quaternion xyzw).
        """
        config = (self.neutral if q is None else q).copy()
        config[:3] = p_world_base
        if R_world_base[2, 2] == 1.0:
            # Yaw only (the upright torso): the quaternion directly, 4x cheaper.
            yaw = math.atan2(R_world_base[1, 0], R_world_base[0, 0])
            config[3:7] = (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))
        else:
            # Not pin.Quaternion(R): in this Pinocchio it leaks some 80 bytes a call, which
            # at leg_ik's servo rate grew its resident memory 9 MiB every 5 min (docs/faults.md).
            config[3:7] = rotation_quaternion(R_world_base)
        for side, values in legs.items():
            config[self._leg_q_index[side]] = values
        return config

    def joint_limits(self, names: tuple[str, ...]) -> tuple[FloatArray, FloatArray, FloatArray]:
        """
        Return the URDF's limits of some joints.

        :param names: joint names.
        :return: lower and upper positions [rad], velocities [rad/s], in that order.
        :raises ModelError: naming a joint the robot does not have.
        """
        unknown = [name for name in names if name not in self._q_index]
        if unknown:
            raise ModelError(f'no joint(s) {unknown} in the robot description')
        ids = [self.model.getJointId(name) for name in names]
        q_index = [self.model.joints[i].idx_q for i in ids]
        v_index = [self.model.joints[i].idx_v for i in ids]
        return (self.model.lowerPositionLimit[q_index].copy(),
                self.model.upperPositionLimit[q_index].copy(),
                self.model.velocityLimit[v_index].copy())

    def joint_positions(self, q: FloatArray, names: tuple[str, ...]) -> FloatArray:
        """
        Return some joints' values from a configuration.

        :param q: the configuration.
        :param names: joint names.
        :return: their values [rad].
        """
        return np.array([q[self._q_index[name]] for name in names])

    def set_joint_positions(self, q: FloatArray, names: tuple[str, ...] | list[str],
                            values: FloatArray) -> FloatArray:
        """
        Return a configuration with some joints' values replaced.

        :param q: the configuration.
        :param names: joint names (unknown ones are ignored).
        :param values: their values [rad].
        :return: the new configuration.
        """
        out = q.copy()
        for name, value in zip(names, values):
            if name in self._q_index:
                out[self._q_index[name]] = value
        return out

    def sole_poses(self, q: FloatArray) -> dict[Side, tuple[FloatArray, FloatArray]]:
        """
        Return both soles' world poses (forward kinematics).

        :param q: the configuration.
        :return: side -> (position [m], rotation).
        """
        pin.framesForwardKinematics(self.model, self.data, q)
        poses = {}
        for side, spec in self.legs.items():
            frame = self.data.oMf[self.model.getFrameId(spec.sole_frame)]
            poses[side] = (frame.translation.copy(), frame.rotation.copy())
        return poses

    def com(self, q: FloatArray) -> FloatArray:
        """
        Return the whole-body CoM in the world frame [m].

        :param q: the configuration.
        :return: ``[x, y, z]``.
        """
        return np.array(pin.centerOfMass(self.model, self.data, q), dtype=np.float64)

    def static_torques(self, q: FloatArray, left_share: float,
                       com_acceleration: FloatArray | None = None) -> FloatArray:
        """
        Return the joint torques that hold a configuration against gravity.

        The floor carries the weight through the soles: ``left_share`` of it through the
        left one, the rest through the right. Each sole's wrench is the one that alone
        balances the floating base; their blend balances it too. With a CoM acceleration,
        every body also feels the inertial force of that acceleration (d'Alembert: gravity
        tilted by it), which is the ankle torque that moves the centre of pressure away from
        under the CoM.

        :param q: the configuration.
        :param left_share: share of the weight on the left sole, in [0, 1].
        :param com_acceleration: the CoM's acceleration, in the configuration's frame
            [m/s^2], or None.
        :return: torques, one per velocity of the model (the base's six first) [N m].
        """
        model, data = self.model, self.data
        if com_acceleration is not None:
            standard = model.gravity.linear.copy()
            model.gravity.linear = standard - np.asarray(com_acceleration, dtype=float)
            try:
                gravity = pin.computeGeneralizedGravity(model, data, q)
            finally:
                model.gravity.linear = standard
        else:
            gravity = pin.computeGeneralizedGravity(model, data, q)
        support = np.zeros(model.nv)
        for side, share in ((Side.LEFT, left_share), (Side.RIGHT, 1.0 - left_share)):
            if share <= 0.0:
                continue
            frame = self._sole_frame_id[side]
            jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.ReferenceFrame.LOCAL)
            wrench = np.linalg.solve(jacobian[:, :6].T, gravity[:6])
            support += share * (jacobian.T @ wrench)
        return np.asarray(gravity - support, dtype=np.float64)

    def velocity_indices(self, names: tuple[str, ...]) -> NDArray[np.int64]:
        """
        Return the velocity (and torque) vector indices of some joints.

        :param names: joint names.
        :return: indices into a velocity vector.
        """
        return np.array([self.model.joints[self.model.getJointId(n)].idx_v for n in names])

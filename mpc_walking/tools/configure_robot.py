"""
Write a robot's params file from its URDF: what follows from the description is derived.

Usage: ``python -m mpc_walking.tools.configure_robot URDF --out my_robot.yaml
[--left-sole FRAME --right-sole FRAME] [--servo-stiffness K --servo-armature J ...]``.

Derived (each rule was fitted so that the package's OP3-like URDF gives back exactly the
gait it ships, which was measured on it; docs/your_robot.md has the table):

- the leg joints: each sole frame's chain from the root link (six moving joints, checked
  as the leg IK checks them);
- ``com_height``: the standing CoM height at the OP3's knee bend (the knee angle its
  shipped 0.22 m gives: bent enough that the stretching leg of a 0.2 m/s step stays within
  its joint speeds), rounded to 5 mm;
- ``foot_length`` / ``foot_width`` (the MPC's ZMP rectangle): the sole's collision box,
  70 % of its length and 65 % of its width, rounded to 5 mm;
- ``foot_separation`` and the stance width: the natural distance between the soles at the
  zero configuration, or the sole's width plus 2 cm if that is more (the feet must not
  touch), or the OP3's 0.1 m scaled by leg length if that is more (a robot standing
  narrower for its size meets a sideways push with less support: the second robot at its
  hips' 0.115 m recovered 10 and 11 of 16 sideways pushes standing, at 0.13 m 13 and 13 as
  the OP3; docs/your_robot.md), rounded up to 5 mm;
- step span, step heights and command limits: the OP3's, scaled by leg length (thigh plus
  shank: the same gait, geometrically similar, at the same cadence);
- the base frame (the root link), the joint order and, for the simulator, the stance;
- ``servo_tracking_damping``: the damping the OP3's command adds on the joint velocity
  error, 0.5 N m s/rad, is a share of its servo's critical damping ``2 sqrt(k J)``; another
  servo gets the same share (the servo tracking loop stays off, as on the OP3: through a
  measurement's delay it took the damping of the least damped servos away,
  docs/robustness.md).

Not derived: the servos (stiffness, damping, armature, dry friction, torque limit). The
URDF's ``<dynamics>`` damping and friction and ``<limit effort>`` are used when present;
stiffness and armature must be measured (``python -m mpc_walking.tools.identify_servos``)
and are the OP3's, marked so, until then.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
import sys
import xml.etree.ElementTree as ElementTree  # noqa: N813 (the stdlib's own name)

from mpc_walking.core.legs.servo_compensation import ServoModel
from mpc_walking.core.legs.whole_body import JointSpacePose, standing_targets, WholeBodyIk
from mpc_walking.core.robot.leg_chain import LegSpec, ModelError
from mpc_walking.core.robot.robot_model import moving_chain, RobotModel
from mpc_walking.core.walk_types import Side
from mpc_walking.sim.model import robot_links
import numpy as np
import pinocchio as pin

OP3_LEG_LENGTH = 0.22015
"""Thigh plus shank of op3_like.urdf [m]: the reference of the scaled figures."""
OP3_KNEE_BEND = 1.6141
"""The knee angle of op3_like.urdf standing at its shipped CoM height 0.22 m [rad]."""
OP3_STANCE = 0.1
"""The OP3's shipped stance width and foot separation [m]: the least, scaled by leg length."""
SCALED = {   # the OP3's shipped figures that scale with leg length
    ('walk_planner', 'max_step_length'): 0.2, ('walk_planner', 'max_step_width'): 0.25,
    ('walk_planner', 'max_forward'): 0.1, ('walk_planner', 'max_lateral'): 0.05,
    ('leg_ik', 'step_height'): 0.02, ('leg_ik', 'quick_step_height'): 0.03,
}
ZMP_SHARE = (0.7, 0.65)
"""Share of the sole's length and width the MPC's ZMP rectangle uses [-]."""
FOOT_GAP = 0.02
"""Least gap between the soles standing [m]."""

MEASURED = ('servo_stiffness', 'servo_damping', 'servo_armature', 'servo_frictionloss',
            'servo_torque_limit')
"""The servo figures that must be measured on the robot (or read from its URDF)."""
OP3_SERVO = {'servo_stiffness': 21.1, 'servo_damping': 1.084, 'servo_armature': 0.045,
             'servo_frictionloss': 0.03, 'servo_torque_limit': 5.0}
OP3_DAMPING_SHARE = ServoModel().tracking_damping / (
    2.0 * math.sqrt(OP3_SERVO['servo_stiffness'] * OP3_SERVO['servo_armature']))
"""What leg_ik's ``servo_tracking_damping`` adds to the OP3's servos, as a share of their
critical damping 2 sqrt(k J) [-] (the sweep in docs/robustness.md)."""


def _round(value: float, step: float = 0.005) -> float:
    return round(round(value / step) * step, 6)


def _ceil(value: float, step: float = 0.005) -> float:
    return round(math.ceil(value / step - 1e-9) * step, 6)


def find_soles(model: pin.Model) -> tuple[str, str]:
    """
    Return the left and right sole frames: the frames whose names say 'sole'.

    :param model: the model.
    :return: left, right.
    :raises ModelError: unless exactly one of each is found (then name them).
    """
    soles = [str(f.name) for f in model.frames if 'sole' in str(f.name).lower()
             and f.type == pin.FrameType.BODY]
    left = [s for s in soles if s.lower().startswith(('l_', 'left'))]
    right = [s for s in soles if s.lower().startswith(('r_', 'right'))]
    if len(left) != 1 or len(right) != 1:
        raise ModelError(f'cannot tell the sole frames from {soles}: '
                         'name them with --left-sole and --right-sole')
    return left[0], right[0]


def sole_box(urdf: str, sole_frame: str) -> tuple[float, float]:
    """
    Return the length and width of the collision box the sole frame lies on the bottom of.

    :param urdf: the URDF text.
    :param sole_frame: the sole frame (a link attached by fixed joints).
    :return: (length, width) [m].
    :raises ModelError: when no box of the sole's link has its bottom face at the frame.
    """
    try:
        links = robot_links(urdf, {'sole': sole_frame})
    except ValueError as error:
        raise ModelError(str(error)) from error
    foot, sole_z = links.foot_bodies['sole'], links.sole_offset['sole'][2]
    link = next(link for link in ElementTree.fromstring(urdf).iter('link')
                if link.get('name') == foot)
    for collision in link.iter('collision'):
        box = collision.find('geometry/box')
        if box is None:
            continue
        size = [float(v) for v in str(box.get('size')).split()]
        place = collision.find('origin')
        centre = [float(v) for v in (place.get('xyz', '0 0 0') if place is not None
                                     else '0 0 0').split()]
        if abs(centre[2] - size[2] / 2.0 - sole_z) < 1e-3:
            return size[0], size[1]
    raise ModelError(f'no collision box of {foot!r} has its bottom face at {sole_frame!r}: '
                     'give the sole size with --sole-size')


def knee_angle(model: RobotModel, com_height: float, stance_width: float) -> float:
    """
    Return the left knee's bend standing at a CoM height.

    :param model: the robot.
    :param com_height: [m].
    :param stance_width: distance between the soles [m].
    :return: |knee angle| [rad].
    """
    spec = model.legs[Side.LEFT]
    pose = JointSpacePose(WholeBodyIk(model, 20), spec.joints + model.legs[Side.RIGHT].joints)
    return abs(float(pose(standing_targets(com_height, stance_width))[3]))


def com_height_at_knee(model: RobotModel, knee: float, stance_width: float) -> float:
    """
    Return the standing CoM height at which the knee bends this much (bisection).

    :param model: the robot.
    :param knee: knee angle [rad].
    :param stance_width: distance between the soles [m].
    :return: CoM height [m].
    """
    geometry = model.geometry[Side.LEFT]
    low, high = 0.3 * (geometry.thigh + geometry.shank), 1.5 * (geometry.thigh + geometry.shank)
    for _ in range(50):
        middle = (low + high) / 2.0
        if knee_angle(model, middle, stance_width) > knee:
            low = middle
        else:
            high = middle
    return (low + high) / 2.0


def derive(urdf_path: Path, left_sole: str | None = None, right_sole: str | None = None,
           sole_size: tuple[float, float] | None = None, servo: dict[str, float] | None = None
           ) -> dict[str, dict[str, object]]:
    """
    Return a robot's parameters, by node, derived from its URDF.

    :param urdf_path: the URDF.
    :param left_sole: the left sole frame (default: found by name).
    :param right_sole: the right one.
    :param sole_size: the sole's length and width (default: its collision box) [m].
    :param servo: measured servo figures (leg_ik's ``servo_*`` names).
    :return: node -> parameter -> value.
    :raises ModelError: when the legs cannot be solved (naming the joint or frame).
    """
    urdf = urdf_path.read_text()
    model = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())
    if left_sole is None or right_sole is None:
        left_sole, right_sole = find_soles(model)
    legs = [LegSpec(moving_chain(model, sole), sole)  # type: ignore[arg-type]
            for sole in (left_sole, right_sole)]
    robot = RobotModel(urdf, *legs)   # checks the chains as the nodes will
    length, width = sole_size or sole_box(urdf, left_sole)
    soles = robot.soles_in_base((), np.zeros(0))
    natural = abs(float(soles[Side.LEFT][0][1] - soles[Side.RIGHT][0][1]))
    geometry = robot.geometry[Side.LEFT]
    scale = (geometry.thigh + geometry.shank) / OP3_LEG_LENGTH
    separation = _ceil(max(natural, width + FOOT_GAP, OP3_STANCE * scale))
    com_height = _round(com_height_at_knee(robot, OP3_KNEE_BEND, separation))
    joints = [*legs[0].joints, *legs[1].joints]
    servos = {**OP3_SERVO, **_urdf_servo(urdf, legs[0].joints[3]), **(servo or {})}
    planner: dict[str, object] = {
        'com_height': com_height, 'foot_length': _round(ZMP_SHARE[0] * length),
        'foot_width': _round(ZMP_SHARE[1] * width), 'foot_separation': separation,
        'stance_width': separation, 'base_frame': robot.root_link,
        'left_leg_joints': list(legs[0].joints), 'right_leg_joints': list(legs[1].joints),
        'left_sole_frame': left_sole, 'right_sole_frame': right_sole}
    leg_ik: dict[str, object] = {
        'joint_order': joints, 'left_leg_joints': list(legs[0].joints),
        'right_leg_joints': list(legs[1].joints), 'left_sole_frame': left_sole,
        'right_sole_frame': right_sole, 'com_height': com_height, 'stance_width': separation,
        **{k: v for k, v in servos.items() if k != 'servo_frictionloss'},
        'servo_tracking_damping': _round(OP3_DAMPING_SHARE * 2.0 * math.sqrt(
            servos['servo_stiffness'] * servos['servo_armature']), 0.05)}
    for (node, name), value in SCALED.items():
        (planner if node == 'walk_planner' else leg_ik)[name] = _round(value * scale)
    sim: dict[str, object] = {
        'servo_kp': servos['servo_stiffness'], 'servo_damping': servos['servo_damping'],
        'armature': servos['servo_armature'], 'frictionloss': servos['servo_frictionloss'],
        'servo_torque_limit': servos['servo_torque_limit']}
    return {'walk_planner': planner, 'leg_ik': leg_ik, 'mujoco_sim': sim}


def _urdf_servo(urdf: str, joint_name: str) -> dict[str, float]:
    """Return the servo figures a URDF joint states (damping, friction, effort)."""
    root = ElementTree.fromstring(urdf)
    joint = next(j for j in root.iter('joint') if j.get('name') == joint_name)
    figures = {}
    dynamics, limit = joint.find('dynamics'), joint.find('limit')
    if dynamics is not None and dynamics.get('damping'):
        figures['servo_damping'] = float(str(dynamics.get('damping')))
    if dynamics is not None and dynamics.get('friction'):
        figures['servo_frictionloss'] = float(str(dynamics.get('friction')))
    if limit is not None and limit.get('effort'):
        figures['servo_torque_limit'] = float(str(limit.get('effort')))
    return figures


def _yaml(value: object) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, str):
        return f"'{value}'"
    if isinstance(value, list):
        return '[' + ', '.join(_yaml(v) for v in value) + ']'
    return repr(value)


NODE_NOTES = {
    'walk_planner': 'the gait and the legs, derived from the URDF',
    'leg_ik': 'the legs, the standing pose, the swing and the servo model',
    'mujoco_sim': "the simulated robot's servos (read by the simulation tools only)",
}


def params_file(parameters: dict[str, dict[str, object]], urdf: str,
                measured: frozenset[str]) -> str:
    """
    Return the params file's text (ROS 2 params YAML, one section per node).

    :param parameters: node -> parameter -> value, from :func:`derive`.
    :param urdf: the ``robot_description_file`` to write.
    :param measured: the ``servo_*`` figures that were given (the others are marked).
    :return: the YAML text.
    """
    lines = ['# Written by `python -m mpc_walking.tools.configure_robot`; every parameter not',
             "# here keeps the node's default. Rules: docs/your_robot.md."]
    sim_names = {'servo_kp': 'servo_stiffness', 'servo_damping': 'servo_damping',
                 'armature': 'servo_armature', 'frictionloss': 'servo_frictionloss',
                 'servo_torque_limit': 'servo_torque_limit'}
    for node, values in parameters.items():
        lines += [f'# {node}: {NODE_NOTES[node]}', f'{node}:', '  ros__parameters:']
        if node != 'mujoco_sim':
            lines.append(f"    robot_description_file: '{urdf}'")
        for name, value in values.items():
            servo = sim_names.get(name, name) if node == 'mujoco_sim' else name
            note = ("  # NOT MEASURED: the OP3's; see tools/identify_servos"
                    if servo in MEASURED and servo not in measured else '')
            lines.append(f'    {name}: {_yaml(value)}{note}')
    return '\n'.join(lines) + '\n'


def main(argv: list[str] | None = None) -> int:
    """
    Derive the parameters and write the params file.

    :param argv: arguments (default: sys.argv).
    :return: 0, or 1 when the URDF's legs cannot be served (the reason printed).
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('urdf', type=Path, help="the robot's URDF")
    parser.add_argument('--out', type=Path, required=True, help='params file to write')
    parser.add_argument('--urdf-name', default=None,
                        help='robot_description_file to write (default: the URDF path as '
                             'given; package://PACKAGE/PATH for a URDF installed with a '
                             'package)')
    parser.add_argument('--left-sole', help='left sole frame (default: found by name)')
    parser.add_argument('--right-sole', help='right sole frame')
    parser.add_argument('--sole-size', type=float, nargs=2, metavar=('LENGTH', 'WIDTH'),
                        help="the sole's contact patch [m] (default: its collision box)")
    for name, unit in (('stiffness', 'N m/rad'), ('damping', 'N m s/rad'),
                       ('armature', 'kg m^2'), ('frictionloss', 'N m'),
                       ('torque-limit', 'N m')):
        parser.add_argument(f'--servo-{name}', type=float,
                            help=f'measured servo {name.replace("-", " ")} [{unit}]')
    args = parser.parse_args(argv)
    servo = {f'servo_{name}': getattr(args, f'servo_{name}')
             for name in ('stiffness', 'damping', 'armature', 'frictionloss', 'torque_limit')
             if getattr(args, f'servo_{name}') is not None}
    try:
        parameters = derive(args.urdf, args.left_sole, args.right_sole,
                            tuple(args.sole_size) if args.sole_size else None, servo)
    except (ModelError, OSError) as error:
        print(f'configure_robot: {error}', file=sys.stderr)
        return 1
    measured = frozenset(servo) | frozenset(_urdf_servo(args.urdf.read_text(), str(
        parameters['leg_ik']['left_leg_joints'][3])))  # type: ignore[index]
    args.out.write_text(params_file(parameters, args.urdf_name or str(args.urdf), measured))
    planner = parameters['walk_planner']
    print(f'wrote {args.out}: CoM height {planner["com_height"]} m, ZMP rectangle '
          f'{planner["foot_length"]} x {planner["foot_width"]} m, feet '
          f'{planner["foot_separation"]} m apart, steps up to {planner["max_step_length"]} m')
    return 0


if __name__ == '__main__':
    sys.exit(main())

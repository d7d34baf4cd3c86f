"""
Write urdf/tall_kid.urdf, the second robot: a taller, heavier humanoid, built unlike the OP3.

Usage: ``python urdf/generate_tall_kid.py``.

It is this project's own design (no source model), made to differ from ``op3_like.urdf``
wherever a robot can: legs 27 % longer (thigh and shank 0.14 m against 0.110 m), 1.8 times
the mass (5.6 kg), a larger foot (0.16 x 0.095 m), hips 0.09 m apart (0.07 m), other joint,
link and sole frame names, every joint axis along +x / +y / +z on both sides (the OP3's
point along -z / -x and mirror between the sides), arms with one shoulder joint each, and
servos of a larger class (velocity limit 5.6 rad/s, effort 8.4 N m: the figures a
Dynamixel MX-106 class servo is sold with). Links are boxes of uniform density, so each
inertia follows from its box; the collision shapes are those boxes.
"""

from __future__ import annotations

from pathlib import Path
import sys

THIGH = 0.14
SHANK = 0.14
HIP_Y = 0.045          # hip centre beside the torso origin [m]
HIP_Z = -0.085         # hip centre below the torso origin [m]
ANKLE_TO_SOLE = 0.035  # ankle centre above the sole [m]
FOOT = (0.16, 0.095, 0.012)   # sole box: length, width, thickness [m]
FOOT_CENTRE = (0.012, 0.008)  # sole centre ahead of and outward of the ankle centre [m]
VELOCITY = 5.6   # rad/s
EFFORT = 8.4     # N m
DAMPING = 1.6    # N m s/rad
FRICTION = 0.05  # N m
# Joint limits [rad] in this URDF's axes (all +x/+y/+z, the same on both sides).
LIMITS = {
    'hip_yaw': (-0.8, 0.8), 'hip_roll': (-0.9, 0.9), 'hip_pitch': (-1.6, 0.6),
    'knee': (-0.05, 2.3), 'ankle_pitch': (-1.2, 1.2), 'ankle_roll': (-0.9, 0.9),
    'shoulder_pitch': (-3.1, 3.1),
}
AXES = {'hip_yaw': (0, 0, 1), 'hip_roll': (1, 0, 0), 'hip_pitch': (0, 1, 0), 'knee': (0, 1, 0),
        'ankle_pitch': (0, 1, 0), 'ankle_roll': (1, 0, 0), 'shoulder_pitch': (0, 1, 0)}


def _fmt(values: tuple[float, ...]) -> str:
    return ' '.join(f'{v:.9g}' for v in values)


def _link(name: str, mass: float, size: tuple[float, float, float],
          centre: tuple[float, float, float]) -> str:
    """Return a link: a uniform box of this mass, size and centre (link frame)."""
    x, y, z = size
    ixx, iyy, izz = (mass / 12.0 * (y * y + z * z), mass / 12.0 * (x * x + z * z),
                     mass / 12.0 * (x * x + y * y))
    return (f'  <link name="{name}">\n    <inertial>\n      <origin xyz="{_fmt(centre)}"/>\n'
            f'      <mass value="{mass:.9g}"/>\n'
            f'      <inertia ixx="{ixx:.9g}" ixy="0" ixz="0" iyy="{iyy:.9g}" iyz="0" '
            f'izz="{izz:.9g}"/>\n    </inertial>\n'
            f'    <collision>\n      <origin xyz="{_fmt(centre)}"/>\n'
            f'      <geometry><box size="{_fmt(size)}"/></geometry>\n    </collision>\n'
            '  </link>\n')


def _joint(name: str, kind: str, parent: str, child: str,
           xyz: tuple[float, float, float]) -> str:
    text = (f'  <joint name="{name}" type="{"revolute" if kind in AXES else "fixed"}">\n'
            f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
            f'    <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>\n')
    if kind in AXES:
        low, high = LIMITS[kind]
        text += (f'    <axis xyz="{_fmt(AXES[kind])}"/>\n'
                 f'    <limit lower="{low}" upper="{high}" velocity="{VELOCITY}" '
                 f'effort="{EFFORT}"/>\n'
                 f'    <dynamics damping="{DAMPING}" friction="{FRICTION}"/>\n')
    return text + '  </joint>\n'


def _leg(side: str) -> str:
    s = 1.0 if side == 'left' else -1.0
    foot_x, foot_y = FOOT_CENTRE
    sole_z = -ANKLE_TO_SOLE
    parts = [
        _joint(f'{side}_hip_yaw_joint', 'hip_yaw', 'torso', f'{side}_hip_yaw_link',
               (0.0, s * HIP_Y, HIP_Z + 0.035)),
        _link(f'{side}_hip_yaw_link', 0.10, (0.05, 0.04, 0.03), (0.0, 0.0, -0.015)),
        _joint(f'{side}_hip_roll_joint', 'hip_roll', f'{side}_hip_yaw_link',
               f'{side}_hip_roll_link', (0.0, 0.0, -0.035)),
        _link(f'{side}_hip_roll_link', 0.15, (0.05, 0.05, 0.04), (0.0, 0.0, 0.0)),
        _joint(f'{side}_hip_pitch_joint', 'hip_pitch', f'{side}_hip_roll_link',
               f'{side}_thigh_link', (0.0, 0.0, 0.0)),
        _link(f'{side}_thigh_link', 0.38, (0.05, 0.055, THIGH), (0.0, 0.0, -THIGH / 2.0)),
        _joint(f'{side}_knee_joint', 'knee', f'{side}_thigh_link', f'{side}_shank_link',
               (0.0, 0.0, -THIGH)),
        _link(f'{side}_shank_link', 0.32, (0.045, 0.05, SHANK), (0.0, 0.0, -SHANK / 2.0)),
        _joint(f'{side}_ankle_pitch_joint', 'ankle_pitch', f'{side}_shank_link',
               f'{side}_ankle_link', (0.0, 0.0, -SHANK)),
        _link(f'{side}_ankle_link', 0.10, (0.05, 0.045, 0.035), (0.0, 0.0, 0.0)),
        _joint(f'{side}_ankle_roll_joint', 'ankle_roll', f'{side}_ankle_link',
               f'{side}_foot_link', (0.0, 0.0, 0.0)),
        _link(f'{side}_foot_link', 0.25, FOOT,
              (foot_x, s * foot_y, sole_z + FOOT[2] / 2.0)),
        _joint(f'{side}_foot_sole_joint', 'fixed', f'{side}_foot_link', f'{side}_foot_sole',
               (foot_x, s * foot_y, sole_z)),
        f'  <link name="{side}_foot_sole"/>\n',
    ]
    return ''.join(parts)


def _arm(side: str) -> str:
    s = 1.0 if side == 'left' else -1.0
    return (_joint(f'{side}_shoulder_pitch_joint', 'shoulder_pitch', 'torso',
                   f'{side}_arm_link', (0.0, s * 0.095, 0.12))
            + _link(f'{side}_arm_link', 0.30, (0.045, 0.045, 0.2), (0.0, 0.0, -0.09)))


def generate() -> str:
    """Return the URDF text."""
    return ''.join([
        '<?xml version="1.0"?>\n',
        "<!-- Generated by urdf/generate_tall_kid.py: this project's own mesh-free test "
        'humanoid (uniform boxes); see urdf/NOTICE. -->\n<robot name="tall_kid">\n',
        _link('torso', 2.3, (0.11, 0.16, 0.2), (-0.01, 0.0, 0.06)),
        _joint('head_joint', 'fixed', 'torso', 'head_link', (0.0, 0.0, 0.2)),
        _link('head_link', 0.35, (0.09, 0.1, 0.09), (0.0, 0.0, 0.04)),
        _arm('left'), _arm('right'), _leg('left'), _leg('right'),
        '</robot>\n'])


def main() -> int:
    """Write the URDF next to this script."""
    out = Path(__file__).with_name('tall_kid.urdf')
    out.write_text(generate())
    print(f'wrote {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

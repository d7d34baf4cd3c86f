"""
Write urdf/op3_like.urdf, a mesh-free OP3-like humanoid, from the MuJoCo Menagerie OP3 model.

Usage: ``python urdf/generate_urdf.py [urdf/source/robotis_op3.xml]`` (the default is the copy
of the source model kept in this repository, see urdf/NOTICE).

Kinematics and inertials are the source model's (inertia tensors rotated into the link
frames); meshes become primitive collision boxes; joint limits are this project's (see the
README); two offsets are rounded so that the hip and ankle axes intersect exactly (0.0241 m
to 0.024 m) and the leg inverse kinematics is closed-form in one pass. Sole frames
``l_sole``/``r_sole`` sit at the centre of the foot contact box, on its bottom face.
"""

from __future__ import annotations

import math
from pathlib import Path
import sys
import xml.etree.ElementTree as ElementTree

import numpy as np

# Joint limits [rad] chosen for walking (README, "Robot model"); right side mirrored.
LIMITS = {
    'hip_yaw': (-0.8, 0.8), 'hip_roll': (-0.9, 0.9), 'hip_pitch': (-1.6, 0.6),
    'knee': (-0.05, 2.3), 'ank_pitch': (-1.2, 1.2), 'ank_roll': (-0.9, 0.9),
    'sho_pitch': (-3.1, 3.1), 'sho_roll': (-1.6, 1.6), 'el': (-1.6, 1.6),
    'head_pan': (-1.6, 1.6), 'head_tilt': (-1.0, 1.0),
}
# Mirrored for the right side: these joints' axes flip sign between the sides.
MIRRORED = ('hip_pitch', 'knee', 'ank_pitch')
VELOCITY = 5.0   # rad/s: a Dynamixel XM430-W350 runs at 4.8 rad/s no-load at 12 V
EFFORT = 5.0     # N m: the source model's actuator force range
ROUNDED_OFFSETS = {'hip_pitch_link': 0.024, 'ank_roll_link': -0.024}
# Collision boxes (size, centre) per link, approximating the source meshes.
BOXES = {
    'body_link': ((0.09, 0.13, 0.13), (-0.01, 0.0, 0.06)),
    'head_tilt_link': ((0.07, 0.08, 0.07), (0.0, -0.019, 0.03)),
    'hip_roll_link': ((0.05, 0.035, 0.035), (0.012, 0.0, -0.01)),
    'hip_pitch_link': ((0.035, 0.045, 0.11), (0.0, -0.019, -0.055)),
    'knee_link': ((0.035, 0.045, 0.11), (0.0, -0.019, -0.055)),
    'ank_pitch_link': ((0.05, 0.035, 0.035), (-0.012, -0.019, 0.0)),
    'sho_roll_link': ((0.03, 0.09, 0.03), (-0.018, 0.045, 0.0)),
    'el_link': ((0.03, 0.12, 0.03), (-0.019, 0.06, 0.0)),
}
FOOT = ((0.127, 0.078, 0.008), (0.024, 0.0125, -0.0265))


def _floats(text: str) -> np.ndarray:
    return np.array([float(v) for v in text.split()])


def _rotation(wxyz: np.ndarray) -> np.ndarray:
    w, x, y, z = wxyz / np.linalg.norm(wxyz)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _fmt(values) -> str:
    return ' '.join(f'{v:.9g}' for v in values)


def _generic(name: str) -> str:
    return name[2:] if name[:2] in ('l_', 'r_') else name


def _inertial(body: ElementTree.Element) -> str:
    inertial = body.find('inertial')
    pos = _floats(inertial.get('pos'))
    rotation = _rotation(_floats(inertial.get('quat', '1 0 0 0')))
    tensor = rotation @ np.diag(_floats(inertial.get('diaginertia'))) @ rotation.T
    return (f'    <inertial>\n      <origin xyz="{_fmt(pos)}" rpy="0 0 0"/>\n'
            f'      <mass value="{float(inertial.get("mass")):.9g}"/>\n'
            f'      <inertia ixx="{tensor[0, 0]:.9g}" ixy="{tensor[0, 1]:.9g}" '
            f'ixz="{tensor[0, 2]:.9g}" iyy="{tensor[1, 1]:.9g}" iyz="{tensor[1, 2]:.9g}" '
            f'izz="{tensor[2, 2]:.9g}"/>\n    </inertial>\n')


def _box(size, centre, mirror: bool) -> str:
    x, y, z = centre
    return (f'    <collision>\n      <origin xyz="{_fmt((x, -y if mirror else y, z))}"/>\n'
            f'      <geometry><box size="{_fmt(size)}"/></geometry>\n    </collision>\n')


def _link(body: ElementTree.Element) -> str:
    name = body.get('name')
    generic = _generic(name)
    mirror = name.startswith('r_')
    text = f'  <link name="{name}">\n' + _inertial(body)
    if generic in BOXES:
        text += _box(*BOXES[generic], mirror)
    if generic == 'ank_roll_link':
        text += _box(*FOOT, mirror)
    return text + '  </link>\n'


def _joint(body: ElementTree.Element, parent: str) -> str:
    joint = body.find('joint')
    name, generic = joint.get('name'), _generic(joint.get('name'))
    pos = _floats(body.get('pos'))
    link = _generic(body.get('name'))
    if link in ROUNDED_OFFSETS:
        pos[0] = ROUNDED_OFFSETS[link]
    low, high = LIMITS[generic]
    if name.startswith('r_') and generic in MIRRORED:
        low, high = -high, -low
    return (f'  <joint name="{name}" type="revolute">\n'
            f'    <parent link="{parent}"/>\n    <child link="{body.get("name")}"/>\n'
            f'    <origin xyz="{_fmt(pos)}" rpy="0 0 0"/>\n'
            f'    <axis xyz="{_fmt(_floats(joint.get("axis")))}"/>\n'
            f'    <limit lower="{low}" upper="{high}" velocity="{VELOCITY}" effort="{EFFORT}"/>\n'
            f'    <dynamics damping="1.084" friction="0.03"/>\n  </joint>\n')


def _sole(side: str) -> str:
    size, (x, y, z) = FOOT
    y = y if side == 'l' else -y
    return (f'  <link name="{side}_sole"/>\n  <joint name="{side}_sole_fixed" type="fixed">\n'
            f'    <parent link="{side}_ank_roll_link"/>\n    <child link="{side}_sole"/>\n'
            f'    <origin xyz="{_fmt((x, y, z - size[2] / 2.0))}" rpy="0 0 0"/>\n  </joint>\n')


def generate(mjcf: Path) -> str:
    """
    Return the URDF text.

    :param mjcf: the Menagerie OP3 MJCF file.
    :return: the URDF document.
    """
    root = ElementTree.parse(mjcf).getroot()
    torso = root.find('worldbody/body')
    parts = ['<?xml version="1.0"?>\n',
             '<!-- Generated by urdf/generate_urdf.py from the ROBOTIS OP3 model of MuJoCo '
             'Menagerie (Apache-2.0); see urdf/NOTICE. Mesh-free: primitive collision boxes. '
             '-->\n<robot name="op3_like">\n']

    def walk(body: ElementTree.Element, parent: str | None) -> None:
        parts.append(_link(body))
        if parent is not None:
            parts.append(_joint(body, parent))
        for child in body.findall('body'):
            walk(child, body.get('name'))

    walk(torso, None)
    parts += [_sole('l'), _sole('r'), '</robot>\n']
    return ''.join(parts)


def main() -> int:
    """Write the URDF next to this script."""
    source = (Path(sys.argv[1]) if len(sys.argv) > 1
              else Path(__file__).with_name('source') / 'robotis_op3.xml')
    out = Path(__file__).with_name('op3_like.urdf')
    out.write_text(generate(source))
    print(f'wrote {out} ({math.ceil(out.stat().st_size / 1024)} KiB)')
    return 0


if __name__ == '__main__':
    sys.exit(main())

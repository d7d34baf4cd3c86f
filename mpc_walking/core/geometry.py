"""
Planar geometry, written once: angle wrapping, rotations, support rectangles.

Positions are in the world frame [m], yaws about the world z axis [rad]. A footstep's
position is the centre of its support rectangle (the sole centre), which is also the ZMP
reference while that foot supports the robot.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mpc_walking.core.walk_types import Footstep
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def wrap_angle(angle: float) -> float:
    """
    Return an angle wrapped to [-pi, pi].

    :param angle: [rad].
    :return: the same direction in [-pi, pi] [rad].
    """
    return math.atan2(math.sin(angle), math.cos(angle))


def mean_yaw(a: float, b: float) -> float:
    """
    Return the heading halfway between two yaws (along the shorter arc).

    :param a: [rad].
    :param b: [rad].
    :return: ``a + wrap(b - a) / 2`` [rad].
    """
    return a + wrap_angle(b - a) / 2.0


def yaw_rotation(yaw: float) -> FloatArray:
    """
    Return the 3x3 rotation about z.

    :param yaw: angle [rad].
    :return: ``R_z(yaw)``.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotate_planar(yaw: float | FloatArray, vector: FloatArray) -> FloatArray:
    """
    Return a planar vector rotated by one yaw, or by each of several.

    :param yaw: one yaw, or M yaws [rad].
    :param vector: ``[x, y]``.
    :return: ``[x, y]`` for one yaw, (M, 2) for M yaws.
    """
    c, s = np.cos(yaw), np.sin(yaw)
    rotated = np.stack([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]], axis=-1)
    return np.asarray(rotated, dtype=np.float64)


def quaternion_rotation(xyzw: FloatArray) -> FloatArray:
    """
    Return the rotation matrix of a unit quaternion.

    :param xyzw: ``(x, y, z, w)``, normalised.
    :return: 3x3 rotation.
    """
    x, y, z, w = (float(v) for v in xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rotation_quaternion(rotation: FloatArray) -> FloatArray:
    """
    Return the unit quaternion of a rotation matrix (Shepperd's method: stable at any angle).

    :param rotation: 3x3 rotation.
    :return: ``(x, y, z, w)`` with ``w >= 0``.
    """
    m = np.asarray(rotation, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    else:
        # The largest diagonal element keeps the square root away from zero.
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0, 0.0, 0.0, (m[k, j] - m[j, k]) / s]
        q[i] = s / 4
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
    quaternion = np.array(q)
    return -quaternion if quaternion[3] < 0.0 else quaternion


@dataclass(frozen=True)
class SupportRectangle:
    """
    A rectangle the ZMP must stay in, rotated by ``yaw``.

    :param x: world x of the centre [m].
    :param y: world y of the centre [m].
    :param yaw: orientation of the long axis [rad].
    :param half_length: half extent along the long axis [m].
    :param half_width: half extent across it [m].
    """

    x: float
    y: float
    yaw: float
    half_length: float
    half_width: float

    @classmethod
    def of_foot(cls, foot: Footstep, length: float, width: float) -> SupportRectangle:
        """
        Return the support rectangle of one foot.

        :param foot: the footstep.
        :param length: foot length l [m].
        :param width: foot width w [m].
        :return: the rectangle centred on the foot.
        """
        return cls(foot.x, foot.y, foot.yaw, length / 2.0, width / 2.0)

    @property
    def centre(self) -> FloatArray:
        """Return ``[x, y]`` [m]."""
        return np.array([self.x, self.y])

    @property
    def half_extents(self) -> FloatArray:
        """Return the right-hand side s of eq. (24), ``[l/2, l/2, w/2, w/2]`` [m]."""
        return np.array([self.half_length, self.half_length, self.half_width, self.half_width])

    def local(self, point: FloatArray) -> FloatArray:
        """
        Return a world point in this rectangle's frame [m].

        :param point: world ``[x, y]``.
        :return: ``[along, across]`` relative to the centre.
        """
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        d = np.asarray(point, dtype=float) - self.centre
        return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])

    def distance_outside(self, point: FloatArray) -> float:
        """
        Return how far a point lies outside the rectangle (0 when inside) [m].

        :param point: world ``[x, y]``.
        :return: Euclidean distance to the rectangle.
        """
        along, across = np.abs(self.local(point))
        return math.hypot(max(along - self.half_length, 0.0), max(across - self.half_width, 0.0))

    def distance_to_edge(self, point: FloatArray) -> float:
        """
        Return the distance from an inside point to the nearest edge (0 when outside) [m].

        :param point: world ``[x, y]``.
        :return: the margin left before the point leaves the rectangle.
        """
        along, across = np.abs(self.local(point))
        return max(min(self.half_length - float(along), self.half_width - float(across)), 0.0)

    def offset_ratio(self, point: FloatArray) -> float:
        """
        Return the distance from the centre relative to the half size [-].

        :param point: world ``[x, y]``.
        :return: ``max(|along| / half_length, |across| / half_width)``: 0 at the centre,
            1 on an edge.
        """
        along, across = np.abs(self.local(point))
        return max(float(along) / self.half_length, float(across) / self.half_width)


def edge_normals(yaw: float | FloatArray) -> FloatArray:
    """
    Return the outward edge normals of a rectangle rotated by ``yaw`` (eqs. 22, 23).

    :param yaw: one yaw or an array of M yaws [rad].
    :return: shape (4, 2) for one yaw, (M, 4, 2) for M yaws; columns are d_x and d_y.
    """
    c, s = np.cos(yaw), np.sin(yaw)
    normals = np.empty(np.shape(yaw) + (4, 2))
    normals[..., 0, 0], normals[..., 0, 1] = c, s
    normals[..., 1, 0], normals[..., 1, 1] = -c, -s
    normals[..., 2, 0], normals[..., 2, 1] = -s, c
    normals[..., 3, 0], normals[..., 3, 1] = s, -c
    return normals


def lateral_axis(yaw: float) -> FloatArray:
    """
    Return the unit vector pointing to the left of a foot with this yaw.

    :param yaw: foot yaw [rad].
    :return: ``[-sin yaw, cos yaw]``.
    """
    return np.array([-math.sin(yaw), math.cos(yaw)])


def double_support_rectangle(a: Footstep, b: Footstep, length: float,
                             width: float) -> SupportRectangle:
    """
    Return a rectangle inside the convex hull of two feet, aligned with foot ``a``.

    Along the foot it keeps the overlap of the two feet's extents, across it spans from the
    outer edge of one foot to the outer edge of the other, so it is conservative when the
    feet are offset; it is exact for parallel feet side by side.

    :param a: one foot; its yaw orients the rectangle.
    :param b: the other foot.
    :param length: foot length l [m].
    :param width: foot width w [m].
    :return: the double-support rectangle.
    """
    frame = SupportRectangle.of_foot(a, length, width)
    along_b, across_b = frame.local(b.position)
    half_l = length / 2.0
    low = max(-half_l, along_b - half_l)
    high = min(half_l, along_b + half_l)
    if high <= low:
        # The feet do not overlap along their axis: no safe common rectangle, keep foot a.
        return frame
    if abs(across_b) < width:
        # The feet overlap side to side too (crossed or touching): keep foot a.
        return frame
    side_low = min(-width / 2.0, across_b - width / 2.0)
    side_high = max(width / 2.0, across_b + width / 2.0)
    centre_local = np.array([(low + high) / 2.0, (side_low + side_high) / 2.0])
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    centre = a.position + np.array([c * centre_local[0] - s * centre_local[1],
                                    s * centre_local[0] + c * centre_local[1]])
    return SupportRectangle(float(centre[0]), float(centre[1]), a.yaw,
                            (high - low) / 2.0, (side_high - side_low) / 2.0)


def tilt_rotation(roll: float, pitch: float) -> FloatArray:
    """
    Return the rotation ``R_x(roll) R_y(pitch)``.

    :param roll: [rad].
    :param pitch: [rad].
    :return: 3x3 rotation.
    """
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    return np.array([[cp, 0.0, sp], [sr * sp, cr, -sr * cp], [-cr * sp, sr, cr * cp]])

"""
A leg chain as the analytic IK needs it: which joints, their geometry, and what can fail.

Each leg is hip yaw, roll, pitch, knee, ankle pitch, roll, with intersecting hip axes and
intersecting ankle axes (after Kajita et al., *Introduction to Humanoid Robotics*).
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
from functools import cached_property

from mpc_walking.core.errors import MpcWalkingError
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

# Joint order of a leg and the axis of each in the reference (all-positive) convention.
STANDARD_AXES = ((0, 0, 1), (1, 0, 0), (0, 1, 0), (0, 1, 0), (0, 1, 0), (1, 0, 0))
REACH_MARGIN = 1e-9
LEG_ROLES = ('hip yaw', 'hip roll', 'hip pitch', 'knee', 'ankle pitch', 'ankle roll')


class ModelError(MpcWalkingError):
    """
    The robot description does not fit the leg structure this package solves.

    :param reason: what is wrong.
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(f'robot model: {reason}')


class IkStatus(enum.Enum):
    """Outcome of one leg IK solve; the joint values are always finite."""

    OK = 'ok'
    UNREACHABLE = 'unreachable'
    """Too far or too close: the nearest reachable pose along the hip-ankle line."""
    JOINT_LIMIT = 'joint_limit'
    """Solved, then clamped to the joint limits."""
    INVALID_INPUT = 'invalid_input'
    """A non-finite target: the previous or zero configuration is returned."""


@dataclass(frozen=True)
class LegSpec:
    """
    Which joints and frame make a leg.

    :param joints: hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll names.
    :param sole_frame: the frame on the sole, at the centre of the contact patch.
    """

    joints: tuple[str, str, str, str, str, str]
    sole_frame: str


@dataclass(frozen=True)
class LegGeometry:
    """
    A leg's dimensions, in the base frame at the zero configuration.

    :param hip: hip centre (yaw, roll, pitch axes intersect) [m].
    :param thigh: hip centre to knee axis A [m].
    :param shank: knee axis to ankle centre B [m].
    :param sole_from_ankle: sole frame origin relative to the ankle centre [m].
    :param signs: +1/-1 per joint: model axis along the reference axis, or opposed.
    :param lower: lower joint limits [rad].
    :param upper: upper joint limits [rad].
    :param velocity: joint velocity limits [rad/s].
    """

    hip: FloatArray
    thigh: float
    shank: float
    sole_from_ankle: FloatArray
    signs: FloatArray
    lower: FloatArray
    upper: FloatArray
    velocity: FloatArray

    @cached_property
    def hip_list(self) -> list[float]:
        """Return the hip centre as plain floats [m]."""
        return [float(v) for v in self.hip]

    @cached_property
    def sole_from_ankle_list(self) -> list[float]:
        """Return the ankle-to-sole offset as plain floats [m]."""
        return [float(v) for v in self.sole_from_ankle]

    @cached_property
    def bounds(self) -> list[tuple[float, float, float]]:
        """Return (sign, lower, upper) per joint as plain floats."""
        return [(float(s), float(lo), float(hi))
                for s, lo, hi in zip(self.signs, self.lower, self.upper)]


def closest_point(p1: FloatArray, d1: FloatArray, p2: FloatArray, d2: FloatArray
                  ) -> tuple[FloatArray, float]:
    """Return the midpoint of closest approach of two lines and their distance."""
    w = p1 - p2
    a, b, c = d1 @ d1, d1 @ d2, d2 @ d2
    d, e = d1 @ w, d2 @ w
    denominator = a * c - b * b
    if abs(denominator) < 1e-12:
        raise ModelError('parallel axes where intersecting ones are expected')
    s, t = (b * e - c * d) / denominator, (a * e - b * d) / denominator
    q1, q2 = p1 + s * d1, p2 + t * d2
    return (q1 + q2) / 2.0, float(np.linalg.norm(q1 - q2))

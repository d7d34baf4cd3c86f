"""
The words every part of the walking stack shares: feet, footsteps, commands, gait modes.

Positions are in the world frame [m], yaws about the world z axis [rad].
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class Side(enum.IntEnum):
    """Which foot; the value is the sign of its lateral offset from the other foot."""

    LEFT = 1
    RIGHT = -1

    @property
    def other(self) -> Side:
        """Return the opposite foot."""
        return Side.RIGHT if self is Side.LEFT else Side.LEFT


@dataclass(frozen=True)
class Footstep:
    """
    A foot on the ground (or the pose of a swing foot).

    :param x: world x of the sole centre [m].
    :param y: world y of the sole centre [m].
    :param yaw: heading of the foot [rad].
    :param side: which foot.
    """

    x: float
    y: float
    yaw: float
    side: Side

    @property
    def position(self) -> FloatArray:
        """Return ``[x, y]`` [m]."""
        return np.array([self.x, self.y])

    def lateral_offset_of(self, point: FloatArray) -> float:
        """
        Return the signed distance of a point to the left of this foot's axis [m].

        :param point: world ``[x, y]``.
        :return: ``[-sin yaw, cos yaw] . (point - position)``.
        """
        d = np.asarray(point, dtype=float) - self.position
        return float(-math.sin(self.yaw) * d[0] + math.cos(self.yaw) * d[1])


class GaitMode(enum.Enum):
    """What the robot is doing."""

    STANDING = 'standing'
    """In double support, CoM brought to rest over both feet; no stepping."""
    STARTING = 'starting'
    """The first, weight-shifting step: the ZMP moves onto the first support foot."""
    WALKING = 'walking'
    """Stepping, one footstep every step duration."""


@dataclass(frozen=True)
class VelocityCommand:
    """
    A walking velocity in the robot frame.

    :param forward: along the robot's heading [m/s].
    :param lateral: to the robot's left [m/s].
    :param yaw_rate: counter-clockwise turn rate [rad/s].
    """

    forward: float = 0.0
    lateral: float = 0.0
    yaw_rate: float = 0.0

    @property
    def is_zero(self) -> bool:
        """Return True when every component is exactly 0 (a stop request)."""
        return self.forward == 0.0 and self.lateral == 0.0 and self.yaw_rate == 0.0

    @property
    def is_finite(self) -> bool:
        """Return True when every component is a finite number."""
        return all(math.isfinite(v) for v in (self.forward, self.lateral, self.yaw_rate))

"""
The floor's slope under the robot, from the stance sole's measured tilt.

A sole flat on the floor has the floor's normal: forward kinematics of the measured joints
with the IMU's attitude gives it in the torso's heading frame. Sampled in single support
only (the loaded sole is flat; in double support a sole may be on its edge) and low-pass
filtered over ``time_constant``, it tells how high the floor is where the swing foot will
land: ``height = gradient . offset``, the offset taken from the supporting foot in the
torso's heading frame. Bounded by ``max_slope``.
"""

from __future__ import annotations

import math

from mpc_walking.core.estimation.state_estimator import Contact, StateEstimate
from mpc_walking.core.geometry import tilt_rotation, yaw_rotation
from mpc_walking.core.validation import require_positive
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class GroundSlope:
    """
    Track the floor's gradient.

    :param time_constant: low-pass time constant [s].
    :param max_slope: bound on each gradient component [-].
    """

    def __init__(self, time_constant: float = 0.5, max_slope: float = 0.1) -> None:
        require_positive('time_constant', time_constant)
        require_positive('max_slope', max_slope)
        self.time_constant = time_constant
        self.max_slope = max_slope
        self.gradient = np.zeros(2)

    def update(self, estimate: StateEstimate, dt: float) -> None:
        """
        Take one estimate (used only in single support).

        :param estimate: the state estimate.
        :param dt: time since the previous update [s].
        """
        if estimate.contact is Contact.BOTH:
            return
        normal = estimate.support_normal
        if normal[2] < 0.9:        # tilted by more than 25 deg: a sole on its edge
            return
        measured = np.clip(-normal[:2] / normal[2], -self.max_slope, self.max_slope)
        blend = min(1.0, max(dt, 0.0) / self.time_constant)
        self.gradient = self.gradient + blend * (measured - self.gradient)

    def tilt(self, heading: float) -> FloatArray:
        """
        Return the rotation that tilts a level sole onto the floor, world frame.

        :param heading: the torso's heading the gradient is expressed in [rad].
        :return: 3x3 rotation.
        """
        gx, gy = self.gradient
        # The sole's x axis rises with the floor along x, its y axis along y.
        local = tilt_rotation(math.atan(gy), -math.atan(gx))
        yaw = yaw_rotation(heading)
        return np.asarray(yaw @ local @ yaw.T, dtype=np.float64)

    def height_at(self, offset: FloatArray) -> float:
        """
        Return the floor's height at a horizontal offset from the supporting foot.

        :param offset: ``[x, y]`` in the torso's heading frame [m].
        :return: [m].
        """
        return float(self.gradient @ offset)

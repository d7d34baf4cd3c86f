"""
What of a measured CoM state the plan takes in: its persistent bias removed, its size bounded.

The innovation is the measured minus the predicted CoM state (position and velocity,
world). Two things in it are not the robot leaving the plan, and neither may integrate into
the plan (each cycle's blend would move the plan by a share of it, the legs would follow the
plan, the measurement would still disagree by as much, and the plan would walk away):

- a *bias*: a disagreement that stays, from servos that sag, a compensation's lead read
  back as joint motion (a kinematic robot reports the commands), a torso CoM the model
  puts elsewhere. Its low-pass (time constant ``bias_time``) is taken out. It is kept for
  each support foot in that sole's heading frame: a lead or a sag is in the loaded leg,
  so the bias moves with the foot that supports and mirrors from one foot to the other
  (one estimate for both would average the lateral part away). Before the estimate holds a
  new bias the plan takes in up to ``gain x bias_time / dt`` of it (the blend gain, the
  cycle period): a bias time shorter than ``dt / gain`` takes in less than the bias, and
  takes a real departure (a push's, a step of the servos' sag) out as quickly.
- what the plan cannot absorb in one cycle: the innovation's capture point is bounded to
  ``bound`` (the velocity and position scaled together, so its direction is kept).

A push is the other thing: the caller does not feed the gate while one is detected or
recovered from (the push's own path takes the whole measurement), so a push does not enter
the bias.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.geometry import rotate_planar
from mpc_walking.core.validation import require_non_negative
from mpc_walking.core.walk_types import Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Innovation:
    """
    The part of a measurement that the plan takes in.

    :param position: CoM position innovation, world ``[x, y]`` [m].
    :param velocity: CoM velocity innovation, world ``[vx, vy]`` [m/s].
    :param bounded: True when the bound scaled it down.
    """

    position: FloatArray
    velocity: FloatArray
    bounded: bool


class InnovationGate:
    """
    Remove the persistent bias of the CoM innovation and bound what is left.

    :param bias_time: time constant of the bias estimate (0: no bias removed) [s].
    :param bound: the largest capture-point innovation passed on (0: unbounded) [m].
    :param omega: the LIPM's natural frequency sqrt(g / h) [1/s].
    :raises ConfigError: when a value is negative or not finite, or omega not positive.
    """

    def __init__(self, bias_time: float, bound: float, omega: float) -> None:
        require_non_negative('feedback_bias_time', bias_time)
        require_non_negative('innovation_bound', bound)
        if not (math.isfinite(omega) and omega > 0.0):
            raise ConfigError('omega', omega, 'positive and finite')
        self.bias_time = bias_time
        self.bound = bound
        self.omega = omega
        self.bias: dict[Side, tuple[FloatArray, FloatArray]] = {}
        """Support foot -> the bias estimate of the position [m] and velocity [m/s]
        innovations, in that sole's heading frame."""
        self.bounded = 0
        """Measurements the bound scaled down."""
        self.reset()

    def reset(self) -> None:
        """Forget the bias (the plan started over from the measurement)."""
        self.bias = {side: (np.zeros(2), np.zeros(2)) for side in Side}

    def bias_capture(self, support: Side) -> float:
        """
        Return the size of the bias estimate's capture point on one support foot.

        :param support: the foot.
        :return: [m].
        """
        position, velocity = self.bias[support]
        return float(np.hypot(*(position + velocity / self.omega)))

    def admit(self, position: FloatArray, velocity: FloatArray, dt: float, support: Side,
              yaw: float) -> Innovation:
        """
        Return what the plan takes in of this innovation, and update the bias estimate.

        :param position: measured minus predicted CoM position, world [m].
        :param velocity: measured minus predicted CoM velocity, world [m/s].
        :param dt: time since the last call [s].
        :param support: the foot the measurement is taken from.
        :param yaw: that sole's heading, world [rad].
        :return: the innovation less the bias, bounded (world).
        """
        bias_position, bias_velocity = self.bias[support]
        if self.bias_time > 0.0:
            share = min(1.0, max(dt, 0.0) / self.bias_time)
            bias_position = bias_position + share * (rotate_planar(-yaw, position)
                                                     - bias_position)
            bias_velocity = bias_velocity + share * (rotate_planar(-yaw, velocity)
                                                     - bias_velocity)
            self.bias[support] = (bias_position, bias_velocity)
        fast_position = position - rotate_planar(yaw, bias_position)
        fast_velocity = velocity - rotate_planar(yaw, bias_velocity)
        capture = float(np.hypot(*(fast_position + fast_velocity / self.omega)))
        if self.bound > 0.0 and capture > self.bound:
            self.bounded += 1
            scale = self.bound / capture
            return Innovation(fast_position * scale, fast_velocity * scale, True)
        return Innovation(fast_position, fast_velocity, False)


def innovation_gate(bias_time: float, bound: float, omega: float) -> InnovationGate | None:
    """
    Return the gate these settings describe, or None when they leave the innovation alone.

    :param bias_time: time constant of the bias estimate (0: none) [s].
    :param bound: the largest capture-point innovation passed on (0: unbounded) [m].
    :param omega: the LIPM's natural frequency sqrt(g / h) [1/s].
    :return: the gate, or None when both are 0.
    """
    return (InnovationGate(bias_time, bound, omega) if bias_time > 0.0 or bound > 0.0
            else None)

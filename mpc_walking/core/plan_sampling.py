"""
A walking plan evaluated at any time: CoM, both feet and the torso yaw.

The CoM is evaluated exactly from the piecewise-constant-jerk model between the plan's
samples. The swing foot follows a quintic from lift-off to touchdown (zero velocity and
acceleration at both ends) with a smooth lift of ``step_height``; the support foot stays
put. When a new plan arrives the CoM offset between the plans decays over ``blend_time`` and
the swing foot is re-planned from its current position, velocity and acceleration, so
nothing jumps.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.footsteps import Footstep, Side
from mpc_walking.core.validation import require_non_negative, require_positive
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ComPlan:
    """
    A CoM trajectory sampled every T.

    :param start: time of sample 0 [s].
    :param times: sample times from ``start``, (M,) [s].
    :param position: ``[x, y, z]``, (M, 3) [m].
    :param velocity: (M, 3) [m/s].
    :param acceleration: (M, 3) [m/s^2].
    :param zmp: planned ZMP ``[x, y]``, (M, 2) [m].
    """

    start: float
    times: FloatArray
    position: FloatArray
    velocity: FloatArray
    acceleration: FloatArray
    zmp: FloatArray

    def evaluate(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """
        Return CoM position, velocity and acceleration at time t (held after the end).

        :param t: time [s].
        :return: three ``[x, y, z]`` arrays.
        """
        rel = t - self.start
        last = len(self.times) - 1
        k = int(np.searchsorted(self.times, rel, side='right')) - 1
        k = min(max(k, 0), last - 1)
        period = float(self.times[k + 1] - self.times[k])
        tau = min(max(rel - float(self.times[k]), 0.0), period)
        # One row of plain floats: cheaper than a dozen numpy operations on 3-vectors.
        p, v, a, a_next = (self.position[k].tolist(), self.velocity[k].tolist(),
                           self.acceleration[k].tolist(), self.acceleration[k + 1].tolist())
        position, velocity, acceleration = [], [], []
        for i in range(3):
            jerk = (a_next[i] - a[i]) / period
            position.append(p[i] + tau * (v[i] + tau * (a[i] / 2.0 + tau * jerk / 6.0)))
            velocity.append(v[i] + tau * (a[i] + tau * jerk / 2.0))
            acceleration.append(a[i] + tau * jerk)
        return np.array(position), np.array(velocity), np.array(acceleration)

    @property
    def end(self) -> float:
        """Return the time of the last sample [s]."""
        return self.start + float(self.times[-1])


@dataclass(frozen=True)
class FootstepPlan:
    """
    Both feet now, then after each planned touchdown.

    :param start: time of point 0 [s].
    :param times: point times from ``start``, (M,) [s]; 0 first.
    :param feet: per point, the (left, right) foot poses.
    """

    start: float
    times: FloatArray
    feet: tuple[tuple[Footstep, Footstep], ...]


@dataclass(frozen=True)
class FootTarget:
    """
    A foot pose target in the world frame.

    :param x: [m].
    :param y: [m].
    :param z: sole height above the ground [m].
    :param yaw: [rad].
    """

    x: float
    y: float
    z: float
    yaw: float


@dataclass(frozen=True)
class BodyTargets:
    """
    What the legs must realise at one instant.

    :param com: CoM position, world [m].
    :param com_velocity: CoM velocity, world [m/s].
    :param left: left sole.
    :param right: right sole.
    :param torso_yaw: torso heading [rad].
    :param swing: the foot in the air, or None in double support.
    """

    com: FloatArray
    com_velocity: FloatArray
    left: FootTarget
    right: FootTarget
    torso_yaw: float
    swing: Side | None


@dataclass(frozen=True)
class SamplerConfig:
    """
    Swing and blending settings.

    :param step_duration: duration of one step [s] (the planner's).
    :param double_support_ratio: share of a step with both feet down [-] (the planner's).
    :param step_height: swing foot apex height [m].
    :param blend_time: time over which a new plan's CoM offset decays [s].
    """

    step_duration: float = 0.5
    double_support_ratio: float = 0.2
    step_height: float = 0.03
    blend_time: float = 0.1

    def __post_init__(self) -> None:
        require_positive('step_duration', self.step_duration)
        require_non_negative('step_height', self.step_height)
        require_non_negative('blend_time', self.blend_time)
        require_non_negative('double_support_ratio', self.double_support_ratio)
        if self.double_support_ratio >= 1.0:
            raise ConfigError('double_support_ratio', self.double_support_ratio, '< 1')

    @property
    def swing_duration(self) -> float:
        """Return the time a foot spends in the air per step [s]."""
        return (1.0 - self.double_support_ratio) * self.step_duration


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


class _Quintic:
    """x(t) from (x0, v0, a0) at t0 to (x1, 0, 0) at t1, per component."""

    def __init__(self, t0: float, t1: float, x0: FloatArray, v0: FloatArray, a0: FloatArray,
                 x1: FloatArray) -> None:
        self.t0, self.duration = t0, max(t1 - t0, 1e-9)
        d = self.duration
        h = x1 - x0
        self.c = (x0, v0, a0 / 2.0,
                  (20.0 * h - (12.0 * v0 + 3.0 * a0 * d) * d) / (2.0 * d ** 3),
                  (-30.0 * h + (16.0 * v0 + 3.0 * a0 * d) * d) / (2.0 * d ** 4),
                  (12.0 * h - (6.0 * v0 + a0 * d) * d) / (2.0 * d ** 5))

    def evaluate(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        s = min(max(t - self.t0, 0.0), self.duration)
        c0, c1, c2, c3, c4, c5 = self.c
        x = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
        v = c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))
        a = 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))
        return x, v, a


@dataclass
class _Swing:
    side: Side
    lift_off: float
    touchdown: float
    target: Footstep
    path: _Quintic   # [x, y, yaw]


class PlanSampler:
    """
    Evaluate the latest plan at servo times, blending plan changes.

    :param config: swing and blending settings.
    """

    def __init__(self, config: SamplerConfig) -> None:
        self.config = config
        self.com_plan: ComPlan | None = None
        self.footstep_plan: FootstepPlan | None = None
        self._offset = np.zeros(3)
        self._offset_time = 0.0
        self._swing: _Swing | None = None

    def set_plan(self, com: ComPlan, footsteps: FootstepPlan, now: float) -> None:
        """
        Switch to a new plan at time ``now`` without a jump.

        :param com: the new CoM plan.
        :param footsteps: the new footstep plan.
        :param now: current time [s].
        """
        if self.com_plan is not None:
            old = self._com(now)[0]
            self._offset = old - com.evaluate(now)[0]
            self._offset_time = now
        self.com_plan, self.footstep_plan = com, footsteps
        current = self._swing
        self._swing = None
        upcoming = self._upcoming_swing(now)
        if upcoming is None:
            return
        side, lift_off, touchdown, start, target = upcoming
        goal = np.array([target.x, target.y, target.yaw])
        if (current is not None and current.side is side
                and abs(current.touchdown - touchdown) < 1e-6 and now > current.lift_off):
            x, v, a = current.path.evaluate(now)
            goal[2] = x[2] + _wrap(goal[2] - x[2])
            path = _Quintic(now, touchdown, x, v, a, goal)
        else:
            begin = np.array([start.x, start.y, start.yaw])
            goal[2] = begin[2] + _wrap(goal[2] - begin[2])
            path = _Quintic(lift_off, touchdown, begin, np.zeros(3), np.zeros(3), goal)
        self._swing = _Swing(side, lift_off, touchdown, target, path)

    def _upcoming_swing(self, t: float) -> tuple[Side, float, float, Footstep, Footstep] | None:
        """Return the swing that ends at the first touchdown after t, if any."""
        plan = self.footstep_plan
        if plan is None:
            return None
        rel = t - plan.start
        for i in range(1, len(plan.times)):
            if plan.times[i] <= rel:
                continue
            for k, side in ((0, Side.LEFT), (1, Side.RIGHT)):
                before, after = plan.feet[i - 1][k], plan.feet[i][k]
                if (before.x, before.y, before.yaw) != (after.x, after.y, after.yaw):
                    touchdown = plan.start + float(plan.times[i])
                    return side, touchdown - self.config.swing_duration, touchdown, before, after
            return None
        return None

    def current_touchdown(self) -> float | None:
        """Return when the current swing foot lands, or None in double support [s]."""
        return None if self._swing is None else self._swing.touchdown

    def _com(self, t: float) -> tuple[FloatArray, FloatArray]:
        assert self.com_plan is not None
        p, v, _ = self.com_plan.evaluate(t)
        blend = self.config.blend_time
        weight = max(0.0, 1.0 - (t - self._offset_time) / blend) if blend > 0.0 else 0.0
        return p + weight * self._offset, v - (self._offset / blend if weight > 0.0 else 0.0)

    def _feet_on_ground(self, t: float) -> tuple[Footstep, Footstep]:
        plan = self.footstep_plan
        assert plan is not None
        rel = t - plan.start
        index = int(np.searchsorted(plan.times, rel, side='right')) - 1
        return plan.feet[max(index, 0)]

    def sample(self, t: float) -> BodyTargets | None:
        """
        Return the body targets at time t, or None before any plan.

        :param t: time [s].
        :return: the targets.
        """
        if self.com_plan is None or self.footstep_plan is None:
            return None
        com, com_velocity = self._com(t)
        left, right = self._feet_on_ground(t)
        targets = {Side.LEFT: FootTarget(left.x, left.y, 0.0, left.yaw),
                   Side.RIGHT: FootTarget(right.x, right.y, 0.0, right.yaw)}
        swing = self._swing
        if swing is not None and swing.touchdown <= t:
            self._swing = swing = None
            upcoming = self._upcoming_swing(t)
            if upcoming is not None:
                side, lift_off, touchdown, start, target = upcoming
                begin = np.array([start.x, start.y, start.yaw])
                goal = np.array([target.x, target.y, begin[2] + _wrap(target.yaw - start.yaw)])
                self._swing = swing = _Swing(side, lift_off, touchdown, target, _Quintic(
                    lift_off, touchdown, begin, np.zeros(3), np.zeros(3), goal))
        in_air = None
        if swing is not None and swing.lift_off < t < swing.touchdown:
            x, _, _ = swing.path.evaluate(t)
            phase = (t - swing.lift_off) / (swing.touchdown - swing.lift_off)
            height = self.config.step_height * 64.0 * phase ** 3 * (1.0 - phase) ** 3
            targets[swing.side] = FootTarget(float(x[0]), float(x[1]), height, float(x[2]))
            in_air = swing.side
        l_yaw, r_yaw = targets[Side.LEFT].yaw, targets[Side.RIGHT].yaw
        torso_yaw = l_yaw + _wrap(r_yaw - l_yaw) / 2.0
        return BodyTargets(com, com_velocity, targets[Side.LEFT], targets[Side.RIGHT],
                           torso_yaw, in_air)

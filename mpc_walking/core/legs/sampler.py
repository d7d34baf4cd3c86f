"""
The walk trajectory evaluated at servo times: CoM, both feet and the torso yaw.

The CoM comes exactly from the trajectory. The swing foot follows a jerk-limited trapezoid
from lift-off to touchdown (zero velocity and acceleration at both ends) with a smooth lift
of ``step_height`` (``quick_step_height`` for a quick recovery step); the support foot stays
put. When a new trajectory arrives the CoM offset between the two decays over
``blend_time`` and a swing in the air is re-planned from its current position, velocity and
acceleration, so nothing jumps. The step timing is the trajectory's: the sampler has none
of its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mpc_walking.core.geometry import mean_yaw, wrap_angle
from mpc_walking.core.legs.swing import lift_height, SwingPath
from mpc_walking.core.trajectory import Step, WalkTrajectory
from mpc_walking.core.validation import require_non_negative
from mpc_walking.core.walk_types import Footstep, Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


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

    @classmethod
    def on_ground(cls, foot: Footstep) -> FootTarget:
        """
        Return the target of a foot flat on the ground.

        :param foot: the footstep.
        :return: the target at z = 0.
        """
        return cls(foot.x, foot.y, 0.0, foot.yaw)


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
    :param left_share: share of the weight the left sole carries, in [0, 1] (the planned
        ZMP's place between the soles; 1 or 0 in single support).
    :param swing_phase: share of the swing elapsed, in [0, 1] (0 in double support).
    :param com_acceleration: the plan's CoM acceleration, world [m/s^2].
    :param sole_tilt: the floor's tilt (world rotation) both soles are parallel to, or None
        for a level floor.
    """

    com: FloatArray
    com_velocity: FloatArray
    left: FootTarget
    right: FootTarget
    torso_yaw: float
    swing: Side | None
    left_share: float = 0.5
    swing_phase: float = 0.0
    com_acceleration: FloatArray = field(default_factory=lambda: np.zeros(3))
    sole_tilt: FloatArray | None = None

    def foot(self, side: Side) -> FootTarget:
        """
        Return one sole's target.

        :param side: which foot.
        :return: the target.
        """
        return self.left if side is Side.LEFT else self.right


@dataclass(frozen=True)
class SamplerConfig:
    """
    Swing and blending settings (the step timing comes with each trajectory).

    :param step_height: swing foot apex height [m].
    :param blend_time: time over which a new trajectory's CoM offset decays [s].
    :param quick_step_height: apex height of a swing shorter than ``quick_swing_duration``
        [m]. Such swings are the step timing's recovery steps, taken while a push pitches
        the body: tilted by p, a sole's heel or toe hangs about p times half a foot
        (0.064 m) lower. Logged at a 1.75 N s push backwards standing, with the walking
        apex: the 0.2 s step's heel touched down 0.06 s early, 4.4 cm short, and the robot
        fell back over it.
    :param quick_swing_duration: a swing shorter than this is quick [s] (0: none is).
    """

    step_height: float = 0.02
    blend_time: float = 0.1
    quick_step_height: float = 0.03
    quick_swing_duration: float = 0.35

    def __post_init__(self) -> None:
        for name in ('step_height', 'blend_time', 'quick_step_height',
                     'quick_swing_duration'):
            require_non_negative(name, getattr(self, name))

    def apex(self, swing_duration: float) -> float:
        """
        Return the apex height of a swing that lasts this long.

        :param swing_duration: lift-off to touchdown [s].
        :return: [m].
        """
        if swing_duration < self.quick_swing_duration:
            return self.quick_step_height
        return self.step_height


@dataclass
class _Swing:
    step: Step
    path: SwingPath   # [x, y, yaw]


def _pose(foot: Footstep) -> FloatArray:
    return np.array([foot.x, foot.y, foot.yaw])


def _fresh_swing(step: Step) -> _Swing:
    begin = _pose(step.start)
    goal = np.array([step.target.x, step.target.y,
                     begin[2] + wrap_angle(step.target.yaw - step.start.yaw)])
    return _Swing(step, SwingPath(step.lift_off, step.touchdown, begin, goal))


def _share_of(zmp: FloatArray, left: FloatArray, right: FloatArray) -> float:
    """Return where the ZMP is between the soles: 1 on the left one, 0 on the right one."""
    axis = left - right
    length = float(axis @ axis)
    if length < 1e-12:
        return 0.5
    return float(np.clip((zmp - right) @ axis / length, 0.0, 1.0))


class TrajectorySampler:
    """
    Evaluate the latest walk trajectory at servo times, blending trajectory changes.

    :param config: swing and blending settings.
    """

    def __init__(self, config: SamplerConfig) -> None:
        self.config = config
        self.trajectory: WalkTrajectory | None = None
        self._offset = np.zeros(3)
        self._offset_time = 0.0
        self._swing: _Swing | None = None

    def reset(self) -> None:
        """Forget the trajectory: the next one starts without a blend (a new stance)."""
        self.trajectory = None
        self._offset = np.zeros(3)
        self._swing = None

    def set_trajectory(self, trajectory: WalkTrajectory, now: float) -> None:
        """
        Switch to a new trajectory at time ``now`` without a jump.

        :param trajectory: the new trajectory.
        :param now: current time [s].
        """
        if self.trajectory is not None:
            position, velocity, _ = self.trajectory.com(now)
            self._offset = self._com(now, position, velocity)[0] - trajectory.com(now)[0]
            self._offset_time = now
        self.trajectory = trajectory
        current = self._swing
        step = trajectory.next_step(now)
        self._swing = None if step is None else _fresh_swing(step)
        if (step is not None and current is not None and current.step.side is step.side
                and abs(current.step.touchdown - step.touchdown) < 1e-6
                and now > current.step.lift_off):
            # The same swing, its footstep moved: continue from where the foot is.
            yaw = current.path.goal[2]
            current.path.retarget(now, np.array([step.target.x, step.target.y,
                                                 yaw + wrap_angle(step.target.yaw - yaw)]))
            self._swing = _Swing(step, current.path)

    def current_touchdown(self) -> float | None:
        """Return when the current swing foot lands, or None with no step ahead [s]."""
        return None if self._swing is None else self._swing.step.touchdown

    def _com(self, t: float, position: FloatArray, velocity: FloatArray
             ) -> tuple[FloatArray, FloatArray]:
        """Return the CoM target and its velocity: the plan's, with the blended offset."""
        blend = self.config.blend_time
        weight = max(0.0, 1.0 - (t - self._offset_time) / blend) if blend > 0.0 else 0.0
        if weight == 0.0:
            return position, velocity
        return position + weight * self._offset, velocity - self._offset / blend

    def sample(self, t: float) -> BodyTargets | None:
        """
        Return the body targets at time t, or None before any trajectory.

        :param t: time [s].
        :return: the targets.
        """
        trajectory = self.trajectory
        if trajectory is None:
            return None
        position, velocity, acceleration = trajectory.com(t)
        com, com_velocity = self._com(t, position, velocity)
        left, right = trajectory.feet_on_ground(t)
        targets = {Side.LEFT: FootTarget.on_ground(left), Side.RIGHT: FootTarget.on_ground(right)}
        swing = self._swing
        if swing is not None and swing.step.touchdown <= t:
            step = trajectory.next_step(t)
            self._swing = swing = None if step is None else _fresh_swing(step)
        in_air = None
        phase = 0.0
        if swing is not None and swing.step.in_air(t):
            x, y, yaw = swing.path.evaluate(t)
            duration = swing.step.duration
            phase = (t - swing.step.lift_off) / duration
            targets[swing.step.side] = FootTarget(
                x, y, lift_height(phase, self.config.apex(duration)), yaw)
            in_air = swing.step.side
        torso_yaw = mean_yaw(targets[Side.LEFT].yaw, targets[Side.RIGHT].yaw)
        if in_air is not None:
            left_share = 0.0 if in_air is Side.LEFT else 1.0
        else:
            zmp = position[:2] - trajectory.zmp_lag * acceleration[:2]
            left_share = _share_of(zmp, left.position, right.position)
        return BodyTargets(com, com_velocity, targets[Side.LEFT], targets[Side.RIGHT],
                           torso_yaw, in_air, left_share, phase, acceleration)

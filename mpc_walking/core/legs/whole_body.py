"""
From body targets to leg joint angles: pelvis from CoM, then the two analytic leg IKs.

The pelvis (base) is placed so that the whole-body CoM (Pinocchio, all links) equals the
planned CoM: a few fixed-point iterations ``p_base += com_target - com(q)``, warm-started
from the previous cycle's CoM-to-base offset. The torso is upright, facing ``torso_yaw``.
Joint commands then go through :class:`~mpc_walking.core.legs.joint_limiter.JointLimiter`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import math

from mpc_walking.core.estimation.ground_slope import GroundSlope
from mpc_walking.core.estimation.state_estimator import StateEstimate, StateEstimator
from mpc_walking.core.geometry import tilt_rotation, yaw_rotation
from mpc_walking.core.legs.balance import BalanceFeedback, TorsoAttitude
from mpc_walking.core.legs.sampler import BodyTargets, FootTarget
from mpc_walking.core.robot.leg_chain import IkStatus, ModelError
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.walk_types import Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
COLD_ITERATIONS = 20
"""Pelvis-from-CoM iterations of an IK's first solve (converged to well under 1 um)."""


@dataclass(frozen=True)
class PoseSolution:
    """
    Joint angles realising body targets.

    :param legs: side -> six joint angles, the legs' joint order [rad].
    :param status: side -> IK status.
    :param p_world_base: the base position used [m].
    :param com_error: remaining distance between the model's CoM and the target [m].
    """

    legs: dict[Side, FloatArray]
    status: dict[Side, IkStatus]
    p_world_base: FloatArray
    com_error: float


@dataclass(frozen=True)
class SwingPlacement:
    """
    How a foot in the air is placed, from the stance sole, by the torso's measured tilts.

    :param side: the leg in the air.
    :param over_stance: the torso's tilt over the stance sole (roll-pitch, before the yaw):
        the sole's position goes from the stance sole through it, as the legs put it (a
        stance sole rolling on its edge carries the body with it).
    :param in_world: the torso's tilt in the world (roll-pitch): the sole's orientation
        is levelled through it, so that the foot meets the floor flat whatever the stance
        sole does (levelled from the stance sole, a stance foot tipping 0.24 rad onto its
        toe under a push forward tipped the foot in the air as much: its toe touched down
        0.07 s early, 2.4 cm short).
    """

    side: Side
    over_stance: FloatArray
    in_world: FloatArray


class WholeBodyIk:
    """
    Place the pelvis under the planned CoM and solve both legs.

    :param model: the robot model.
    :param com_iterations: fixed-point iterations per call (>= 1).
    """

    def __init__(self, model: RobotModel, com_iterations: int = 1) -> None:
        self.model = model
        self.com_iterations = max(1, com_iterations)
        self._com_from_base = model.com(model.neutral) - model.neutral[:3]
        self._q = model.neutral.copy()
        self._warm = False
        """After the first solve: its CoM offset is the warm start of the next."""

    def solve(self, targets: BodyTargets, torso_tilt: FloatArray | None = None,
              placed_through: SwingPlacement | None = None) -> PoseSolution:
        """
        Return the leg joint angles for the targets.

        :param targets: CoM, soles and torso yaw in the world frame.
        :param torso_tilt: a roll-pitch rotation of the torso applied before its yaw (the
            balance feedback's), or None for an upright torso.
        :param placed_through: a leg placed from the other sole through the torso's
            measured tilts instead of ``torso_tilt``; None for none. A foot in the air goes
            where the torso's actual tilt takes it: placed through the commanded
            counter-tilt, it is off by the sum of the two (a torso pitched 0.15 rad forward
            put a swing foot 4 cm short, toe down).
        :return: the solution (finite, within the joint limits).
        """
        torso = targets.torso_yaw
        rotation = yaw_rotation(torso)
        # The torso is yaw-only, so each sole's orientation in the base frame is a yaw too.
        left, right = targets.left, targets.right
        soles = {Side.LEFT: (np.array([left.x, left.y, left.z]), yaw_rotation(left.yaw - torso)),
                 Side.RIGHT: (np.array([right.x, right.y, right.z]),
                              yaw_rotation(right.yaw - torso))}
        if targets.sole_tilt is not None:
            # Soles parallel to the floor: its tilt (world) before each sole's yaw.
            in_torso = rotation.T @ targets.sole_tilt @ rotation
            soles = {side: (p, in_torso @ r) for side, (p, r) in soles.items()}
        heading = rotation
        if torso_tilt is not None:
            rotation = rotation @ torso_tilt
            soles = {side: (p, torso_tilt.T @ r) for side, (p, r) in soles.items()}
        through = None
        if placed_through is not None:
            side = placed_through.side
            p_sole, r_base_sole = soles[side]
            if torso_tilt is not None:
                r_base_sole = torso_tilt @ r_base_sole   # back to the upright torso's
            through = (side, heading @ placed_through.over_stance,
                       placed_through.in_world.T @ r_base_sole)
        p_base = targets.com - rotation @ self._com_from_base
        legs: dict[Side, FloatArray] = {}
        status: dict[Side, IkStatus] = {}
        error = math.inf
        inverse = rotation.T
        # The first solve starts from the neutral pose's CoM offset: converged, so that a
        # leg_ik taking over a walk mid-stride does not jump by its first iterations' error.
        iterations = self.com_iterations if self._warm else max(self.com_iterations,
                                                                COLD_ITERATIONS)
        self._warm = True
        for _ in range(iterations):
            for side in Side:
                p_sole, r_base_sole = soles[side]
                p_base_sole = inverse @ (p_sole - p_base)
                if through is not None and through[0] is side:
                    # From the other sole, as the legs put it, through the given tilt.
                    p_other = soles[side.other][0]
                    p_base_sole = (inverse @ (p_other - p_base)
                                   + through[1].T @ (p_sole - p_other))
                    r_base_sole = through[2]
                legs[side], status[side] = self.model.leg_ik(side, p_base_sole, r_base_sole)
            self._q = self.model.configuration(p_base, rotation, legs, self._q)
            com = self.model.com(self._q)
            delta = targets.com - com
            error = math.hypot(*delta.tolist())
            self._com_from_base = inverse @ (com - p_base)
            p_base = p_base + delta
        return PoseSolution(legs, status, p_base - delta, error)


def standing_targets(com_height: float, stance_width: float) -> BodyTargets:
    """
    Return the standing pose's targets: feet side by side, CoM above their midpoint.

    :param com_height: CoM height [m].
    :param stance_width: distance between the sole centres [m].
    :return: the targets, facing +x at the origin.
    """
    half = stance_width / 2.0
    return BodyTargets(np.array([0.0, 0.0, com_height]), np.zeros(3),
                       FootTarget(0.0, half, 0.0, 0.0), FootTarget(0.0, -half, 0.0, 0.0),
                       0.0, None)


class JointSpacePose:
    """
    Body targets to a joint vector in a configured joint order (e.g. a servo bus's).

    Joints the order lists outside the legs hold 0, or their nearest limit.

    :param whole_body: pelvis placement and leg IK.
    :param joint_order: names of the commanded joints.
    :raises ModelError: when the order lacks a leg joint or names an unknown joint.
    """

    def __init__(self, whole_body: WholeBodyIk, joint_order: tuple[str, ...]) -> None:
        self.whole_body = whole_body
        self.joint_order = joint_order
        model = whole_body.model
        legs = {side: spec.joints for side, spec in model.legs.items()}
        missing = sorted(set(legs[Side.LEFT] + legs[Side.RIGHT]) - set(joint_order))
        if missing:
            raise ModelError(f'the joint order lacks the leg joints {missing}')
        self.lower, self.upper, self.velocity = model.joint_limits(joint_order)
        self._columns = {side: [joint_order.index(n) for n in names]
                         for side, names in legs.items()}
        self._rest = np.clip(np.zeros(len(joint_order)), self.lower, self.upper)

    def __call__(self, targets: BodyTargets, torso_tilt: FloatArray | None = None,
                 placed_through: SwingPlacement | None = None) -> FloatArray:
        """
        Return the joint positions realising the targets.

        :param targets: CoM, soles and torso yaw in the world frame.
        :param torso_tilt: the torso's roll-pitch rotation, or None for upright.
        :param placed_through: a leg placed through the measured tilts
            (:meth:`WholeBodyIk.solve`).
        :return: joint positions, configured order [rad].
        """
        solution = self.whole_body.solve(targets, torso_tilt, placed_through)
        q = self._rest.copy()
        for side, columns in self._columns.items():
            q[columns] = solution.legs[side]
        return q


@dataclass(frozen=True)
class PoseCommand:
    """
    A tick's joint targets, split by where they come from.

    :param plan: joint positions realising the planned targets, configured order [rad].
    :param feedback: the balance feedback's offsets to them [rad].
    :param left_share: share of the weight on the left sole, in [0, 1].
    :param com_acceleration: the plan's CoM acceleration, world [m/s^2].
    """

    plan: FloatArray
    feedback: FloatArray
    left_share: float = 0.5
    com_acceleration: FloatArray = field(default_factory=lambda: np.zeros(3))

    @property
    def positions(self) -> FloatArray:
        """Return the joint targets, plan plus feedback [rad]."""
        return np.asarray(self.plan + self.feedback, dtype=np.float64)

    @classmethod
    def joint_space(cls, positions: FloatArray) -> PoseCommand:
        """
        Return a command without feedback on both feet (ramps, blends, holds).

        :param positions: joint targets [rad].
        :return: the command.
        """
        return cls(positions, np.zeros_like(positions), 0.5)


class BalancedPose:
    """
    Body targets and the torso attitude to joint targets, with the balance feedback.

    Two IK solutions per call: the plan's (its joint rates drive the servo compensation)
    and the corrected one; their difference is the feedback. In the corrected one the
    stance leg pushes the torso back with the balance feedback's counter-tilt, and a foot
    in the air is placed from the stance sole through the torso's measured tilt over that
    sole and levelled in the world (``BalanceConfig.swing_ramp``), so that it lands where
    planned, flat.

    :param plan: the IK for the planned targets.
    :param balanced: a second IK (its own warm start) for the corrected targets, or None
        without feedback.
    :param balance: the feedback law, or None.
    :param ground: the floor-slope tracker, or None for a flat floor.
    :param estimator: measures the stance sole's tilt for ``ground``.
    """

    def __init__(self, plan: JointSpacePose, balanced: JointSpacePose | None = None,
                 balance: BalanceFeedback | None = None, ground: GroundSlope | None = None,
                 estimator: StateEstimator | None = None, period: float = 0.005,
                 com_gain: float = 0.0, com_filter_time: float = 0.0,
                 heading_gain: float = 0.0) -> None:
        self.plan = plan
        self.heading_gain = heading_gain
        self._yaw_offset: float | None = None
        self.com_gain = com_gain
        self.com_filter_time = com_filter_time
        self._com_error: FloatArray | None = None
        self._through_weight = dict.fromkeys(Side, 0.0)
        self.balanced = balanced
        self.balance = balance
        self.ground = ground
        self.estimator = estimator
        self.period = period
        self._leg_names = tuple(n for spec in plan.whole_body.model.legs.values()
                                for n in spec.joints)
        self._leg_columns = [plan.joint_order.index(n) for n in self._leg_names]

    def restart(self) -> None:
        """Forget what was tied to the previous plan (heading reference, CoM error)."""
        self._yaw_offset = None
        self._com_error = None
        self._through_weight = dict.fromkeys(Side, 0.0)

    def __call__(self, targets: BodyTargets, attitude: TorsoAttitude | None,
                 measured: FloatArray | None = None) -> PoseCommand:
        """
        Return the joint targets.

        :param targets: the sampled body targets.
        :param attitude: the measured torso attitude, or None (no feedback).
        :param measured: the measured joints, configured order [rad], or None.
        :return: plan and feedback.
        """
        estimate = None
        if self.estimator is not None and attitude is not None and measured is not None:
            joints = dict(zip(self._leg_names, measured[self._leg_columns]))
            estimate = self.estimator.estimate_from_rotation(
                joints, np.zeros(len(self._leg_names)), attitude.tilt,
                attitude.angular_velocity)
        if self.ground is not None:
            if estimate is not None:
                self.ground.update(estimate, self.period)
            targets = self._on_the_floor(targets, self.ground)
        if self.com_gain > 0.0:
            targets = self._track_com(targets, estimate)
        if self.heading_gain > 0.0 and attitude is not None:
            targets = self._hold_heading(targets, attitude)
        planned = self.plan(targets)
        # The CoM's acceleration in the torso's heading frame (the compensation's frame).
        acceleration = yaw_rotation(targets.torso_yaw).T @ targets.com_acceleration
        if self.balance is None or self.balanced is None or attitude is None:
            return PoseCommand(planned, np.zeros_like(planned), targets.left_share,
                               acceleration)
        corrected, torso = self.balance.correct(targets, attitude)
        through = self._swing_placement(targets.swing, torso, attitude, estimate)
        feedback = self.balanced(corrected, torso, through) - planned
        return PoseCommand(planned, feedback, targets.left_share, acceleration)

    def _swing_placement(self, swing: Side | None, torso: FloatArray,
                         attitude: TorsoAttitude, estimate: StateEstimate | None
                         ) -> SwingPlacement | None:
        """Return the leg placed through the torso's measured tilts (ramped), or None."""
        assert self.balance is not None
        ramp = self.balance.config.swing_ramp
        if ramp <= 0.0:
            return None
        step = self.period / ramp
        for side in Side:
            target = 1.0 if side is swing else 0.0
            weight = self._through_weight[side]
            self._through_weight[side] = weight + max(-step, min(step, target - weight))
        side = max(Side, key=lambda s: self._through_weight[s])
        weight = self._through_weight[side]
        if weight <= 0.0 or estimate is None or estimate.support is side:
            return None
        # The torso's tilt over the stance sole's (its normal, measured: a sole rolling on
        # its edge carries the body with it), by angles, against the commanded
        # counter-tilt (R_x R_y, as tilt_rotation builds it).
        normal = estimate.support_normal
        sole_pitch = math.asin(max(-1.0, min(1.0, float(normal[0]))))
        sole_roll = math.atan2(-float(normal[1]), float(normal[2]))
        roll = math.atan2(torso[2, 1], torso[1, 1])
        pitch = math.atan2(torso[0, 2], torso[0, 0])
        return SwingPlacement(
            side,
            over_stance=tilt_rotation(roll + weight * (attitude.roll - sole_roll - roll),
                                      pitch + weight * (attitude.pitch - sole_pitch - pitch)),
            in_world=tilt_rotation(roll + weight * (attitude.roll - roll),
                                   pitch + weight * (attitude.pitch - pitch)))

    def _hold_heading(self, targets: BodyTargets, attitude: TorsoAttitude) -> BodyTargets:
        """Land the swing foot turned back by the heading error the IMU measures."""
        if self._yaw_offset is None:
            # The IMU's heading reference is its own: taken when tracking starts.
            self._yaw_offset = attitude.yaw - targets.torso_yaw
        error = math.remainder(attitude.yaw - self._yaw_offset - targets.torso_yaw, math.tau)
        if targets.swing is None:
            return targets
        phase = targets.swing_phase
        angle = -self.heading_gain * max(-0.2, min(0.2, error)) * phase * phase * (
            3.0 - 2.0 * phase)
        stance, swing = targets.foot(targets.swing.other), targets.foot(targets.swing)
        c, s = math.cos(angle), math.sin(angle)
        dx, dy = swing.x - stance.x, swing.y - stance.y
        turned = FootTarget(stance.x + c * dx - s * dy, stance.y + s * dx + c * dy, swing.z,
                            swing.yaw + angle)
        if targets.swing is Side.LEFT:
            return replace(targets, left=turned)
        return replace(targets, right=turned)

    def _track_com(self, targets: BodyTargets, estimate: StateEstimate | None) -> BodyTargets:
        """Move the CoM target against the measured CoM's error from the plan (and its rate)."""
        if estimate is None:
            self._com_error = None
            return targets
        foot = targets.foot(estimate.support)
        heading = yaw_rotation(foot.yaw)[:2, :2]
        planned = heading.T @ (targets.com[:2] - np.array([foot.x, foot.y]))
        error = estimate.com[:2] - planned
        if self._com_error is not None and self.com_filter_time > 0.0:
            # Low-passed: the loop is for the CoM's drift from the plan, and above its
            # corner a measurement's age (sensor period, delay, servo lag) made it unstable.
            error = self._com_error + min(1.0, self.period / self.com_filter_time) * (
                error - self._com_error)
        self._com_error = error
        correction = self.com_gain * error
        correction = np.clip(correction, -0.03, 0.03)
        com = targets.com.copy()
        com[:2] -= heading @ correction
        return replace(targets, com=com)

    @staticmethod
    def _on_the_floor(targets: BodyTargets, ground: GroundSlope) -> BodyTargets:
        """Raise each sole by the floor's height under it, from the weight-bearing point."""
        share = targets.left_share
        left = np.array([targets.left.x, targets.left.y])
        right = np.array([targets.right.x, targets.right.y])
        reference = share * left + (1.0 - share) * right
        heading = yaw_rotation(targets.torso_yaw)[:2, :2]
        feet = {}
        for side, foot, xy in ((Side.LEFT, targets.left, left),
                               (Side.RIGHT, targets.right, right)):
            height = ground.height_at(heading.T @ (xy - reference))
            feet[side] = FootTarget(foot.x, foot.y, foot.z + height, foot.yaw)
        return replace(targets, left=feet[Side.LEFT], right=feet[Side.RIGHT],
                       sole_tilt=ground.tilt(targets.torso_yaw))

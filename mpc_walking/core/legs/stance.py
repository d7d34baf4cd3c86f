"""
Where the robot stands, and how it gets there from wherever the last plan left it.

leg_ik accepts plans at two kinds of instants. While it tracks one, a new plan must continue
it: the feet on the ground where the tracked plan has them (a plan that does not is from a
second planner or a restarted one, in another world frame). Standing, a plan may only be
entered if it starts from the robot's stance: both feet down, side by side as the standing
pose has them, the CoM above their middle (a mid-stride plan from a planner that kept
walking would make the feet jump). When the plans stop, after the last step has landed, the
robot closes its stance with one step of its own (a :class:`WalkTrajectory` like the
planner's, so it is sampled and balanced alike): the CoM moves over the foot that stays, the
other foot steps beside it, the CoM returns to the middle. No foot slides on the floor.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mpc_walking.core.geometry import rotate_planar, wrap_angle
from mpc_walking.core.legs.sampler import BodyTargets, FootTarget
from mpc_walking.core.trajectory import Step, WalkTrajectory
from mpc_walking.core.walk_types import Footstep, Side
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
GRAVITY = 9.81
POSITION_TOLERANCE = 0.02
"""Feet this close (and CoM this close to its stance place) are the same stance [m]."""
COM_CONTINUITY = 0.25
"""A new plan's CoM this close to the tracked one's continues it [m]. Loose: the state
feedback may move it by centimetres in a cycle after a push (the sampler blends it); it only
keeps the halves of two planners' plans, metres apart, from being taken as one."""
YAW_TOLERANCE = 0.05
"""Feet turned this little are the same stance [rad]."""
SHIFT_TIME = 0.8
"""Time to move the CoM over the foot that stays, and back to the middle [s]."""
SWING_TIME = 0.6
"""Time the closing step's foot is in the air [s]."""
SAMPLE_PERIOD = 0.02
"""Sampling of the closing trajectory (exact at the samples, constant jerk between) [s]."""
TAKEOVER_TOLERANCE = 0.03
"""A plan's feet and CoM this close to the measured ones, relative to the support sole, are
where the robot is: a leg_ik started mid-walk takes that plan over [m]."""
TAKEOVER_YAW_TOLERANCE = 0.1
"""The same for the other foot's yaw relative to the support sole [rad]."""


@dataclass(frozen=True)
class MeasuredLegs:
    """
    The legs' geometry from the measured joints alone, in the torso's (root link's) frame.

    :param soles: side -> (sole position [m], rotation).
    :param com: the whole-body CoM ``[x, y, z]`` [m].
    """

    soles: dict[Side, tuple[FloatArray, FloatArray]]
    com: FloatArray


def _footstep(target: FootTarget, side: Side) -> Footstep:
    return Footstep(target.x, target.y, target.yaw, side)


def _relative(origin: Footstep, other: Footstep) -> FloatArray:
    """Return ``other``'s ``[x, y, yaw]`` in ``origin``'s frame."""
    offset = rotate_planar(-origin.yaw, other.position - origin.position)
    return np.array([offset[0], offset[1], wrap_angle(other.yaw - origin.yaw)])


def _close(a: FloatArray, b: FloatArray) -> bool:
    return bool(np.hypot(*(a[:2] - b[:2])) <= POSITION_TOLERANCE
                and abs(wrap_angle(float(a[2] - b[2]))) <= YAW_TOLERANCE)


def same_feet(a: tuple[Footstep, Footstep], b: tuple[Footstep, Footstep]) -> bool:
    """
    Return True when two (left, right) foot placements agree in the world frame.

    :param a: the first placement.
    :param b: the second.
    :return: both feet within the tolerances.
    """
    return all(_close(np.array([p.x, p.y, p.yaw]), np.array([q.x, q.y, q.yaw]))
               for p, q in zip(a, b))


def continues(tracked: WalkTrajectory, plan: WalkTrajectory, t: float) -> bool:
    """
    Return True when ``plan`` has the feet on the ground and the CoM where ``tracked`` has.

    :param tracked: the trajectory being followed.
    :param plan: the new one.
    :param t: time [s].
    :return: whether it continues the tracked one.
    """
    com_offset = plan.com(t)[0][:2] - tracked.com(t)[0][:2]
    return (same_feet(tracked.feet_on_ground(t), plan.feet_on_ground(t))
            and bool(np.hypot(*com_offset) <= COM_CONTINUITY))


def starts_from_stance(plan: WalkTrajectory, t: float, stance: BodyTargets) -> bool:
    """
    Return True when, at t, the plan stands as ``stance`` does (relative to the feet).

    :param plan: the new trajectory.
    :param t: time [s].
    :param stance: the standing pose's targets.
    :return: both feet down side by side as in ``stance``, the CoM above their middle.
    """
    if plan.swing_at(t) is not None:
        return False
    left, right = plan.feet_on_ground(t)
    stance_left = _footstep(stance.left, Side.LEFT)
    stance_right = _footstep(stance.right, Side.RIGHT)
    if not _close(_relative(left, right), _relative(stance_left, stance_right)):
        return False
    com = plan.com(t)[0][:2]
    middle = (left.position + right.position) / 2.0
    stance_middle = (stance_left.position + stance_right.position) / 2.0
    planned = rotate_planar(-left.yaw, com - middle)
    standing = rotate_planar(-stance_left.yaw, stance.com[:2] - stance_middle)
    return bool(np.hypot(*(planned - standing)) <= POSITION_TOLERANCE)


def matches_measured(targets: BodyTargets, measured: MeasuredLegs) -> bool:
    """
    Return True when the targets put the feet and the CoM where the joints have them.

    Both are compared in the support sole's frame (the left sole's in double support): the
    other sole (its height above the support sole included) and the CoM. The torso's
    attitude and the plan's world frame do not enter: a restarted leg_ik, which knows
    neither, finds whether a plan is the one the robot is in the middle of.

    :param targets: the plan's targets now.
    :param measured: the measured legs.
    :return: every offset within ``TAKEOVER_TOLERANCE`` / ``TAKEOVER_YAW_TOLERANCE``.
    """
    support = Side.LEFT if targets.swing is not Side.LEFT else Side.RIGHT
    planned_support, planned_other = targets.foot(support), targets.foot(support.other)
    origin = np.array([planned_support.x, planned_support.y, planned_support.z])
    planned = [np.array([*rotate_planar(-planned_support.yaw, point[:2] - origin[:2]),
                         point[2] - origin[2]])
               for point in (np.array([planned_other.x, planned_other.y, planned_other.z]),
                             np.asarray(targets.com, dtype=float))]
    p_base_support, R_base_support = measured.soles[support]  # noqa: N806
    p_base_other, R_base_other = measured.soles[support.other]  # noqa: N806
    actual = [R_base_support.T @ (point - p_base_support)
              for point in (p_base_other, measured.com)]
    R_support_other = R_base_support.T @ R_base_other  # noqa: N806
    yaw = math.atan2(R_support_other[1, 0], R_support_other[0, 0])
    return (all(float(np.linalg.norm(a - b)) <= TAKEOVER_TOLERANCE
                for a, b in zip(planned, actual))
            and abs(wrap_angle(yaw - (planned_other.yaw - planned_support.yaw)))
            <= TAKEOVER_YAW_TOLERANCE)


def _quintic(p0: FloatArray, v0: FloatArray, a0: FloatArray, p1: FloatArray,
             duration: float, tau: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Return position, velocity, acceleration at ``tau`` of p0, v0, a0 -> p1 at rest."""
    span = duration
    d = p1 - p0 - v0 * span - a0 * span * span / 2.0
    dv = -v0 - a0 * span
    da = -a0
    c3 = (10.0 * d - 4.0 * dv * span + da * span * span / 2.0) / span ** 3
    c4 = (-15.0 * d + 7.0 * dv * span - da * span * span) / span ** 4
    c5 = (6.0 * d - 3.0 * dv * span + da * span * span / 2.0) / span ** 5
    s = tau[:, None]
    position = p0 + v0 * s + a0 * s ** 2 / 2.0 + c3 * s ** 3 + c4 * s ** 4 + c5 * s ** 5
    velocity = v0 + a0 * s + 3.0 * c3 * s ** 2 + 4.0 * c4 * s ** 3 + 5.0 * c5 * s ** 4
    acceleration = a0 + 6.0 * c3 * s + 12.0 * c4 * s ** 2 + 20.0 * c5 * s ** 3
    return position, velocity, acceleration


def closing_step(start: float, now: BodyTargets, stance: BodyTargets) -> WalkTrajectory:
    """
    Return the trajectory from ``now`` (both feet down) to the stance, one step if needed.

    The foot nearer the CoM stays; the other lands beside it as the stance has them. Feet
    already at the stance need no step: the CoM just moves to their middle.

    :param start: time of ``now`` [s].
    :param now: where the body is (the last targets, both soles on the ground).
    :param stance: the standing pose's targets (feet and CoM relative to each other).
    :return: the trajectory, starting at ``start`` from ``now``'s CoM state.
    """
    left, right = _footstep(now.left, Side.LEFT), _footstep(now.right, Side.RIGHT)
    stance_left = _footstep(stance.left, Side.LEFT)
    stance_right = _footstep(stance.right, Side.RIGHT)
    height = float(stance.com[2])
    com_xy = now.com[:2]
    feet = {Side.LEFT: left, Side.RIGHT: right}
    steps: tuple[Step, ...] = ()
    if _close(_relative(left, right), _relative(stance_left, stance_right)):
        waypoints = [(feet, SHIFT_TIME)]
    else:
        keep = (Side.LEFT if np.hypot(*(com_xy - left.position)) <= np.hypot(
            *(com_xy - right.position)) else Side.RIGHT)
        stay = feet[keep]
        # The other foot where the stance has it relative to this one.
        origin, other = ((stance_left, stance_right) if keep is Side.LEFT
                         else (stance_right, stance_left))
        offset = _relative(origin, other)
        xy = stay.position + rotate_planar(stay.yaw, offset[:2])
        target = Footstep(float(xy[0]), float(xy[1]), wrap_angle(stay.yaw + offset[2]),
                          keep.other)
        lift_off = start + SHIFT_TIME
        steps = (Step(keep.other, lift_off, lift_off + SWING_TIME, feet[keep.other], target),)
        waypoints = [({keep: stay}, SHIFT_TIME + SWING_TIME),
                     ({keep: stay, keep.other: target}, SHIFT_TIME)]
    # CoM waypoints: over the foot that stays (held through the swing), then the middle.
    stance_middle = (stance_left.position + stance_right.position) / 2.0
    standing_offset = rotate_planar(-stance_left.yaw, stance.com[:2] - stance_middle)
    times, positions, velocities, accelerations = [], [], [], []
    p0 = np.array(now.com, dtype=float)
    v0 = np.array(now.com_velocity, dtype=float)
    a0 = np.array(now.com_acceleration, dtype=float)
    t0 = 0.0
    for index, (down, duration) in enumerate(waypoints):
        if len(down) == 1:
            (foot,) = down.values()
            goal_xy = foot.position
            move = SHIFT_TIME
        else:
            a, b = down[Side.LEFT], down[Side.RIGHT]
            goal_xy = (a.position + b.position) / 2.0 + rotate_planar(a.yaw, standing_offset)
            move = duration
        goal = np.array([goal_xy[0], goal_xy[1], height])
        count = max(2, math.ceil(duration / SAMPLE_PERIOD))
        tau = np.linspace(0.0, duration, count + 1)
        if index > 0:
            tau = tau[1:]
        p, v, acc = _quintic(p0, v0, a0, goal, move, np.minimum(tau, move))
        held = tau > move
        v[held], acc[held] = 0.0, 0.0
        times.append(t0 + tau)
        positions.append(p)
        velocities.append(v)
        accelerations.append(acc)
        p0, v0, a0 = p[-1], np.zeros(3), np.zeros(3)
        t0 += duration
    position = np.vstack(positions)
    acceleration = np.vstack(accelerations)
    lag = height / GRAVITY
    return WalkTrajectory(start, np.concatenate(times), position, np.vstack(velocities),
                          acceleration, position[:, :2] - lag * acceleration[:, :2], lag,
                          (left, right), steps)

"""Push recovery in the planner: a push detected frees the footsteps; standing, it steps."""

import math
from types import SimpleNamespace

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.estimation.state_feedback import (
    FeedbackStatus,
    ImuMeasurement,
    JointMeasurement,
    StateFeedback,
)
from mpc_walking.core.geometry import rotate_planar
from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.walk_plan import PlanStatus
from mpc_walking.core.walk_types import Footstep, GaitMode, Side, VelocityCommand
import numpy as np
import pytest

LEFT, RIGHT = Footstep(0.0, 0.05, 0.0, Side.LEFT), Footstep(0.0, -0.05, 0.0, Side.RIGHT)
WALK = VelocityCommand(0.1)


def _walked(cycles):
    """Return a planner that has walked at 0.1 m/s for some MPC cycles."""
    planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
    for _ in range(cycles):
        planner.step(WALK)
    return planner


def test_a_recovery_lasts_its_time_and_frees_the_footsteps():
    planner, twin = _walked(20), _walked(20)
    # The same push (a CoM moving sideways) on both; only one recovers with free footsteps.
    for p in (planner, twin):
        state = p.com_state
        p.correct_com(state[0], 1.0, state[1] + np.array([0.0, -0.05]), 1.0)
    planner.begin_recovery(np.array([0.0, -0.04]))
    assert planner.recovering
    free, pinned = planner.step(WALK), twin.step(WALK)
    # Freed, the next footstep (the right foot) goes further out to catch the CoM.
    assert free.trajectory.steps[0].side is Side.RIGHT
    assert free.trajectory.steps[0].target.y < pinned.trajectory.steps[0].target.y - 0.01
    for _ in range(round(ROBOT_GAIT.recovery_time / ROBOT_GAIT.sample_period)):
        planner.step(WALK)
    assert not planner.recovering


def _pushed_sideways_in_single_support(**planner_options):
    """Return the plan of a planner whose measured CoM moves 0.4 m/s right of its own."""
    planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT, **planner_options)
    for _ in range(22):
        planner.step(WALK)
    state = planner.com_state
    planner.correct_com(state[0], 1.0, state[1] + np.array([0.0, -0.4]), 1.0)
    planner.begin_recovery(np.array([0.0, -0.06]))
    support = planner.state.support
    predicted, measured = state[1, 1], state[1, 1] - 0.4
    return planner.step(WALK), support, predicted, measured


def _widest_step(plan, support):
    lateral = [support.y] + [footstep.y for footstep in plan.footsteps]
    return max(abs(b - a) for a, b in zip(lateral, lateral[1:]))


def test_a_correction_the_qp_cannot_hold_is_reduced_not_met_with_unreachable_steps():
    plan, support, predicted, measured = _pushed_sideways_in_single_support()
    assert plan.status is PlanStatus.CORRECTION_REDUCED
    # Planned from part of the measured velocity, every step within the legs' span.
    assert measured < plan.com_velocity[0][1] < predicted
    assert _widest_step(plan, support) <= ROBOT_GAIT.max_step_width + 1e-6
    # Without it, the softened QP takes the whole measurement with a step the legs lack.
    plan, support, _, measured = _pushed_sideways_in_single_support(correction_shares=())
    assert plan.status is PlanStatus.SOFTENED
    assert plan.com_velocity[0][1] == pytest.approx(measured)
    assert _widest_step(plan, support) > ROBOT_GAIT.max_step_width + 0.05


def test_correction_shares_are_validated():
    with pytest.raises(ConfigError, match='correction_shares'):
        WalkPlanner(ROBOT_GAIT, LEFT, RIGHT, correction_shares=(0.5, 1.5))


def test_a_standing_robot_pushed_beyond_its_ankles_steps_with_the_foot_on_the_push_side():
    for toward, first in ((np.array([0.0, 0.05]), Side.LEFT),
                          (np.array([0.0, -0.05]), Side.RIGHT)):
        planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
        planner.step(VelocityCommand())
        assert planner.state.mode is GaitMode.STANDING
        state = planner.com_state
        # 0.6 m/s sideways: more than the ankles can stop over the feet.
        planner.correct_com(state[0], 1.0, 12.0 * toward, 1.0)
        planner.begin_recovery(toward)
        plan = planner.step(VelocityCommand())
        assert planner.state.mode is GaitMode.WALKING
        step = plan.trajectory.steps[0]
        assert step.side is first
        assert math.copysign(1.0, step.target.y) == math.copysign(1.0, toward[1])
        assert np.all(np.isfinite(plan.trajectory.com_position))


def test_a_small_push_standing_is_held_by_the_ankles():
    planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
    planner.step(VelocityCommand())
    state = planner.com_state
    planner.correct_com(state[0], 1.0, np.array([0.05, 0.0]), 1.0)
    planner.begin_recovery(np.array([0.01, 0.0]))
    planner.step(VelocityCommand())
    assert planner.state.mode is GaitMode.STANDING


class _StandingRobot:
    """A state estimator stand-in: a robot that stands still, its CoM 8 cm behind the start."""

    def __init__(self, planner):
        self.planner = planner

    def estimate(self, positions, velocities, orientation, angular_velocity):
        # Loaded, the foot the plan supports on; the CoM from it, in its frame, where the
        # standing robot's CoM is whatever the plan does (the plan's foot moves, the CoM not).
        support = self.planner.state.support
        other = self.planner.state.planned_foot(support.side.other)
        com = rotate_planar(-support.yaw, np.array([-0.08, 0.0]) - support.position)
        other_sole = rotate_planar(-support.yaw, other.position - support.position)
        return SimpleNamespace(contact=None, support=support.side, com=np.array([*com, 0.22]),
                               com_velocity=np.zeros(3), other_sole=np.array([*other_sole, 0.0]),
                               other_yaw=other.yaw - support.yaw)


def test_an_error_that_outlasts_a_push_is_a_robot_not_following_the_plan():
    planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
    feedback = StateFeedback(_StandingRobot(planner), 0.3, 1.0, 0.3, push_threshold=0.04)
    statuses = []
    for k in range(40):
        now = 0.1 * k
        statuses.append(feedback.correct(planner, now, JointMeasurement(now, {}, {}),
                                         ImuMeasurement(now, np.array([0.0, 0.0, 0.0, 1.0]))))
        planner.step(WALK if feedback.restarts == 0 else VelocityCommand())
    per_recovery = round(ROBOT_GAIT.recovery_time / ROBOT_GAIT.sample_period)
    assert statuses[:4] == [FeedbackStatus.OK] * 4
    # The first recovery's worth of cycles are pushes; the error outlasting it is not.
    assert per_recovery <= feedback.pushes < 2 * per_recovery
    assert FeedbackStatus.NOT_FOLLOWING in statuses
    assert all(s.is_fault for s in statuses if s is FeedbackStatus.NOT_FOLLOWING)
    # Not followed for long, the plan starts over standing about the measured CoM, feet
    # side by side: a stance the legs take.
    assert feedback.restarts >= 1
    assert planner.state.mode is GaitMode.STANDING
    left, right = planner.state.planned_foot(Side.LEFT), planner.state.planned_foot(Side.RIGHT)
    np.testing.assert_allclose((left.position + right.position) / 2.0, [-0.08, 0.0], atol=0.02)
    assert abs(np.hypot(*(left.position - right.position)) - 0.1) < 1e-9


def _pushed_standing(timings, velocity):
    planner = WalkPlanner(ROBOT_GAIT.with_changes(recovery_step_timings=timings), LEFT, RIGHT)
    planner.step(VelocityCommand())
    state = planner.com_state
    planner.correct_com(state[0], 1.0, velocity, 1.0)
    planner.begin_recovery(velocity / 10.0)
    return planner.step(VelocityCommand())


def test_step_timing_takes_a_quicker_step_after_a_hard_push_standing():
    # 0.45 m/s forward: beyond the ankles, the robot must step.
    whole = _pushed_standing(1, np.array([0.45, 0.0]))
    quick = _pushed_standing(3, np.array([0.45, 0.0]))
    for plan in (whole, quick):
        assert plan.mode is GaitMode.WALKING
    whole_step, quick_step = whole.trajectory.steps[0], quick.trajectory.steps[0]
    assert whole_step.touchdown - whole.time == pytest.approx(ROBOT_GAIT.step_duration)
    # Quicker, the step lands sooner, lifting off now (no swing already under way).
    assert quick_step.touchdown - quick.time < whole_step.touchdown - whole.time - 0.05
    assert quick_step.lift_off == pytest.approx(quick.time)
    assert quick_step.start == quick.trajectory.feet[int(quick_step.side == Side.RIGHT)]


def test_with_step_timing_a_sideways_push_still_steps_with_the_foot_on_its_side():
    for velocity, side in ((np.array([0.0, 0.45]), Side.LEFT),
                           (np.array([0.1, -0.45]), Side.RIGHT)):
        plan = _pushed_standing(3, velocity)
        assert plan.mode is GaitMode.WALKING
        step = plan.trajectory.steps[0]
        assert step.side is side
        assert step.touchdown - plan.time < ROBOT_GAIT.step_duration


def test_a_standing_robot_steps_on_the_measured_state_not_on_the_blend():
    # 0.45 m/s forward measured, blended at 0.3: the planner's own state the ankles still
    # hold, the measured one they do not. The step is taken now, from the measured state.
    velocity = np.array([0.45, 0.0])
    blended, measured = (WalkPlanner(ROBOT_GAIT, LEFT, RIGHT) for _ in range(2))
    for planner, given in ((blended, None), (measured, velocity)):
        planner.step(VelocityCommand())
        state = planner.com_state
        planner.correct_com(state[0], 0.3, velocity, 0.3)
        planner.begin_recovery(velocity / 10.0,
                               None if given is None else (state[0], given))
        planner.step(VelocityCommand())
    assert blended.state.mode is GaitMode.STANDING
    assert measured.state.mode is GaitMode.WALKING
    np.testing.assert_allclose(measured.com_state[1], velocity, atol=0.1)


def test_a_sideways_push_steps_on_the_blend_not_at_once_on_the_measured_state():
    # The same measured speed the ankles cannot hold: forward, the robot steps at once;
    # sideways, the foot that must step is the one the push loads, so the blended state
    # (which they still hold) decides, and the robot keeps standing this cycle.
    outcomes = {}
    for name, velocity in (('forward', np.array([0.45, 0.0])),
                           ('sideways', np.array([0.0, 0.45])),
                           ('diagonal', np.array([0.32, -0.32]))):
        planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
        planner.step(VelocityCommand())
        state = planner.com_state
        planner.correct_com(state[0], 0.3, velocity, 0.3)
        planner.begin_recovery(velocity / 10.0, (state[0], velocity))
        planner.step(VelocityCommand())
        outcomes[name] = planner.state.mode
    assert outcomes == {'forward': GaitMode.WALKING, 'sideways': GaitMode.STANDING,
                        'diagonal': GaitMode.STANDING}


def test_a_measured_state_the_ankles_hold_keeps_the_robot_standing():
    planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
    planner.step(VelocityCommand())
    state = planner.com_state
    planner.begin_recovery(np.array([0.01, 0.0]), (state[0], np.array([0.05, 0.0])))
    planner.step(VelocityCommand())
    assert planner.state.mode is GaitMode.STANDING


def test_a_measured_state_given_while_walking_is_not_used_once_standing_later():
    planner = _walked(5)
    state = planner.com_state
    # A push's measured state while walking (far beyond the ankles, if it were standing).
    planner.begin_recovery(np.array([0.05, 0.0]), (state[0], np.array([0.6, 0.0])))
    planner.step(WALK)
    for _ in range(60):
        planner.step(VelocityCommand())
    assert planner.state.mode is GaitMode.STANDING


def test_a_recovery_ends_at_a_touchdown_not_with_a_foot_in_the_air():
    # Pushed two samples into a step: the recovery time (a whole number of steps here)
    # runs out two samples into a later step, whose foot was placed by the recovery QP.
    planner = _walked(22)
    assert planner.state.samples_into_step == 2
    state = planner.com_state
    planner.correct_com(state[0], 1.0, state[1] + np.array([0.0, -0.08]), 1.0)
    planner.begin_recovery(np.array([0.0, -0.04]))
    cycles = round(ROBOT_GAIT.recovery_time / ROBOT_GAIT.sample_period)
    for _ in range(cycles):
        planner.step(WALK)
    assert planner.state.samples_into_step == 2
    # Past the recovery time, mid-step: still recovering (the same footstep weight) until
    # the foot in the air has landed.
    landed = planner.state.steps_taken
    while planner.state.steps_taken == landed:
        assert planner.recovering
        planner.step(WALK)
    assert not planner.recovering

"""Servo compensation, IMU balance feedback and the swing path, without ROS or physics."""

from dataclasses import replace
import math

from mpc_walking.core.estimation.state_estimator import StateEstimator
from mpc_walking.core.geometry import tilt_rotation
from mpc_walking.core.legs.balance import BalanceConfig, BalanceFeedback, TorsoAttitude
from mpc_walking.core.legs.sampler import FootTarget
from mpc_walking.core.legs.servo_compensation import ServoCompensation, ServoModel
from mpc_walking.core.legs.swing import SwingPath, trapezoid_share
from mpc_walking.core.legs.whole_body import (
    BalancedPose,
    JointSpacePose,
    standing_targets,
    WholeBodyIk,
)
from mpc_walking.core.robot.leg_chain import LegSpec
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.walk_types import Side
from mpc_walking.ros.parameters import LEFT_LEG, RIGHT_LEG
from mpc_walking.ros.robot_description import robot_description_path
import numpy as np
import pytest

ORDER = LEFT_LEG + RIGHT_LEG


@pytest.fixture(scope='module')
def model():
    return RobotModel(str(robot_description_path('')), LegSpec(LEFT_LEG, 'l_sole'),
                      LegSpec(RIGHT_LEG, 'r_sole'))


def _bent(model):
    from mpc_walking.core.legs.whole_body import JointSpacePose, WholeBodyIk
    return JointSpacePose(WholeBodyIk(model, 20), ORDER)(standing_targets(0.22, 0.1))


def test_static_torques_hold_the_body_on_the_supporting_leg(model):
    q = model.set_joint_positions(model.neutral, ORDER, _bent(model))
    both = model.static_torques(q, 0.5)
    left = model.static_torques(q, 1.0)
    knee_l, knee_r = (model.velocity_indices((name,))[0] for name in ('l_knee', 'r_knee'))
    # The base is balanced by the soles: no residual on the floating base.
    np.testing.assert_allclose(both[:6], 0.0, atol=1e-9)
    # A bent knee carries the weight: about twice the torque on one leg as on two.
    assert abs(left[knee_l]) == pytest.approx(2.0 * abs(both[knee_l]), rel=0.15)
    assert abs(left[knee_r]) < 0.15 * abs(left[knee_l])   # the hanging leg: its own weight


def test_compensation_leads_a_moving_target_and_holds_a_still_one_against_gravity(model):
    servo = ServoModel(tracking_gain=0.0, torque_filter_time=0.0)
    compensation = ServoCompensation(model, ORDER, servo, 0.005)
    target = _bent(model)
    still = compensation.command(target, target, 0.5)
    q = model.set_joint_positions(model.neutral, ORDER, target)
    sag = model.static_torques(q, 0.5)[model.velocity_indices(ORDER)] / servo.stiffness
    np.testing.assert_allclose(still - target, sag, atol=1e-12)
    moved = target.copy()
    moved[0] += 0.01                    # hip yaw at 2 rad/s
    lead = compensation.command(moved, moved, 0.5)
    assert lead[0] - moved[0] == pytest.approx(
        servo.damping * 2.0 / servo.stiffness + sag[0], rel=1e-6)
    # Bounded by the torque limit, whatever the jump.
    huge = target + 1.0
    command = compensation.command(huge, huge, 0.5)
    assert np.all(np.abs(command - huge) <= servo.torque_limit / servo.stiffness + 1e-12)


def test_tracking_gain_adds_the_measured_error(model):
    servo = ServoModel(damping=0.0, armature=0.0, tracking_gain=0.5, torque_filter_time=0.0)
    compensation = ServoCompensation(model, ORDER, servo, 0.005)
    target = _bent(model)
    compensation.command(target, target, 0.5)
    measured = target - 0.02
    with_error = compensation.command(target, target, 0.5, measured=measured)
    without = ServoCompensation(model, ORDER, servo, 0.005)
    without.command(target, target, 0.5)
    np.testing.assert_allclose(with_error - without.command(target, target, 0.5), 0.5 * 0.02,
                               atol=1e-12)


def test_tracking_damping_adds_torque_on_the_velocity_error(model):
    servo = ServoModel(damping=0.0, armature=0.0, tracking_gain=0.0, torque_filter_time=0.0,
                       tracking_damping=0.8)
    damped = ServoCompensation(model, ORDER, servo, 0.005)
    free = ServoCompensation(model, ORDER, replace(servo, tracking_damping=0.0), 0.005)
    start = _bent(model)
    moving = start + 0.005                       # every target at 1 rad/s
    measured_velocity = np.full(len(ORDER), 0.25)
    for c in (damped, free):
        c.command(start, start, 0.5, measured=start)
    extra = (damped.command(moving, moving, 0.5, measured=start,
                            measured_velocity=measured_velocity)
             - free.command(moving, moving, 0.5, measured=start,
                            measured_velocity=measured_velocity))
    # 0.8 N m s/rad on 0.75 rad/s of velocity error, through the servo's stiffness.
    np.testing.assert_allclose(extra, 0.8 * 0.75 / servo.stiffness, atol=1e-12)
    # Without a measured velocity nothing is added.
    again = ServoCompensation(model, ORDER, servo, 0.005)
    reference = ServoCompensation(model, ORDER, replace(servo, tracking_damping=0.0), 0.005)
    for c in (again, reference):
        c.command(start, start, 0.5)
    np.testing.assert_allclose(again.command(moving, moving, 0.5),
                               reference.command(moving, moving, 0.5), atol=1e-12)


def test_the_tracking_error_is_taken_against_the_target_the_joint_answers(model):
    # A joint that follows its targets exactly, 4 periods late: no error to correct.
    servo = ServoModel(damping=0.0, armature=0.0, tracking_gain=0.5, torque_filter_time=0.0,
                       tracking_lag=0.02)
    aligned = ServoCompensation(model, ORDER, servo, 0.005)
    last = ServoCompensation(model, ORDER, replace(servo, tracking_lag=0.0), 0.005)
    reference = ServoCompensation(model, ORDER, replace(servo, tracking_gain=0.0), 0.005)
    start = _bent(model)
    targets = [start + 0.002 * i for i in range(10)]   # 0.4 rad/s on every joint
    for i, target in enumerate(targets):
        measured = targets[i - 4] if i >= 4 else None
        free = reference.command(target, target, 0.5)
        with_lag = aligned.command(target, target, 0.5, measured=measured)
        at_last = last.command(target, target, 0.5, measured=measured)
    np.testing.assert_allclose(with_lag, free, atol=1e-12)
    # Against the last target the lag reads as an error: 3 periods of motion, led.
    np.testing.assert_allclose(at_last - free, 0.5 * 3 * 0.002, atol=1e-12)


def test_a_filtered_tracking_error_comes_in_at_its_time_constant(model):
    servo = ServoModel(damping=0.0, armature=0.0, tracking_gain=0.5, torque_filter_time=0.0,
                       tracking_filter_time=0.02)
    compensation = ServoCompensation(model, ORDER, servo, 0.005)
    reference = ServoCompensation(model, ORDER, replace(servo, tracking_gain=0.0), 0.005)
    target = _bent(model)
    measured = target - 0.02
    compensation.command(target, target, 0.5)
    reference.command(target, target, 0.5)
    # The first error is taken whole (nothing to filter yet), then it settles: an error
    # that jumps to zero decays by a quarter (5 ms of a 20 ms time constant) per period.
    first = compensation.command(target, target, 0.5, measured=measured)
    np.testing.assert_allclose(first - reference.command(target, target, 0.5), 0.01,
                               atol=1e-12)
    second = compensation.command(target, target, 0.5, measured=target)
    np.testing.assert_allclose(second - reference.command(target, target, 0.5), 0.0075,
                               atol=1e-12)


def test_attitude_from_the_imu_and_the_feedback_signs():
    half = 0.05
    pitched = TorsoAttitude.from_imu(np.array([0.0, math.sin(half), 0.0, math.cos(half)]),
                                     np.zeros(3))
    assert pitched.pitch == pytest.approx(0.1) and abs(pitched.roll) < 1e-12
    assert TorsoAttitude.from_imu(np.array([np.nan, 0, 0, 1.0]), np.zeros(3)) is None
    assert TorsoAttitude.from_imu(np.zeros(4), np.zeros(3)) is None
    feedback = BalanceFeedback(BalanceConfig(rate_time=0.0, com_gain=1.0), com_height=0.22)
    targets = standing_targets(0.22, 0.1)
    corrected, torso = feedback.correct(targets, pitched)
    # Leaning forward: the CoM target goes back, the torso is commanded back.
    assert corrected.com[0] == pytest.approx(-0.22 * 0.1)
    assert torso[0, 2] < 0.0        # rotation about y by a negative angle
    big = TorsoAttitude(0.0, 2.0, 0.0, 0.0, 0.0)
    assert feedback.correct(targets, big)[0].com[0] == pytest.approx(-0.22 * 0.3)


def test_swing_path_is_smooth_reaches_its_goal_and_follows_a_moved_goal():
    assert trapezoid_share(0.0, 0.3) == 0.0 and trapezoid_share(1.0, 0.3) == pytest.approx(1.0)
    phases = np.linspace(0.0, 1.0, 2001)
    shares = np.array([trapezoid_share(p, 0.3) for p in phases])
    speed = np.diff(shares) / np.diff(phases)
    assert speed.max() == pytest.approx(1.0 / 0.7, rel=1e-3)      # below the quintic's 1.875
    assert np.abs(np.diff(speed)).max() < 0.01                    # no velocity jump
    path = SwingPath(0.0, 0.4, np.zeros(3), np.array([0.1, 0.0, 0.0]))
    before = path.evaluate(0.2)
    path.retarget(0.2, np.array([0.12, 0.01, 0.0]))
    np.testing.assert_allclose(path.evaluate(0.2), before, atol=1e-12)
    np.testing.assert_allclose(path.evaluate(0.4), [0.12, 0.01, 0.0], atol=1e-12)


def test_the_swing_foot_lands_where_planned_under_a_pitched_torso(model):
    # The left foot in the air ahead; the torso pitched 0.1 rad forward over a flat right
    # sole (the measured joints say so).
    targets = replace(standing_targets(0.22, 0.1), left=FootTarget(0.04, 0.05, 0.02, 0.0),
                      swing=Side.LEFT, swing_phase=0.5)
    actual = tilt_rotation(0.0, 0.1)
    measured = JointSpacePose(WholeBodyIk(model, 5), ORDER)(targets, actual)
    attitude = TorsoAttitude(0.0, 0.1, 0.0, 0.0, 0.0, actual)
    offset = np.array([0.04, 0.1, 0.02])   # the planned left sole from the right one [m]
    errors = {}
    for ramp in (0.0, 0.05):
        pose = BalancedPose(JointSpacePose(WholeBodyIk(model, 5), ORDER),
                            JointSpacePose(WholeBodyIk(model, 5), ORDER),
                            BalanceFeedback(BalanceConfig(swing_ramp=ramp), 0.22),
                            estimator=StateEstimator(model), period=0.005)
        for _ in range(12):   # the ramp in: 10 periods
            command = pose(targets, attitude, measured)
        soles = model.soles_in_base(ORDER, command.positions)
        errors[ramp] = np.linalg.norm(
            actual @ (soles[Side.LEFT][0] - soles[Side.RIGHT][0]) - offset)
    # Through the commanded counter-tilt, the foot is off by the pitch twice over.
    assert errors[0.0] > 0.005
    assert errors[0.05] < 1e-3


def test_the_swing_foot_is_levelled_in_the_world_over_a_tipped_stance_sole(model):
    # The joints say the torso is upright over the right sole; the IMU says it is pitched
    # 0.1 rad forward: the right sole is tipped onto its toe. The foot in the air stays
    # flat in the world rather than tipping with the stance sole.
    targets = replace(standing_targets(0.22, 0.1), left=FootTarget(0.04, 0.05, 0.02, 0.0),
                      swing=Side.LEFT, swing_phase=0.5)
    actual = tilt_rotation(0.0, 0.1)
    measured = JointSpacePose(WholeBodyIk(model, 5), ORDER)(targets)
    attitude = TorsoAttitude(0.0, 0.1, 0.0, 0.0, 0.0, actual)
    pose = BalancedPose(JointSpacePose(WholeBodyIk(model, 5), ORDER),
                        JointSpacePose(WholeBodyIk(model, 5), ORDER),
                        BalanceFeedback(BalanceConfig(swing_ramp=0.05), 0.22),
                        estimator=StateEstimator(model), period=0.005)
    for _ in range(12):   # the ramp in: 10 periods
        command = pose(targets, attitude, measured)
    soles = model.soles_in_base(ORDER, command.positions)
    np.testing.assert_allclose(actual @ soles[Side.LEFT][1], np.eye(3), atol=2e-3)

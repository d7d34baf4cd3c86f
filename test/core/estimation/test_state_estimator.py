"""The state estimator on known configurations: contacts, CoM from the support sole."""

from dataclasses import replace

from mpc_walking.core.estimation.state_estimator import Contact, StateEstimator
from mpc_walking.core.legs.sampler import FootTarget
from mpc_walking.core.legs.whole_body import JointSpacePose, standing_targets, WholeBodyIk
from mpc_walking.core.robot.leg_chain import LegSpec
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.walk_types import Side
from mpc_walking.ros.parameters import LEFT_LEG, RIGHT_LEG
from mpc_walking.ros.robot_description import robot_description_path
import numpy as np
import pytest

ORDER = LEFT_LEG + RIGHT_LEG
UPRIGHT = np.array([0.0, 0.0, 0.0, 1.0])


@pytest.fixture(scope='module')
def model():
    return RobotModel(str(robot_description_path('')), LegSpec(LEFT_LEG, 'l_sole'),
                      LegSpec(RIGHT_LEG, 'r_sole'))


def _pose(model, targets):
    return dict(zip(ORDER, JointSpacePose(WholeBodyIk(model, 20), ORDER)(targets)))


def test_standing_both_feet_support_and_the_com_is_between_them(model):
    estimate = StateEstimator(model).estimate(_pose(model, standing_targets(0.22, 0.1)), {},
                                              UPRIGHT, np.zeros(3))
    assert estimate.contact is Contact.BOTH
    assert estimate.com[2] == pytest.approx(0.22, abs=1e-6)
    assert abs(estimate.com[1]) == pytest.approx(0.05, abs=1e-6)
    assert np.linalg.norm(estimate.com_velocity) < 1e-12


def test_a_lifted_foot_leaves_the_other_supporting(model):
    targets = standing_targets(0.22, 0.1)
    lifted = replace(targets, right=FootTarget(0.03, -0.05, 0.02, 0.0),
                     com=np.array([0.0, 0.05, 0.22]))
    estimate = StateEstimator(model).estimate(_pose(model, lifted), {}, UPRIGHT, np.zeros(3))
    assert estimate.contact is Contact.LEFT and estimate.support is Side.LEFT
    np.testing.assert_allclose(estimate.com, [0.0, 0.0, 0.22], atol=1e-6)
    np.testing.assert_allclose(estimate.other_sole, [0.03, -0.1, 0.02], atol=1e-6)


def test_the_com_velocity_comes_from_the_joint_rates(model):
    estimator = StateEstimator(model)
    targets = replace(standing_targets(0.22, 0.1), right=FootTarget(0.0, -0.05, 0.02, 0.0),
                      com=np.array([0.0, 0.05, 0.22]))
    moved = replace(targets, com=np.array([0.001, 0.05, 0.22]))
    q0, q1 = _pose(model, targets), _pose(model, moved)
    rates = {n: (q1[n] - q0[n]) / 0.01 for n in ORDER}     # 0.1 m/s forward over 10 ms
    estimate = estimator.estimate(q0, rates, UPRIGHT, np.zeros(3))
    assert estimate.com_velocity[0] == pytest.approx(0.1, rel=0.05)


def test_bad_measurements_give_no_estimate(model):
    estimator = StateEstimator(model)
    joints = _pose(model, standing_targets(0.22, 0.1))
    assert estimator.estimate({**joints, 'l_knee': float('nan')}, {}, UPRIGHT,
                              np.zeros(3)) is None
    assert estimator.estimate(joints, {}, np.zeros(4), np.zeros(3)) is None
    assert estimator.estimate(joints, {'l_knee': float('inf')}, UPRIGHT, np.zeros(3)) is None
    missing = dict(joints)
    missing.pop('r_ank_roll')
    assert estimator.estimate(missing, {}, UPRIGHT, np.zeros(3)) is None


def test_the_floor_slope_from_a_flat_stance_sole_sets_heights_and_tilt():
    from mpc_walking.core.estimation.ground_slope import GroundSlope
    from mpc_walking.core.estimation.state_estimator import StateEstimate
    slope = GroundSlope(time_constant=0.005)   # one update takes the whole measurement
    normal = np.array([-0.035, 0.0, 1.0]) / np.linalg.norm([-0.035, 0.0, 1.0])
    single = StateEstimate(Contact.LEFT, Side.LEFT, np.zeros(3), np.zeros(3), np.zeros(3),
                           0.0, normal)
    both = replace(single, contact=Contact.BOTH, support_normal=np.array([0.0, 0.3, 0.95]))
    for _ in range(10):
        slope.update(single, 0.005)
        slope.update(both, 0.005)            # double support: not used
    np.testing.assert_allclose(slope.gradient, [0.035, 0.0], atol=1e-9)
    assert slope.height_at(np.array([0.1, 0.0])) == pytest.approx(0.0035)
    # A level sole tilted onto the floor: its x axis rises with the floor.
    assert (slope.tilt(0.0) @ [1.0, 0.0, 0.0])[2] == pytest.approx(0.035, abs=1e-3)


def test_in_double_support_the_com_stays_expressed_from_the_sole_that_supported(model):
    # Standing, the soles' heights cross at every sway: the support must not flip with them
    # (the CoM would move by the feet's placement error in one period).
    estimator = StateEstimator(model)
    standing = standing_targets(0.22, 0.1)
    lifted = replace(standing, right=FootTarget(0.0, -0.05, 0.02, 0.0),
                     com=np.array([0.0, 0.05, 0.22]))
    assert estimator.estimate(_pose(model, lifted), {}, UPRIGHT, np.zeros(3)).support is Side.LEFT
    # Back on both soles, the left one 1 mm higher (within the contact band).
    higher = replace(standing, left=replace(standing.left, z=standing.left.z + 0.001))
    estimate = estimator.estimate(_pose(model, higher), {}, UPRIGHT, np.zeros(3))
    assert estimate.contact is Contact.BOTH and estimate.support is Side.LEFT
    # A fresh estimator takes the lower sole.
    fresh = StateEstimator(model).estimate(_pose(model, higher), {}, UPRIGHT, np.zeros(3))
    assert fresh.support is Side.RIGHT

"""Re-planning between two MPC samples: the first interval shortened, the grid kept."""

from types import SimpleNamespace

from mpc_walking.core.estimation.state_feedback import (
    ImuMeasurement,
    JointMeasurement,
    StateFeedback,
)
from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.planning.lipm import LipmAxis, PredictionMatrices
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import Footstep, Side, VelocityCommand
import numpy as np
import pytest

LEFT, RIGHT = Footstep(0.0, 0.05, 0.0, Side.LEFT), Footstep(0.0, -0.05, 0.0, Side.RIGHT)
WALK = VelocityCommand(0.1)
T = ROBOT_GAIT.sample_period


def _walking(cycles=33):
    planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
    for _ in range(cycles):
        planner.step(WALK)
    return planner


def test_a_first_interval_of_one_period_is_the_papers_prediction():
    axis = LipmAxis(T, ROBOT_GAIT.com_height, ROBOT_GAIT.gravity)
    paper, same = PredictionMatrices.build(axis, 30), PredictionMatrices.build(axis, 30, T)
    np.testing.assert_allclose(same.z_u, paper.z_u, atol=1e-15)
    np.testing.assert_allclose(same.p_s, paper.p_s, atol=1e-15)
    shorter = PredictionMatrices.build(axis, 30, 0.04)
    # Sample 1 is 0.04 s after the state, then every T: position under a unit velocity.
    np.testing.assert_allclose(shorter.p_s[:3, 1], [0.04, 0.14, 0.24])


def test_a_re_plan_without_new_information_keeps_the_plan_and_its_timing():
    planner = _walking()
    planner.begin_recovery()
    plan = planner.step(WALK)
    assert planner.rewind(0.04)
    assert planner.between_samples
    again = planner.step(WALK)
    assert again.time == pytest.approx(plan.time + 0.04)
    np.testing.assert_allclose(again.trajectory.sample_times[:3], [0.0, 0.06, 0.16])
    # Where the two plans overlap they agree (the new one may only do as well or better).
    for t in (plan.time + 0.04, plan.time + 0.1, plan.time + 1.0):
        np.testing.assert_allclose(again.trajectory.com(t)[0], plan.trajectory.com(t)[0],
                                   atol=1e-3)
    assert [s.touchdown for s in again.trajectory.steps] == pytest.approx(
        [s.touchdown for s in plan.trajectory.steps])
    # The next plan is on the sample grid again.
    following = planner.step(WALK)
    assert following.time == pytest.approx(plan.time + T)
    np.testing.assert_allclose(np.diff(following.trajectory.sample_times), T)


def test_the_state_between_samples_is_the_last_plans():
    planner = _walking()
    before = planner.com_state
    plan = planner.step(WALK)
    np.testing.assert_allclose(planner.state_at(0.0), before)
    np.testing.assert_allclose(planner.state_at(T), planner.com_state, atol=1e-12)
    middle = planner.state_at(0.05)
    np.testing.assert_allclose(middle[0], plan.trajectory.com(plan.time + 0.05)[0][:2],
                               atol=1e-9)
    assert planner.state_at(T + 0.01) is None


def test_a_rewind_is_refused_before_a_plan_and_at_the_sample():
    planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
    assert not planner.rewind(0.05)
    planner.step(WALK)
    assert not planner.rewind(T)
    assert not planner.between_samples


class _PushedRobot:
    """A state estimator stand-in: the CoM where the plan has it, faster sideways."""

    def __init__(self, planner, offset, extra_velocity):
        self.planner, self.offset, self.extra = planner, offset, extra_velocity

    def estimate(self, positions, velocities, orientation, angular_velocity):
        foot = self.planner.state.planned_foot(Side.LEFT)
        state = self.planner.state_at(self.offset)
        return SimpleNamespace(contact=None, support=Side.LEFT,
                               com=np.array([*(state[0] - foot.position), 0.22]),
                               com_velocity=np.array([state[1][0], state[1][1] + self.extra,
                                                      0.0]))


@pytest.mark.parametrize('extra_velocity', [0.0, 0.2])
def test_a_push_between_samples_re_plans_at_once(extra_velocity):
    planner = _walking()
    planner.step(WALK)
    feedback = StateFeedback(_PushedRobot(planner, 0.04, extra_velocity), 0.3, 1.0, 0.3,
                             push_threshold=0.02)
    measurements = (JointMeasurement(0.0, {}, {}), ImuMeasurement(0.0, np.array([0, 0, 0, 1.0])))
    pushed = feedback.check(planner, 0.0, 0.04, *measurements)
    # 0.2 m/s sideways is a 30 mm capture point error, over the threshold; none is none.
    assert pushed is (extra_velocity > 0.0)
    assert planner.between_samples is pushed
    assert planner.recovering is pushed
    assert feedback.replans == int(pushed)
    if pushed:
        plan = planner.step(WALK)
        assert plan.trajectory.sample_times[1] == pytest.approx(T - 0.04)

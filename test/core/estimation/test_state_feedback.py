"""The state feedback puts the measured CoM in the plan's world at the right foot."""

from types import SimpleNamespace

from mpc_walking.core.estimation.state_feedback import (
    FeedbackStatus,
    ImuMeasurement,
    JointMeasurement,
    StateFeedback,
)
from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.walk_types import Footstep, GaitMode, Side, VelocityCommand
import numpy as np

LEFT, RIGHT = Footstep(0.0, 0.05, 0.0, Side.LEFT), Footstep(0.0, -0.05, 0.0, Side.RIGHT)


class _EarlyTouchdown:
    """Legs measuring the CoM from the foot the plan still swings, landed at its target."""

    def __init__(self, landed, support, com):
        self.landed, self.support, self.com = landed, support, com

    def estimate(self, positions, velocities, orientation, angular_velocity):
        return SimpleNamespace(
            contact=None, support=self.landed.side,
            com=np.array([*(self.com - self.landed.position), 0.22]), com_velocity=np.zeros(3),
            other_sole=np.array([*(self.support.position - self.landed.position), 0.0]),
            other_yaw=0.0)


def test_a_swing_foot_touching_down_early_does_not_move_the_measured_com_by_a_step():
    planner = WalkPlanner(ROBOT_GAIT, LEFT, RIGHT)
    for _ in range(24):
        plan = planner.step(VelocityCommand(0.15))
    assert planner.state.mode is GaitMode.WALKING
    support, target = planner.state.support, plan.footsteps[0]
    # The swing foot's lift-off pose in the plan is a step behind where it lands.
    assert np.hypot(*(planner.state.planned_foot(target.side).position - target.position)) > 0.05
    truth = planner.com_state[0] + np.array([0.01, 0.0])
    feedback = StateFeedback(_EarlyTouchdown(target, support, truth), 1.0, 1.0)
    status = feedback.correct(planner, 0.0, JointMeasurement(0.0, {}, {}),
                              ImuMeasurement(0.0, np.array([0.0, 0.0, 0.0, 1.0])))
    assert status is FeedbackStatus.OK
    np.testing.assert_allclose(planner.com_state[0], truth, atol=1e-9)

"""walk_planner's diagnostics name how a plan that is not the QP's optimum was made."""

from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.planning.planner import WalkPlanner
from mpc_walking.core.planning.walk_plan import PlanStatus
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.ros.diagnostics import planner_problems
from mpc_walking.tools.analysis import standing_feet
import numpy as np


def test_a_plan_with_a_reduced_correction_is_a_warning_that_says_so():
    planner = WalkPlanner(ROBOT_GAIT, *standing_feet(ROBOT_GAIT))
    for _ in range(22):
        planner.step(VelocityCommand(0.1))
    state = planner.com_state
    # Measured 0.4 m/s sideways off the plan: more than any step within the span catches.
    planner.correct_com(state[0], 1.0, state[1] + np.array([0.0, -0.4]), 1.0)
    plan = planner.step(VelocityCommand(0.1))
    assert plan.status is PlanStatus.CORRECTION_REDUCED
    errors, warnings = planner_problems(plan, {'fallback_plans': 1}, 10, 'ok', [])
    assert errors == []
    assert warnings == ['plan correction_reduced (QP solved; 1 not optimal recently)']
    errors, _ = planner_problems(plan, {'fallback_plans': 5}, 10, 'ok', [])
    assert len(errors) == 1 and errors[0].startswith('QP failing: 5 of 10')

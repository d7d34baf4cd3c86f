"""
A robot whose measurements disagree with the plan persistently does not drive it away.

The kinematic robot reports the joints where commanded, so with leg_ik's servo compensation
on it reads the compensation's lead (the sag it pre-empts, the servo lag it leads) back as
joint motion: a measured CoM centimetres off the plan, in the loaded leg, for as long as the
robot walks. Blended into the plan cycle after cycle it made the plans fall back several
times a second (``python -m mpc_walking.tools.soak --compensation``).
"""

from mpc_walking.core.legs.supervisor import PlanDecision
from mpc_walking.harness.node_graph import Graph, twist
import pytest


def _fallbacks(**planner):
    graph = Graph(history=False, compensation=True, **planner)
    try:
        graph.run(2.0)
        graph.run(6.0, twist(0.1))
        graph.run(6.0, twist(0.0, 0.05, 0.3))
        refused = sum(n for d, n in graph.leg_ik.supervisor.decisions.items()
                      if d is not PlanDecision.ACCEPTED)
        assert graph.non_finite == graph.out_of_limits == 0
        return graph.planner.counters.fallback_plans, refused
    finally:
        graph.close()


@pytest.mark.parametrize('gated', [False, True])
def test_the_innovation_gate_keeps_the_plan_from_integrating_a_bias(gated):
    gate = {} if gated else {'feedback_bias_time': 0.0, 'innovation_bound': 0.0}
    fallbacks, refused = _fallbacks(**gate)
    if gated:
        assert fallbacks <= 1 and refused == 0
    else:   # what it guards against: the same walk without it
        assert fallbacks > 10

"""After a plan outage or a leg_ik restart mid-walk, walking resumes; the command walks on."""

from mpc_walking.core.legs.supervisor import PlanDecision, ServoState
from mpc_walking.core.walk_types import GaitMode
from mpc_walking.harness.node_graph import Graph, twist


def _resumed(graph, seconds=6.0):
    graph.run(seconds, twist(0.1))
    supervisor = graph.leg_ik.supervisor
    return (supervisor.state is ServoState.TRACKING
            and graph.planner.planner.state.mode is GaitMode.WALKING)


def test_a_planner_stalled_for_a_second_is_continued_without_a_stop():
    graph = Graph(history=False)
    try:
        graph.run(3.0)
        graph.run(5.0, twist(0.1))
        graph.ros.executor.remove_node(graph.planner)   # no plans for 1 s (timeout 1.5 s)
        graph.run(1.0)
        assert graph.leg_ik.supervisor.state is ServoState.TRACKING   # on the last plan
        graph.ros.executor.add_node(graph.planner)
        graph.run(0.2, twist(0.1))
        decisions = graph.leg_ik.supervisor.decisions
        assert graph.planner.counters.caught_up_samples >= 8
        assert graph.leg_ik.supervisor.plan_decision is PlanDecision.ACCEPTED
        assert sum(decisions.values()) == decisions[PlanDecision.ACCEPTED]   # none refused
        assert _resumed(graph, 2.0) and graph.planner.counters.restands == 0
    finally:
        graph.close()


def test_walking_resumes_after_a_plan_outage_longer_than_the_timeout():
    graph = Graph(history=False)
    try:
        graph.run(3.0)
        graph.run(5.0, twist(0.1))
        assert graph.leg_ik.supervisor.state is ServoState.TRACKING
        graph.ros.executor.remove_node(graph.planner)   # no plans for 2 s (timeout 1.5 s)
        graph.run(2.0)
        assert graph.leg_ik.supervisor.state is not ServoState.TRACKING
        graph.ros.executor.add_node(graph.planner)
        assert _resumed(graph)
        assert graph.planner.counters.restands == 1
        decisions = graph.leg_ik.supervisor.decisions
        # Refused while the legs closed their stance, not at the stance after it: the
        # planner started over from it when it heard of the closing.
        assert 1 <= decisions[PlanDecision.CLOSING_STANCE] <= 25
        assert decisions[PlanDecision.NOT_AT_STANCE] == 0
        assert graph.non_finite == graph.out_of_limits == 0
    finally:
        graph.close()


def test_walking_resumes_after_leg_ik_restarts_mid_walk():
    graph = Graph(history=False)
    try:
        graph.run(3.0)
        graph.run(5.0, twist(0.1))
        graph.start_leg_ik()   # a new leg_ik: it waits for a plan from a stance
        assert _resumed(graph, 8.0)
        assert graph.planner.counters.restands == 1
        assert graph.non_finite == graph.out_of_limits == 0
    finally:
        graph.close()


def test_after_the_clock_jumps_back_every_plan_continues_the_tracked_one():
    graph = Graph(history=False, compensation=True)
    try:
        graph.run(3.0)
        graph.run(4.0, twist(0.1, 0.0, 0.2))
        graph.run(3.0)
        graph.jump_clock(-30.0)   # the planner's timeline credits a whole sample across it
        graph.run(2.0)
        graph.run(6.0, twist(0.1, 0.0, 0.2))
        decisions = graph.leg_ik.supervisor.decisions
        assert decisions[PlanDecision.ACCEPTED] > 150
        assert sum(decisions.values()) == decisions[PlanDecision.ACCEPTED]
    finally:
        graph.close()


def test_a_restarted_planner_takes_over_the_plan_the_legs_are_in():
    graph = Graph(history=False)
    try:
        graph.run(3.0)
        graph.run(5.0, twist(0.1))
        graph.stop_planner(graph.planner)   # killed: leg_ik tracks its last plan meanwhile
        graph.run(0.5, twist(0.1))
        graph.planner = graph.start_planner()
        states = set()
        for _ in range(20):
            graph.run(0.1, twist(0.1))
            states.add(graph.leg_ik.supervisor.state)
        # Its first plan refused as not continuous, it planned on from the one the legs
        # tracked: they never stopped following plans.
        assert graph.planner.counters.takeovers == 1
        assert graph.planner.counters.restands == 0
        assert states == {ServoState.TRACKING}
        assert graph.leg_ik.supervisor.decisions[PlanDecision.NOT_CONTINUOUS] == 1
        assert _resumed(graph, 2.0)
        assert graph.non_finite == graph.out_of_limits == 0
    finally:
        graph.close()


def test_a_planner_restarted_while_the_legs_close_their_stance_is_taken_after_it():
    graph = Graph(history=False)
    try:
        graph.run(3.0)
        graph.run(5.0, twist(0.1))
        graph.stop_planner(graph.planner)
        graph.run(2.5, twist(0.1))   # past plan_timeout (1.5 s) and the step in the air
        assert graph.leg_ik.supervisor.state is ServoState.RETURNING
        graph.planner = graph.start_planner()
        returning = 0.0
        while graph.leg_ik.supervisor.state is ServoState.RETURNING:
            graph.run(0.1, twist(0.1))
            returning += 0.1
            assert returning < 3.0
        graph.run(0.3, twist(0.1))
        # Its plans started over from the stance while refused: the first one after the
        # closing step was taken, none refused at the stance.
        decisions = graph.leg_ik.supervisor.decisions
        assert decisions[PlanDecision.CLOSING_STANCE] >= 1
        assert decisions[PlanDecision.NOT_AT_STANCE] == 0
        assert graph.leg_ik.supervisor.state is ServoState.TRACKING
        assert graph.planner.counters.restands == 1
        assert _resumed(graph, 2.0)
        assert graph.non_finite == graph.out_of_limits == 0
    finally:
        graph.close()

"""
The fault battery: every fault of the robustness issue and of the bad-input bag, one table.

Usage: ``python -m mpc_walking.tools.fault_battery [--signals N]``. Each case runs the nodes
in-process on sim time (walk_planner, leg_ik and the kinematic robot, or the bag replay) and
prints: the case, what must happen, what happened, how many joint commands were NaN or
outside the joint limits (both must be 0) and whether the nodes still run. ``--signals N``
adds the SIGINT / SIGTERM stress (N runs per node, separate processes). Exit code 1 when a
case fails.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
import sys
import tempfile
import threading
import time
from typing import Any, Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import TwistStamped
from mpc_walking.bag.cli import replay, replay_main
from mpc_walking.bag.mcap_bag import BagWriter
from mpc_walking.core.errors import ConfigError
from mpc_walking.core.legs.supervisor import PlanDecision, ServoState
from mpc_walking.core.planning.cycle_budget import CycleBudgetError
from mpc_walking.harness.node_graph import Graph, SERVO_PERIOD, twist
from mpc_walking.harness.plan_checks import diagnostic_values
from mpc_walking.harness.replay import replay_through_planner
from mpc_walking.harness.ros_graph import RosHarness, sim_time_override
from mpc_walking.ros import qos
from mpc_walking.ros.leg_ik_node import LegIkNode
from mpc_walking.ros.parameter_report import report
from mpc_walking.ros.walk_planner_node import WalkPlannerNode
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.utilities import try_shutdown
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import JointTrajectory

BAGS = Path(__file__).resolve().parents[2] / 'bags'


@dataclass
class Outcome:
    """
    What one case showed.

    :param observed: what happened, in words and figures.
    :param passed: whether it is what must happen.
    :param non_finite: joint commands with a NaN or infinite value.
    :param out_of_limits: joint commands outside the joint limits.
    :param alive: the nodes still run at the end.
    """

    observed: str
    passed: bool
    non_finite: int = 0
    out_of_limits: int = 0
    alive: bool = True


def _outcome(graph: Graph, observed: str, passed: bool) -> Outcome:
    """Return a case's outcome with the graph's command counts."""
    alive = graph.alive()
    return Outcome(observed, passed and alive and graph.non_finite == 0
                   and graph.out_of_limits == 0, graph.non_finite, graph.out_of_limits, alive)


def _with_graph(case: Callable[[Graph], Outcome], **planner: Any) -> Callable[[], Outcome]:
    def run() -> Outcome:
        graph = Graph(**planner)
        try:
            return case(graph)
        finally:
            graph.close()
    return run


def _mode(graph: Graph) -> str:
    status = graph.last_status(': MPC')
    return '?' if status is None else diagnostic_values(DiagnosticArray(status=[status]))['mode']


# The cases.
def clock_jump(graph: Graph) -> Outcome:
    """Jump /clock back 100 s while walking, then stop the commands."""
    graph.run(1.5)
    graph.run(4.0, twist(0.2))
    graph.jump_clock(-100.0)
    graph.run(0.3, twist(0.2))
    walking_after_jump = _mode(graph) == 'walking'
    stopped_at = None
    for k in range(40):
        graph.run(0.1)
        status = graph.last_status(': MPC')
        if status is not None and diagnostic_values(DiagnosticArray(status=[status]))[
                'command_stale'] == 'true':
            stopped_at = round(0.1 * (k + 1), 1)
            break
    passed = walking_after_jump and stopped_at is not None and stopped_at <= 0.7
    return _outcome(graph, f'walks on after the jump: {walking_after_jump}; command stale '
                    f'{stopped_at} s after the last one', passed)


def planner_restart(graph: Graph) -> Outcome:
    """Kill walk_planner after walking and start it again (a new world origin)."""
    assert graph.planner is not None and graph.leg_ik is not None
    graph.run(1.5)
    graph.run(5.0, twist(0.2))
    graph.run(2.0)
    graph.stop_planner(graph.planner)
    graph.run(3.0)   # leg_ik: plans stale, closes the stance (already closed), stands
    standing = graph.leg_ik.supervisor.state is ServoState.STANDING
    graph.planner = graph.start_planner()
    index = len(graph.commands)
    graph.run(2.0)
    graph.run(2.0, twist(0.1))
    decision = graph.leg_ik.supervisor.plan_decision
    taken = None if decision is None else decision.value
    transient = float(np.abs(np.array(list(graph.commands)[index:index + 100])
                             - graph.leg_ik.supervisor.standing).max())
    walks = graph.leg_ik.supervisor.state is ServoState.TRACKING
    return _outcome(graph, f'standing before: {standing}; new plans {taken}, walking: {walks}; '
                    'largest joint offset from standing '
                    f'for 0.5 s: {transient:.4f} rad', standing and walks
                    and transient < 0.02)


def two_planners(graph: Graph) -> Outcome:
    """Start a second walk_planner on the same topics, its world elsewhere."""
    assert graph.leg_ik is not None
    graph.run(1.5)
    graph.run(4.0, twist(0.2))
    second = graph.start_planner('walk_planner_2')
    # What leg_ik tracks must stay one planner's plan: its CoM near its feet.
    worst = 0.0
    states = []
    for _ in range(30):
        graph.run(0.1, twist(0.2))
        states.append(graph.leg_ik.supervisor.state.value)
        tracked = graph.leg_ik.supervisor.sampler.trajectory
        if tracked is not None:
            t = graph.leg_ik._time.timeline.from_clock(graph.ros.sim_time)
            left, right = tracked.feet_on_ground(t)
            middle = (left.position + right.position) / 2.0
            worst = max(worst, float(np.hypot(*(tracked.com(t)[0][:2] - middle))))
    ignored = graph.leg_ik.supervisor.decisions[PlanDecision.NOT_CONTINUOUS]
    legs = graph.last_status(': legs')
    mpc = graph.last_status('walk_planner: MPC')
    warned = (legs is not None and legs.level == DiagnosticStatus.WARN
              and mpc is not None and '2 publishers' in mpc.message)
    graph.stop_planner(second)
    return _outcome(graph, f'{ignored} plans ignored in 3 s; tracked CoM at most {worst:.3f} m '
                    f'from the feet\'s middle; states {" -> ".join(dict.fromkeys(states))}'
                    f'; both statuses WARN: {warned}',
                    ignored > 0 and warned and worst < 0.15)


def leg_ik_restart(graph: Graph) -> Outcome:
    """Restart leg_ik while the planner walks: it must not jump into the stride."""
    assert graph.leg_ik is not None and graph.planner is not None
    graph.run(1.5)
    walking_from = len(graph.commands)
    graph.run(3.0, twist(0.15))
    walking_step = graph.largest_step(walking_from)
    graph.start_leg_ik()
    assert graph.leg_ik is not None
    index = len(graph.commands)
    # It ramps and stands, refuses the mid-stride plans; the planner hears it, starts over
    # from a stance, and leg_ik enters that plan: the command walks on.
    graph.run(4.0, twist(0.15))
    refused = graph.leg_ik.supervisor.decisions[PlanDecision.NOT_AT_STANCE]
    step = graph.largest_step(index + 250)   # after the start-up ramp
    tracking = graph.leg_ik.supervisor.state is ServoState.TRACKING
    restands = graph.planner.counters.restands
    return _outcome(graph, f'{refused} mid-stride plans not entered, the planner started over '
                    f'from a stance {restands} time(s), leg_ik tracking again: {tracking}; '
                    f'largest command step {step:.4f} rad (walking before: '
                    f'{walking_step:.4f})', refused > 0 and restands == 1 and tracking
                    and step <= 1.2 * walking_step)


def plans_stop_mid_stride(graph: Graph) -> Outcome:
    """Kill the planner mid-stride: leg_ik lands, closes the stance, stands."""
    assert graph.planner is not None and graph.leg_ik is not None
    graph.run(1.5)
    graph.run(4.23, twist(0.15, 0.05, 0.2))
    graph.stop_planner(graph.planner)
    states = []
    for _ in range(120):   # plan_timeout, the step's end and the closing step: 4.2 s
        graph.run(0.05)
        states.append(graph.leg_ik.supervisor.state.value)
    order = list(dict.fromkeys(states))
    return _outcome(graph, f'states {" -> ".join(order)}',
                    order[-1] == 'standing' and 'returning' in order)


def standing_pose(graph: Graph) -> Outcome:
    """Compare leg_ik's standing pose with tracking the planner's standing plan."""
    assert graph.leg_ik is not None
    graph.run(2.0)
    tracked = graph.commands[-1]
    offset = float(np.abs(tracked - graph.leg_ik.supervisor.standing).max())
    return _outcome(graph, f'tracking the standing plan is {offset:.5f} rad from the '
                    'standing pose', offset < 0.005)


def rejected_commands(graph: Graph) -> Outcome:
    """Send only NaN commands, then commands of 1e9."""
    graph.run(1.5)
    graph.run(1.0, twist(np.nan))
    nan = graph.last_status(': MPC')
    graph.run(1.0, twist(1e9, -1e9, 1e9))
    huge = graph.last_status(': MPC')
    assert nan is not None and huge is not None
    values = diagnostic_values(DiagnosticArray(status=[huge]))
    return _outcome(graph, f'NaN: {_level(nan)} "{nan.message}"; 1e9: {_level(huge)} '
                    f'"{huge.message}", achievable {values["achievable_velocity"]}',
                    nan.level == DiagnosticStatus.WARN
                    and huge.level == DiagnosticStatus.WARN and 'clamped' in huge.message)


def mistyped_cmd_vel(graph: Graph) -> Outcome:
    """Publish TwistStamped on a Twist cmd_vel (from another process)."""
    other = Context()
    rclpy.init(context=other, domain_id=graph.ros.context.get_domain_id())
    try:
        teleop = rclpy.create_node('teleop', context=other)
        teleop.create_publisher(TwistStamped, 'cmd_vel', qos.COMMAND)
        graph.ros.spin_for(0.5)
        graph.run(1.5)
        status = graph.last_status(': MPC')
        teleop.destroy_node()
    finally:
        try_shutdown(context=other)
    assert status is not None
    return _outcome(graph, f'{_level(status)} "{status.message}"',
                    status.level == DiagnosticStatus.WARN and 'TwistStamped' in status.message)


def _level(status: DiagnosticStatus) -> str:
    return {DiagnosticStatus.OK: 'OK', DiagnosticStatus.WARN: 'WARN',
            DiagnosticStatus.ERROR: 'ERROR'}.get(status.level, '?')


def _started(**parameters: Any) -> tuple[Outcome, float | None]:
    """Start walk_planner: refused or not, and the cycle time it measured [s] (if said)."""
    context = Context()
    rclpy.init(context=context)
    try:
        node = WalkPlannerNode(context=context,
                               parameter_overrides=sim_time_override(**parameters))
        cycle = node.startup_cycle_time
        node.destroy_node()
    except ConfigError as error:
        measured = error.cycle_time if isinstance(error, CycleBudgetError) else None
        return Outcome(f'refused: {error}', True), measured
    finally:
        try_shutdown(context=context)
    return Outcome(f'accepted ({cycle * 1e3:.1f} ms a cycle)', False), cycle


def _refused(**parameters: Any) -> Outcome:
    """Start walk_planner: whether it refused."""
    return _started(**parameters)[0]


SAME_TIMING = 4.0
"""The node's start-up timing and this tool's of the same cycle agree within this factor
(two timings on a loaded machine differ: 50.4 ms in the node against a 20 ms median here)."""


def long_horizon() -> Outcome:
    """Start walk_planner with 200 samples: refused exactly when its own timing is too slow."""
    from mpc_walking.core.planning.config import ROBOT_GAIT
    from mpc_walking.core.planning.cycle_budget import CYCLE_BUDGET, median_cycle_time

    config = ROBOT_GAIT.with_changes(horizon_samples=200)
    budget = CYCLE_BUDGET * config.sample_period
    outcome, measured = _started(horizon_samples=200)
    if measured is None:
        return Outcome(f'{outcome.observed} (no cycle time said)', False)
    # Judged by the node's own figure (a faster computer may plan 200 samples in time: then
    # it must be accepted); this tool's timing only checks that the figure is a timing.
    median = median_cycle_time(config, 0.1)
    plausible = median / SAME_TIMING <= measured <= median * SAME_TIMING
    return Outcome(f'{outcome.observed}; {median * 1e3:.1f} ms a cycle timed here',
                   plausible and outcome.passed == (measured > budget))


def misconfiguration() -> Outcome:
    """Give a params file with a typo and one for another node."""
    with tempfile.TemporaryDirectory() as folder:
        wrong = Path(folder) / 'wrong_key.yaml'
        wrong.write_text('walk_planer:\n  ros__parameters:\n    max_forward: 0.1\n')
        ros = RosHarness(WalkPlannerNode, max_foward=0.1)
        try:
            warnings = report(ros.node, ['--ros-args', '--params-file', str(wrong)])
        finally:
            ros.close()
    named = (any('max_foward' in w for w in warnings)
             and any('walk_planer' in w for w in warnings))
    return Outcome(f'{len(warnings)} warnings: ' + ' | '.join(w[:60] + '...' for w in warnings),
                   named)


def clock_not_started() -> Outcome:
    """Start leg_ik on sim time before the first /clock."""
    ros = RosHarness(LegIkNode, startup_wait=0.0)
    try:
        commands = ros.listen('joint_trajectory', JointTrajectory, qos.JOINT_COMMAND)
        ros.spin_for(0.5)
        before = len(commands)
        ros.tick(count=3, period=SERVO_PERIOD, topic='joint_trajectory')
        stamps = {m.header.stamp.sec for m in commands}
    finally:
        ros.close()
    return Outcome(f'{before} commands before /clock; after it stamped at {sorted(stamps)} s',
                   before == 0 and stamps == {1})


def spin_quietly(executor: SingleThreadedExecutor) -> None:
    """Spin until the context shuts down (a listener thread's whole life)."""
    try:
        executor.spin()
    except ExternalShutdownException:
        pass


def replayed_clock(path: Path, domain_id: int,
                   topics: list[str] | None = None) -> tuple[int, list[float]]:
    """
    Replay a bag with ``--clock`` at 1 kHz and return the /clock stamps a listener got.

    :param path: the bag.
    :param domain_id: a private ROS domain.
    :param topics: the topics to play (all when None).
    :return: the messages published, and the stamps [s] in arrival order.
    """
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    stamps: list[float] = []
    try:
        player = rclpy.create_node('bag_replay', context=context)
        listener = rclpy.create_node('listener', context=context)

        def stamp(msg: Clock) -> None:
            stamps.append(msg.clock.sec + msg.clock.nanosec * 1e-9)

        listener.create_subscription(Clock, '/clock', stamp, 1000)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(listener)
        thread = threading.Thread(target=spin_quietly, args=(executor,), daemon=True)
        thread.start()
        published = replay(player, path, topics, 1.0, 1000.0, False)
        time.sleep(0.1)
    finally:
        try_shutdown(context=context)
    return published, stamps


def bag_tools() -> Outcome:
    """Replay with --topics /cmd_vel, and with --clock between sparse messages."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / 'sparse.mcap'
        with BagWriter(path) as writer:
            writer.write('cmd_vel', twist(), 10**9)
            writer.write('cmd_vel', twist(), 10**9 + 300 * 10**6)
        absolute = replay_main([str(path), '--topics', '/cmd_vel', '--fast'])
        _, stamps = replayed_clock(path, domain_id=98)
    # The median gap: wall-clock pacing, robust to a loaded machine's stalls.
    rate = 1.0 / float(np.median(np.diff(stamps))) if len(stamps) > 2 else 0.0
    return Outcome(f'--topics /cmd_vel exit {absolute}; /clock at {rate:.0f} Hz (median) '
                   'between messages', absolute == 0 and rate >= 200.0)


def bad_input_bag() -> Outcome:
    """Replay the bad-input bag through walk_planner and leg_ik."""
    result = replay_through_planner(BAGS / 'bad_input' / 'bad_input.mcap', with_leg_ik=True)
    commands = [np.array(m.points[0].positions) for m in result.outputs['joint_trajectory']]
    non_finite = sum(not np.all(np.isfinite(q)) for q in commands)
    values = diagnostic_values(result.outputs['/diagnostics'][-1])
    return Outcome(f'{len(commands)} joint commands; rejected {values["rejected_commands"]}, '
                   f'clamped {values["clamped_commands"]}, stale measurements '
                   f'{values["stale_measurements"]}', non_finite == 0 and len(commands) > 0,
                   non_finite, 0, True)


def signals(count: int) -> Callable[[], Outcome]:
    """Return the case: SIGINT and SIGTERM at random points, ``count`` runs per node."""
    def run() -> Outcome:
        from mpc_walking.tools.signal_stress import NODES, stress

        runs = stress(list(NODES), count, seed=2)
        clean = sum(r.clean for r in runs)
        return Outcome(f'{clean} of {len(runs)} exits clean (code 0, no traceback)',
                       clean == len(runs), alive=True)
    return run


CASES: tuple[tuple[str, str, Callable[[], Outcome]], ...] = (
    ('clock jumps back 100 s while walking', 'command times out 0.5 s after the last',
     _with_graph(clock_jump)),
    ('walk_planner restarted (new origin)', 'stand, then enter its plans without a transient',
     _with_graph(planner_restart)),
    ('two walk_planners on the same topics', 'follow one, ignore the other; WARN',
     _with_graph(two_planners)),
    ('leg_ik restarted mid-walk', 'no jump into the stride; the planner starts over from a '
     'stance, leg_ik enters it, walking goes on',
     _with_graph(leg_ik_restart)),
    ('plans stop mid-stride', 'land the step, close the stance, stand',
     _with_graph(plans_stop_mid_stride)),
    ('standing pose', "the planner's standing pose (< 0.005 rad)",
     _with_graph(standing_pose)),
    ('cmd_vel all NaN, then 1e9', 'rejected / clamped, diagnostics WARN',
     _with_graph(rejected_commands, state_feedback=False)),
    ('TwistStamped on a Twist cmd_vel', 'reported, diagnostics WARN',
     _with_graph(mistyped_cmd_vel, state_feedback=False)),
    ('horizon_samples 200', 'refused at start-up when too slow here',
     long_horizon),
    ('empty world_frame', 'refused at start-up', lambda: _refused(world_frame='')),
    ('typo in a params file, wrong node key', 'each named in a warning', misconfiguration),
    ('leg_ik on sim time before /clock', 'nothing commanded, then sim stamps',
     clock_not_started),
    ('bag_replay --topics /cmd_vel, --clock', 'accepted; /clock >= 200 Hz', bag_tools),
    ('bad-input bag (NaN, gaps, bad joint states)', 'rejected, counted, finite commands',
     bad_input_bag),
)


Row = tuple[str, str, Outcome]


def run_battery(signal_runs: int = 0, only: list[str] | None = None) -> list[Row]:
    """
    Run the cases.

    :param signal_runs: runs per node of the signal stress, 0 to skip it.
    :param only: run only the cases whose name contains one of these.
    :return: (case, expected, outcome) rows.
    """
    cases = list(CASES)
    if signal_runs:
        cases.append(('SIGINT / SIGTERM at random points', 'exit 0, no traceback',
                      signals(signal_runs)))
    if only:
        cases = [c for c in cases if any(word in c[0] for word in only)]
    rows = []
    for name, expected, case in cases:
        try:
            outcome = case()
        except Exception as error:  # a case that crashes is a failed case, not a lost table
            outcome = Outcome(f'{type(error).__name__}: {error}', False, alive=False)
        rows.append((name, expected, outcome))
    return rows


def main(argv: list[str] | None = None) -> int:
    """
    Print the table.

    :param argv: arguments (default: sys.argv).
    :return: 0 when every case passed.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--signals', type=int, default=0, help='signal runs per node')
    parser.add_argument('--only', nargs='*', default=None)
    args = parser.parse_args(argv)
    rows = run_battery(args.signals, args.only)
    print(f'{"case":44s} {"ok":4s} {"NaN":>4s} {"lim":>4s} {"alive":5s} expected / observed')
    for name, expected, outcome in rows:
        print(f'{name:44s} {"yes" if outcome.passed else "NO":4s} {outcome.non_finite:4d} '
              f'{outcome.out_of_limits:4d} {str(outcome.alive):5s} {expected}')
        print(f'{"":44s} {"":4s} {"":4s} {"":4s} {"":5s} -> {outcome.observed}')
    return 0 if all(outcome.passed for _, _, outcome in rows) else 1


if __name__ == '__main__':
    sys.exit(main())

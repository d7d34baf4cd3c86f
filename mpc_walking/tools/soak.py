"""
The soak: the nodes for a long sim-time run under changing commands, watched over time.

Usage: ``python -m mpc_walking.tools.soak [--duration 3600] [--report 60] [--seed N]
[--compensation] [--param NODE:NAME:=VALUE ...] [--physics]``. walk_planner,
leg_ik and the kinematic robot (``mpc_walking.harness.node_graph``) walk on sim time under
random commands within the limits (4-8 s each, stops among them), with a clock jump back
and a planner restart along the way. Every ``--report`` seconds of sim time it prints the
process's resident memory, the planner's cycle time (median, p99, max) and deadline misses
in that window, leg_ik's state and the plans it refused so far (not continuing the tracked
one, not starting from the stance), the planner's fallback plans since it (re)started, its
mode, and the joint commands that were NaN or outside the limits. leg_ik runs without its
servo compensation unless ``--compensation`` (the kinematic robot's joints are where
commanded: it reads the compensation back as joint motion).
``--physics`` runs the physics soak instead (:mod:`mpc_walking.sim.physics_soak`:
mujoco_sim and the node processes, restarts, a plan outage, pushes).
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from typing import Any

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.legs.supervisor import PlanDecision, ServoState
from mpc_walking.harness.node_graph import Graph, twist
from mpc_walking.ros.parameters import ParameterValue, parse_override
import numpy as np


def resident_memory() -> float:
    """Return this process's resident set size [MiB] (Linux)."""
    with open('/proc/self/status') as status:
        for line in status:
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    return float('nan')


def soak(duration: float, report: float, seed: int = 0, compensation: bool = False,
         planner_parameters: dict[str, ParameterValue] | None = None,
         leg_ik_parameters: dict[str, ParameterValue] | None = None) -> bool:
    """
    Run the soak and print a row per report window.

    :param duration: sim time [s].
    :param report: sim time between rows [s].
    :param seed: random seed of the commands.
    :param compensation: leg_ik's servo compensation on (as shipped).
    :param planner_parameters: walk_planner parameter overrides.
    :param leg_ik_parameters: leg_ik parameter overrides.
    :return: True when no joint command was NaN or outside the limits and the nodes ran on.
    """
    rng = random.Random(seed)
    overrides: dict[str, Any] = dict(planner_parameters or {})
    graph = Graph(history=False, compensation=compensation, leg_ik=leg_ik_parameters,
                  **overrides)
    try:
        graph.run(2.0)
        print(f'{"sim [s]":>8s} {"wall [s]":>8s} {"RSS [MiB]":>9s} {"cycle p50":>9s} '
              f'{"p99":>7s} {"max":>7s} {"misses":>6s} {"leg_ik":>14s} {"refused":>7s} '
              f'{"fallback":>8s} {"planner":>9s} {"NaN":>4s} {"lim":>4s}')
        print(f'{"":>8s} {"":>8s} {"":>9s} {"[ms]":>9s} {"[ms]":>7s} {"[ms]":>7s}')
        wall_start = time.monotonic()
        elapsed, next_report, seen, misses = 0.0, report, 0, 0
        watched = graph.planner
        events = {round(duration * 0.4): 'jump', round(duration * 0.7): 'restart'}
        while elapsed < duration:
            kind = rng.choice(('forward', 'lateral', 'turn', 'mixed', 'stop'))
            command = twist(rng.uniform(-0.15, 0.2) if kind in ('forward', 'mixed') else 0.0,
                            rng.uniform(-0.1, 0.1) if kind in ('lateral', 'mixed') else 0.0,
                            rng.uniform(-0.4, 0.4) if kind in ('turn', 'mixed') else 0.0)
            segment = min(rng.uniform(4.0, 8.0), duration - elapsed)
            graph.run(segment, command)
            elapsed += segment
            for at, event in list(events.items()):
                if elapsed >= at:
                    del events[at]
                    if event == 'jump':
                        graph.jump_clock(-30.0)
                    elif graph.planner is not None:
                        graph.stop_planner(graph.planner)
                        graph.run(3.0)
                        graph.planner = graph.start_planner()
            if elapsed >= next_report or elapsed >= duration:
                next_report += report
                planner = graph.planner
                if planner is None:
                    continue
                if planner is not watched:   # restarted: its counters start again
                    watched, seen, misses = planner, 0, 0
                counters = planner.counters
                cycles = np.array(list(counters.cycle_history)[seen:]) * 1e3
                seen = len(counters.cycle_history)
                window_misses = counters.deadline_misses - misses
                misses = counters.deadline_misses
                state = graph.leg_ik.supervisor.state.value if graph.leg_ik else '-'
                decisions = graph.leg_ik.supervisor.decisions if graph.leg_ik else {}
                refused = sum(n for d, n in decisions.items() if d is not PlanDecision.ACCEPTED)
                stats = (f'{np.median(cycles):9.2f} {np.percentile(cycles, 99):7.2f} '
                         f'{cycles.max():7.2f}' if len(cycles) else f'{"-":>9s} {"-":>7s} '
                         f'{"-":>7s}')
                print(f'{elapsed:8.0f} {time.monotonic() - wall_start:8.0f} '
                      f'{resident_memory():9.1f} {stats} {window_misses:6d} {state:>14s} '
                      f'{refused:7d} {counters.fallback_plans:8d} '
                      f'{planner.planner.state.mode.value:>9s} '
                      f'{graph.non_finite:4d} {graph.out_of_limits:4d}', flush=True)
        alive = graph.alive()
        ran = graph.leg_ik is not None and graph.leg_ik.supervisor.state is not ServoState.HOLDING
        return alive and ran and graph.non_finite == 0 and graph.out_of_limits == 0
    finally:
        graph.close()


def main(argv: list[str] | None = None) -> int:
    """
    Run the soak.

    :param argv: arguments (default: sys.argv).
    :return: 0 when it ended clean.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--duration', type=float, default=3600.0, help='sim time [s]')
    parser.add_argument('--report', type=float, default=60.0, help='sim time per row [s]')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--compensation', action='store_true',
                        help="leg_ik's servo compensation on, as shipped (off: the kinematic "
                        'robot reads its lead back as joint positions)')
    parser.add_argument('--param', action='append', default=[], metavar='NODE:NAME:=VALUE',
                        type=_override, help='a parameter of walk_planner or leg_ik, e.g. '
                        'walk_planner:feedback_velocity_gain:=0.0 (repeatable)')
    parser.add_argument('--physics', action='store_true',
                        help='mujoco_sim and the nodes as processes with their shipped files '
                        '(mpc_walking.sim.physics_soak: restarts, an outage, pushes)')
    args = parser.parse_args(argv)
    if args.physics:
        if args.param or args.compensation:
            parser.error('--physics runs the shipped parameter files: no --param or '
                         '--compensation')
        from mpc_walking.sim import physics_soak  # (the simulator only for this run)
        return physics_soak.main(['--duration', str(args.duration), '--report',
                                  str(args.report), '--seed', str(args.seed)])
    nodes: dict[str, dict[str, ParameterValue]] = {'walk_planner': {}, 'leg_ik': {}}
    for node, name, value in args.param:
        nodes[node][name] = value
    ok = soak(args.duration, args.report, args.seed, args.compensation, nodes['walk_planner'],
              nodes['leg_ik'])
    return 0 if ok else 1


def _override(text: str) -> tuple[str, str, ParameterValue]:
    try:
        return parse_override(text)
    except ConfigError as error:
        raise argparse.ArgumentTypeError(str(error)) from error


if __name__ == '__main__':
    sys.exit(main())

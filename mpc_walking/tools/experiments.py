"""
Reproduce the paper's four gait generation experiments closed loop.

Usage: ``python -m mpc_walking.tools.experiments --out DIR [--iterations N]
[--mean-velocity-window S]``. Writes one top-view figure and one time plot per
experiment and ``DIR/metrics.json``, and prints the metrics as a table.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
from typing import Any

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.planning.config import MpcConfig
from mpc_walking.tools.analysis import PAPER_EXPERIMENTS, simulate, walk_metrics


def _row(metrics: dict[str, Any]) -> str:
    vx, vy = metrics['mean_velocity_mps']
    return (f"{metrics['id']:>3} {metrics['max_zmp_violation_m']:>10.1e} "
            f"{metrics['min_foot_separation_margin_m']:>10.1e} {vx:>7.3f} {vy:>7.3f} "
            f"{metrics['zmp_edge_fraction']:>6.2f} {metrics['mean_zmp_offset_ratio']:>6.3f} "
            f"{metrics['final_yaw_rad']:>7.3f} {metrics['setup_time_ms']['median']:>6.3f} "
            f"{metrics['solve_time_ms']['median']:>6.3f} {metrics['solve_time_ms']['p99']:>6.3f}")


HEADER = (' id   zmp_viol  sep_margin      vx      vy   edge offset     yaw  setup  solve'
          '  s_p99\n    [m]        [m]        [m/s]   [m/s]   [-]    [-]   [rad]   [ms]   [ms]'
          '   [ms]')


def run(out: Path, iterations: int, mean_velocity_window: float) -> list[dict[str, Any]]:
    """
    Run the four experiments and write their figures and metrics.

    :param out: output directory (created).
    :param iterations: MPC cycles per experiment.
    :param mean_velocity_window: velocity averaging window [s] (0: instantaneous).
    :return: the metrics, one dictionary per experiment.
    """
    from mpc_walking.tools.plotting import plot_time_series, plot_walk

    out.mkdir(parents=True, exist_ok=True)
    results = []
    for experiment in PAPER_EXPERIMENTS:
        config = MpcConfig(zmp_weight=experiment.zmp_weight,
                           mean_velocity_window=mean_velocity_window)
        walk = simulate(config, experiment.command, iterations)
        metrics = walk_metrics(walk, experiment.number)
        results.append(metrics)
        cmd = experiment.command
        title = (f'Experiment {experiment.number}: v = ({cmd.forward:g}, {cmd.lateral:g}) m/s, '
                 f'yaw rate {cmd.yaw_rate:.3f} rad/s, gamma = {experiment.zmp_weight:g}')
        plot_walk(walk, title, out / f'experiment_{experiment.number}.png')
        plot_time_series(walk, title, out / f'experiment_{experiment.number}_time.png')
    (out / 'metrics.json').write_text(json.dumps({'experiments': results}, indent=2))
    return results


def main(argv: list[str] | None = None) -> int:
    """
    Command-line entry point.

    :param argv: arguments (default: sys.argv).
    :return: process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', type=Path, required=True, help='output directory')
    parser.add_argument('--iterations', type=int, default=100,
                        help='MPC cycles per experiment (0.1 s each)')
    parser.add_argument('--mean-velocity-window', type=float, default=0.0,
                        help='track the CoM velocity averaged over this window [s]')
    args = parser.parse_args(argv)
    if args.iterations < 1:
        parser.error('--iterations must be >= 1')
    try:
        results = run(args.out, args.iterations, args.mean_velocity_window)
    except ConfigError as error:
        parser.error(str(error))
    print(HEADER)
    for metrics in results:
        print(_row(metrics))
    print(f'figures and metrics.json in {args.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

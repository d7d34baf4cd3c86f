"""
The main job: the walking nodes in the ROS closed loop on the embedded kinematic robot.

Usage: ``python -m mpc_walking.tools.demo --out DIR [--duration S]`` (``make demo``). Runs
about 30 s of scripted omnidirectional commands on simulated time, faster than real time,
and leaves in DIR: ``demo.mcap`` (every topic), ``walk.png`` (footsteps, CoM, ZMP, velocity
against the command) and ``summary.txt``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
import sys
import time

from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.walk_types import Side
from mpc_walking.harness.closed_loop import command_at, DEMO_DURATION, DEMO_SCRIPT, run_closed_loop
import numpy as np


def summarise(run, duration: float) -> tuple[str, dict]:  # type: ignore[no-untyped-def]
    """
    Return the text summary and the arrays plotted.

    :param run: a ClosedLoopRun.
    :param duration: simulated duration [s].
    :return: summary text, data for the plot.
    """
    coms = run.messages['walk/com_trajectory']
    times = np.array([t for t, _ in coms])
    com = np.array([c[0] for _, c in coms])
    velocity = np.array([c[1] for _, c in coms])
    zmp = np.array([c[2] for _, c in coms])
    feet = {}
    for _, (left, right) in run.messages['walk/footsteps']:
        feet[(round(left.x, 4), round(left.y, 4), 'l')] = left
        feet[(round(right.x, 4), round(right.y, 4), 'r')] = right
    last = run.messages['/diagnostics'][-1][1]
    commands = run.messages['joint_trajectory']
    q = np.array([positions for _, positions in commands])
    finite = bool(np.all(np.isfinite(q)))
    text = '\n'.join([
        f'simulated time: {duration:.1f} s; MPC cycles: {last["cycles"]}; '
        f'fallback plans: {last["fallback_plans"]}; deadline misses: {last["deadline_misses"]}',
        f'footsteps placed: {len(feet) - 2}; CoM path length (sway included): '
        f'{float(np.sum(np.linalg.norm(np.diff(com, axis=0), axis=1))):.2f} m; '
        f'final CoM: ({com[-1, 0]:.3f}, {com[-1, 1]:.3f}) m',
        f'joint commands: {len(commands)} ({len(commands) / duration:.0f} Hz), all finite: '
        f'{finite}; final mode: {last["mode"]}; state feedback: {last["state_feedback"]}',
        f'MPC node cycle time p99: {last["cycle_time_p99_ms"]} ms (last 100 cycles)',
    ])
    data = {'t': times, 'com': com, 'velocity': velocity, 'zmp': zmp,
            'feet': list(feet.values())}
    return text, data


def plot(data: dict, path: Path) -> None:
    """
    Draw the walk: top view (footsteps, CoM, ZMP) and velocity against the command.

    :param data: from :func:`summarise`.
    :param path: PNG file.
    """
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import patches
    import matplotlib.pyplot as plt

    fig, (top, speed) = plt.subplots(1, 2, figsize=(13, 5))
    config = ROBOT_GAIT
    length, width = config.foot_length, config.foot_width
    for foot in data['feet']:
        c, s = math.cos(foot.yaw), math.sin(foot.yaw)
        corner = (foot.x - length / 2 * c + width / 2 * s,
                  foot.y - length / 2 * s - width / 2 * c)
        top.add_patch(patches.Rectangle(corner, length, width, angle=math.degrees(foot.yaw),
                                        fill=False, edgecolor='tab:blue' if foot.side is Side.LEFT
                                        else 'tab:red'))
    top.plot(data['com'][:, 0], data['com'][:, 1], 'k-', label='CoM')
    top.plot(data['zmp'][:, 0], data['zmp'][:, 1], 'g-', linewidth=0.6, label='ZMP')
    top.set_aspect('equal')
    top.set_xlabel('x [m]')
    top.set_ylabel('y [m]')
    top.legend()
    top.grid(True, alpha=0.3)
    t = data['t']
    commanded = np.array([[command_at(DEMO_SCRIPT, ti).linear.x,
                           command_at(DEMO_SCRIPT, ti).linear.y] for ti in t])
    speed.plot(t, data['velocity'][:, 0], 'k-', label='CoM vx (world)')
    speed.plot(t, data['velocity'][:, 1], 'b-', label='CoM vy (world)')
    speed.plot(t, commanded[:, 0], 'k--', label='command x (robot frame)')
    speed.plot(t, commanded[:, 1], 'b--', label='command y (robot frame)')
    speed.set_xlabel('t [s]')
    speed.set_ylabel('[m/s]')
    speed.legend(fontsize=8)
    speed.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """
    Command-line entry point.

    :param argv: arguments (default: sys.argv).
    :return: process exit code.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', type=Path, default=Path('out'), help='output directory')
    parser.add_argument('--duration', type=float, default=DEMO_DURATION,
                        help='simulated time [s]')
    parser.add_argument('--servo-period', type=float, default=0.01,
                        help='leg_ik period and clock step [s] (0.005 for 200 Hz)')
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    wall = time.perf_counter()

    def progress(t: float) -> None:
        print(f'\r  simulated {t:5.1f} / {args.duration:.0f} s', end='', flush=True)

    print('walk_planner + leg_ik + kinematic robot, closed loop on simulated time')
    run = run_closed_loop(args.duration, DEMO_SCRIPT, bag=args.out / 'demo.mcap',
                          servo_period=args.servo_period, progress=progress)
    elapsed = time.perf_counter() - wall
    text, data = summarise(run, args.duration)
    text += f'\nwall time: {elapsed:.1f} s ({args.duration / elapsed:.1f}x real time)\n'
    (args.out / 'summary.txt').write_text(text)
    plot(data, args.out / 'walk.png')
    print(f'\n{text}outputs: {args.out}/demo.mcap, walk.png, summary.txt')
    return 0


if __name__ == '__main__':
    sys.exit(main())

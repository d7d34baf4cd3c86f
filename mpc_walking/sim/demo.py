"""
The main job: the shipped nodes walk the simulated robot for 60 s in every direction.

Usage: ``python -m mpc_walking.sim.demo --out DIR [--duration S] [--no-video] [--robot R]``
(``make demo [ROBOT=R]``). Runs mujoco_sim + walk_planner + leg_ik through ROS (one process, sim
time, the shipped parameters) on the omnidirectional schedule: forward, stop, backward,
sideways both ways, turning both ways, diagonal, turning while walking, stop and start.
Leaves ``demo.mcap`` (every topic), ``demo.mp4``, ``top_view.png``, ``com_zmp.png``,
``velocity_tilt.png`` and ``summary.txt`` in DIR, and prints the summary.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

from mpc_walking.core.errors import ConfigError
from mpc_walking.sim.metrics import evaluate
from mpc_walking.sim.plots import plot_run, summary_lines
from mpc_walking.sim.robot_profile import load_robot
from mpc_walking.sim.ros_loop import run_physics_loop, walk_log
from mpc_walking.sim.schedule import OMNIDIRECTIONAL, Schedule


def main(argv: list[str] | None = None) -> int:
    """
    Run the demo.

    :param argv: arguments (default: sys.argv).
    :return: 0 when the robot walked the schedule without falling, 1 otherwise.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', type=Path, required=True, help='output directory')
    parser.add_argument('--duration', type=float, default=OMNIDIRECTIONAL.duration,
                        help='simulated time [s] (the schedule is cut there)')
    parser.add_argument('--no-video', action='store_true', help='skip the MP4')
    parser.add_argument('--robot', default=None,
                        help='a robot params file, or a name in config/robots (default: the '
                             'OP3-like robot as shipped)')
    args = parser.parse_args(argv)
    try:
        robot = load_robot(args.robot)
    except ConfigError as error:
        parser.error(str(error))
    segments = tuple(s for s in OMNIDIRECTIONAL.segments if s.start < args.duration)
    schedule = Schedule(segments, args.duration)
    args.out.mkdir(parents=True, exist_ok=True)
    bag = args.out / 'demo.mcap'
    bag.unlink(missing_ok=True)
    sim = robot.node_parameters('mujoco_sim')
    if not args.no_video:
        sim['video_file'] = str(args.out / 'demo.mp4')
    print(f'mujoco_sim + walk_planner + leg_ik on sim time, {args.duration:g} s of commands, '
          f'robot {robot.name}')
    run = run_physics_loop(
        schedule, bag=bag, sim_parameters=sim,
        planner_parameters=robot.node_parameters('walk_planner'),
        leg_ik_parameters=robot.node_parameters('leg_ik'),
        progress=lambda t: print(f'  t = {t:4.0f} s', end='\r', flush=True) if t % 10 < 1
        else None)
    log = walk_log(run, schedule)
    result = evaluate(log, schedule)
    plot_run(log, result, args.out, f'mpc_walking demo ({robot.name})')
    lines = summary_lines(result) + [f'wall time: {run.wall_time:.0f} s '
                                     f'({args.duration / run.wall_time:.2f} x real time)']
    (args.out / 'summary.txt').write_text('\n'.join(lines) + '\n')
    print('\n'.join(lines))
    print(f'bag, video, plots and summary in {args.out}')
    return 0 if run.fell_at is None else 1


if __name__ == '__main__':
    sys.exit(main())

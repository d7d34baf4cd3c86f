"""
The push trials: the largest impulse the controller recovers from, by direction and phase.

Usage: ``python -m mpc_walking.sim.push_trials [--quick | --free-only | --only CASE... |
--grid | --dense | --picture] [--sim NAME=VALUE,...] [--jobs N] [--out DIR]``. A force on
the torso for 0.1 s, in 8 directions, while standing and while walking at 0.1 m/s forward
(pushed in the middle of single support and in double support); for each, the largest
recovered impulse found by bisection (recovered: no fall for 3 s after the push, and when
standing, the CoM at rest again by then). Then, in the 4 main directions, the same with
re-planning between the samples, with the footsteps held to their nominal places (ankle
and CoM feedback only) and with the stabiliser alone (the MPC on its prediction, no state
feedback), and standing, with whole steps instead of the step timing adaptation. Prints
the tables with the LIPM references of the issue and writes a polar plot. ``--grid`` runs
more variants on a fixed grid of pushes instead, ``--dense`` the package, the fixed
footsteps and the stabiliser alone walking on a finer one.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
import math
from pathlib import Path
import sys

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.legs.balance import BalanceConfig
from mpc_walking.core.planning.config import ROBOT_GAIT
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.sim.config import parse_sim_changes, SimConfig
from mpc_walking.sim.robot_profile import load_robot, RobotProfile
from mpc_walking.sim.schedule import constant
from mpc_walking.sim.walking_loop import (
    ControllerSetup,
    DEFAULT_URDF,
    Push,
    WalkingLoop,
    WalkLog,
)
import numpy as np

PUSH_DURATION = 0.1
SETTLE = 3.0
"""Standing before the command (and before a standing push) [s]."""
WALK_BEFORE_PUSH = 3.0
"""Walking before the push (the gait is periodic by then) [s]."""
AFTER_PUSH = 3.0
"""Time after the push to recover in [s]."""
WALK_SPEED = 0.1
DIRECTIONS = {
    'forward': 0.0, 'forward-left': 45.0, 'left': 90.0, 'backward-left': 135.0,
    'backward': 180.0, 'backward-right': 225.0, 'right': 270.0, 'forward-right': 315.0,
}
"""Push direction -> angle from the robot's forward axis, counter-clockwise [deg]."""
MAIN_DIRECTIONS = ('forward', 'left', 'backward', 'right')
PHASES = ('standing', 'single support', 'double support')
MAX_IMPULSE = 4.0
BISECTIONS = 6
"""Bisection steps from [0, MAX_IMPULSE]: a resolution of 0.0625 N s."""
AT_REST = 0.05
"""A CoM slower than this is standing again [m/s]."""
# LIPM capturability references of the issue (h 0.24 m, 3.15 kg, the real foot).
LIPM_ANKLE = {'forward': 1.3, 'backward': 1.3, 'left': 1.8, 'right': 1.8}
"""Largest impulse the ankles absorb standing, without a step [N s]."""


@dataclass(frozen=True)
class Controller:
    """
    One controller variant.

    :param name: its name in the tables.
    :param setup: its configuration.
    """

    name: str
    setup: ControllerSetup


PUSH_THRESHOLD = 0.02
"""Push detection of the trials (off in the nodes' defaults until it is validated against
measurement noise) [m]."""
REPLAN_PERIOD = 0.02
"""How often a push is looked for between the MPC samples [s]."""
SWING_RAMP = 0.2
"""The swing foot placed from the torso's measured tilt over the stance sole, in every
variant (``BalanceConfig.swing_ramp``, off in the nodes' defaults like the push detection)
[s]."""


def with_push_settings(setup: ControllerSetup) -> ControllerSetup:
    """
    Return a controller with the trials' push detection and swing placement on.

    :param setup: the controller (a robot's, as its nodes would run).
    :return: the same with :data:`PUSH_THRESHOLD` and :data:`SWING_RAMP`.
    """
    legs = replace(setup.legs, balance=replace(setup.legs.balance or BalanceConfig(),
                                               swing_ramp=SWING_RAMP))
    return replace(setup, push_threshold=PUSH_THRESHOLD, legs=legs)


FREE = Controller('footsteps free', with_push_settings(ControllerSetup()))
PUSH_LEGS = FREE.setup.legs
BETWEEN_SAMPLES = Controller('re-planning at 50 Hz', ControllerSetup(
    push_threshold=PUSH_THRESHOLD, replan_period=REPLAN_PERIOD, legs=PUSH_LEGS))
"""The package, a push also looked for (and re-planned for) between the 10 Hz samples."""
FIXED = Controller('footsteps fixed', ControllerSetup(
    mpc=replace(ROBOT_GAIT, footstep_weight=1e8, recovery_footstep_weight=1e8),
    push_threshold=PUSH_THRESHOLD, legs=PUSH_LEGS))
"""The footstep displacement cost so high (recovering too) the footsteps stay at their
nominal places."""
STABILISER = Controller('stabiliser only', ControllerSetup(
    feedback_gain=None, legs=PUSH_LEGS))
"""The MPC on its own prediction (no state feedback): the leg-side feedback alone acts."""
WHOLE_STEPS = Controller('whole steps (no timing)', ControllerSetup(
    mpc=ROBOT_GAIT.with_changes(recovery_step_timings=1), push_threshold=PUSH_THRESHOLD,
    legs=PUSH_LEGS))
"""Without step timing adaptation: a standing robot pushed takes a whole step (it acts on
the steps from standing only)."""
PUSH_GAIN = Controller('push gain 1', ControllerSetup(
    push_threshold=PUSH_THRESHOLD, push_gain=1.0, legs=PUSH_LEGS))
"""Re-planning from the measured state itself when pushed."""
GRID_CASES = (('forward-left', 'double support'), ('backward-left', 'double support'),
              ('left', 'double support'), ('left', 'single support'),
              ('right', 'single support'), ('forward', 'standing'), ('backward', 'standing'),
              ('forward', 'double support'), ('backward-right', 'single support'))
GRID_IMPULSES = (0.6, 0.9, 1.2, 1.5, 1.8, 2.1)
"""The grid: every variant, every case, every impulse [N s] (a bisection assumes that
recovery is monotonic in the impulse; it is not quite)."""
DENSE_CASES = tuple((d, p) for d in MAIN_DIRECTIONS for p in PHASES if p != 'standing')
DENSE_IMPULSES = tuple(round(0.9 + 0.1 * k, 1) for k in range(13))
"""The dense grid: the package against the fixed footsteps and the stabiliser alone walking,
0.9 to 2.1 N s by 0.1 (the pushes recovered counted, not a bisection's reading) [N s]."""


@dataclass(frozen=True)
class PushCase:
    """
    Where and when to push.

    :param direction: a key of :data:`DIRECTIONS`.
    :param phase: one of :data:`PHASES`.
    :param controller: the controller variant.
    :param sim: the simulated robot (a variation: weaker servos, latency, friction).
    :param urdf: the robot's description.
    :param max_impulse: the bisection's upper end [N s].
    :param at_com: push through the whole robot's CoM, not at the torso's.
    """

    direction: str
    phase: str
    controller: Controller = FREE
    sim: SimConfig = field(default_factory=SimConfig)
    urdf: Path = DEFAULT_URDF
    max_impulse: float = MAX_IMPULSE
    at_com: bool = False


def push_time(phase: str, setup: ControllerSetup, sim: SimConfig | None = None,
              urdf: Path = DEFAULT_URDF) -> float:
    """
    Return when to push for a gait phase [s].

    Walking, the planner's step timing is fixed, so the phase is found from a run without a
    push: the first touchdown after :data:`WALK_BEFORE_PUSH` of walking, then the middle of
    the double support that follows, or of the single support after it.

    :param phase: one of :data:`PHASES`.
    :param setup: the controller (its step timing).
    :param sim: the simulated robot (default: nominal).
    :param urdf: the robot's description.
    :return: the time.
    """
    if phase == 'standing':
        return SETTLE
    loop = WalkingLoop(setup, sim or SimConfig(), urdf)
    log = loop.run(constant(VelocityCommand(WALK_SPEED, 0.0, 0.0),
                            SETTLE + WALK_BEFORE_PUSH + 1.0, settle=SETTLE))
    touchdown = next(t for t, _ in log.footsteps if t >= SETTLE + WALK_BEFORE_PUSH)
    mpc = setup.mpc
    double = mpc.double_support_ratio * mpc.step_duration
    if phase == 'double support':
        return touchdown + double / 2.0
    return touchdown + double + (mpc.step_duration - double) / 2.0


def recovered(log: WalkLog, at: float, standing: bool) -> bool:
    """
    Return True when the robot did not fall and, standing, is at rest again.

    :param log: the run (to the push plus :data:`AFTER_PUSH`).
    :param at: when the push started [s].
    :param standing: the robot stood when pushed.
    :return: whether it recovered.
    """
    if log.fell_at is not None:
        return False
    if not standing:
        return True
    times = np.asarray(log.time)
    com = np.asarray(log.true_com)
    last = times > times[-1] - 0.2
    speed = np.linalg.norm(com[last][-1, :2] - com[last][0, :2]) / (
        times[last][-1] - times[last][0])
    return bool(speed < AT_REST)


def push_run(case: PushCase, impulse: float, at: float) -> tuple[bool, WalkLog]:
    """
    Push once and report whether the robot recovered.

    :param case: where and when.
    :param impulse: the push's impulse [N s].
    :param at: when [s].
    :return: recovered, and the run's log.
    """
    angle = math.radians(DIRECTIONS[case.direction])
    force = impulse / PUSH_DURATION * np.array([math.cos(angle), math.sin(angle), 0.0])
    standing = case.phase == 'standing'
    command = VelocityCommand() if standing else VelocityCommand(WALK_SPEED, 0.0, 0.0)
    loop = WalkingLoop(case.controller.setup, case.sim, case.urdf)
    log = loop.run(constant(command, at + AFTER_PUSH, settle=SETTLE),
                   pushes=[Push(at, force, PUSH_DURATION, case.at_com)])
    return recovered(log, at, standing), log


def largest_recovered(case: PushCase) -> tuple[PushCase, float, int]:
    """
    Bisect the largest recovered impulse.

    :param case: where and when.
    :return: the case, the largest impulse recovered [N s], and the runs with a NaN or an
        out-of-limit joint command (must be 0).
    """
    at = push_time(case.phase, case.controller.setup, case.sim, case.urdf)
    low, high, faults = 0.0, case.max_impulse, 0
    ok, log = push_run(case, high, at)
    faults += log.non_finite_commands + log.out_of_limit_commands
    if ok:
        return case, high, faults
    for _ in range(BISECTIONS):
        middle = (low + high) / 2.0
        ok, log = push_run(case, middle, at)
        faults += log.non_finite_commands + log.out_of_limit_commands
        low, high = (middle, high) if ok else (low, middle)
    return case, low, faults


def polar_plot(results: dict[tuple[str, str, str], float], path: Path) -> None:
    """
    Plot the recovered impulse per direction, one curve per phase, the LIPM ankle limits.

    :param results: (controller, direction, phase) -> impulse [N s].
    :param path: the PNG to write.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    names = list(DIRECTIONS)
    angles = np.radians([DIRECTIONS[n] for n in names] + [DIRECTIONS[names[0]]])
    figure = plt.figure(figsize=(6, 6))
    axes = figure.add_subplot(projection='polar')
    for phase in PHASES:
        values = [results.get((FREE.name, n, phase), math.nan) for n in names]
        axes.plot(angles, values + values[:1], marker='o', label=f'{phase}')
    # The ankle limit standing (an ellipse through the four figures).
    theta = np.linspace(0.0, 2.0 * math.pi, 200)
    ankle = 1.0 / np.sqrt((np.cos(theta) / LIPM_ANKLE['forward']) ** 2
                          + (np.sin(theta) / LIPM_ANKLE['left']) ** 2)
    axes.plot(theta, ankle, 'k--', label='LIPM ankles alone, standing')
    axes.set_title('largest recovered push impulse [N s], 0.1 s pushes\n(0 deg: forward)')
    axes.legend(loc='lower left', bbox_to_anchor=(-0.1, -0.15), fontsize=8)
    figure.savefig(path, dpi=100, bbox_inches='tight')
    plt.close(figure)


def push_picture(path: Path, direction: str = 'left', impulse: float = 1.0,
                 phase: str = 'single support') -> Path:
    """
    Plot one recovered push from above: CoM, capture point, footsteps planned and landed.

    :param path: the PNG to write.
    :param direction: the push's direction.
    :param impulse: its impulse [N s].
    :param phase: one of :data:`PHASES`.
    :return: the path.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from mpc_walking.sim.plots import landed_feet

    case = PushCase(direction, phase)
    at = push_time(case.phase, case.controller.setup)
    ok, log = push_run(case, impulse, at)
    times = np.asarray(log.time)
    window = (times > at - 1.0) & (times < at + AFTER_PUSH)
    com = np.asarray(log.true_com)[window]
    velocity = np.gradient(com[:, :2], times[window], axis=0)
    omega = math.sqrt(9.81 / case.controller.setup.mpc.com_height)
    capture = com[:, :2] + velocity / omega
    figure, axes = plt.subplots(figsize=(7, 5))
    planned = [(t, f) for t, f in log.footsteps if at - 1.0 < t < at + AFTER_PUSH]
    axes.plot([f.x for _, f in planned], [f.y for _, f in planned], 'o', mfc='none',
              color='grey', label='footsteps planned (at touchdown)')
    landed = [(t, foot, p) for t, foot, p in landed_feet(log) if at - 1.0 < t < at + AFTER_PUSH]
    for foot, colour, name in ((0, 'tab:blue', 'left'), (1, 'tab:red', 'right')):
        points = np.array([p[:2] for _, f, p in landed if f == foot]).reshape(-1, 2)
        axes.plot(points[:, 0], points[:, 1], 's', color=colour, label=f'{name} sole landed')
    axes.plot(com[:, 0], com[:, 1], 'k-', label='CoM (true)')
    planned_com = np.asarray(log.planned_com)[window]
    axes.plot(planned_com[:, 0], planned_com[:, 1], 'k--', lw=0.8,
              label="CoM planned (the legs' reference)")
    axes.plot(capture[:, 0], capture[:, 1], 'g-', lw=0.8, label='capture point (true)')
    pushed = np.argmin(np.abs(times[window] - at))
    axes.annotate('push', (com[pushed, 0], com[pushed, 1]), xytext=(-40, -30),
                  textcoords='offset points', arrowprops={'arrowstyle': '->'})
    axes.set_aspect('equal')
    axes.set_xlabel('x [m]')
    axes.set_ylabel('y [m]')
    doing = 'standing' if phase == 'standing' else f'{phase}, walking {WALK_SPEED} m/s'
    axes.set_title(f'{impulse} N s {direction}, {doing}: {"recovered" if ok else "fell"}')
    axes.legend(fontsize=7, loc='upper left', bbox_to_anchor=(1.01, 1.0))
    figure.savefig(path, dpi=100, bbox_inches='tight')
    plt.close(figure)
    return path


def _grid_run(job: tuple[Controller, str, str, float]) -> tuple[str, str, str, float, bool]:
    controller, direction, phase, impulse = job
    case = PushCase(direction, phase, controller)
    recovered_, _ = push_run(case, impulse, push_time(phase, controller.setup))
    return controller.name, direction, phase, impulse, recovered_


def grid(jobs: int, variants: tuple[Controller, ...] = (FREE, BETWEEN_SAMPLES, WHOLE_STEPS,
                                                        PUSH_GAIN, FIXED, STABILISER),
         cases: tuple[tuple[str, str], ...] = GRID_CASES,
         impulses: tuple[float, ...] = GRID_IMPULSES) -> None:
    """
    Print, per variant, which grid pushes it recovers (o) and how many.

    :param jobs: parallel processes.
    :param variants: the controllers.
    :param cases: (direction, phase) pairs.
    :param impulses: the pushes of each case [N s].
    """
    runs = [(v, d, p, i) for v in variants for d, p in cases for i in impulses]
    with ProcessPoolExecutor(max(1, jobs)) as pool:
        results = list(pool.map(_grid_run, runs))
    print(f'recovered pushes, impulses {", ".join(map(str, impulses))} N s per case')
    names = [f'{d[:9]}/{p.split()[0][:6]:6s}' for d, p in cases]
    print(f'{"":26s} {"":>6s} ' + ' '.join(names))
    for variant in variants:
        mine = [r for r in results if r[0] == variant.name]
        cells = [''.join('o' if r[4] else '.' for r in mine if (r[1], r[2]) == case)
                 for case in cases]
        print(f'{variant.name:26s} {sum(r[4] for r in mine):3d}/{len(mine):<3d}'
              + ' '.join(f'{c:>16s}' for c in cells))


def _parse_case(text: str) -> tuple[str, str]:
    """Return (direction, phase) of ``direction:phase``, the phase by its first word."""
    direction, _, phase = text.partition(':')
    phases = [p for p in PHASES if p.startswith(phase)]
    if direction not in DIRECTIONS or len(phases) != 1:
        raise argparse.ArgumentTypeError(f'{text}: expected DIRECTION:PHASE, directions '
                                         f'{", ".join(DIRECTIONS)}, phases {", ".join(PHASES)}')
    return direction, phases[0]


def _parse_sim(text: str) -> dict[str, float | int]:
    """Return the SimConfig changes of ``name=value,...`` (an argparse type)."""
    try:
        return parse_sim_changes(text)
    except ConfigError as error:
        raise argparse.ArgumentTypeError(str(error)) from error


def robot_variant(profile: RobotProfile) -> Controller:
    """
    Return :data:`FREE` for another robot: its own controller with the trials' push settings.

    :param profile: the robot.
    :return: the variant.
    """
    return Controller(FREE.name, with_push_settings(profile.controller_setup()))


def capturability_scale(profile: RobotProfile) -> float:
    """
    Return m sqrt(g h): the impulse that gives the CoM one unit of LIPM capture distance.

    :param profile: the robot.
    :return: [N s]; an impulse divided by it is the robot-independent push size.
    """
    mpc = profile.planner.mpc
    urdf = str(profile.urdf)
    mass = RobotModel(urdf, profile.legs.robot.left, profile.legs.robot.right).total_mass
    return mass * math.sqrt(mpc.gravity * mpc.com_height)


def main(argv: list[str] | None = None) -> int:
    """
    Run the trials and print the tables.

    :param argv: arguments (default: sys.argv).
    :return: 0 when no run produced a NaN or out-of-limit joint command.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true',
                        help='the 4 main directions, the package only')
    parser.add_argument('--free-only', action='store_true',
                        help='all 8 directions, the package only (no comparison)')
    parser.add_argument('--jobs', type=int, default=2, help='parallel processes')
    parser.add_argument('--out', type=Path, default=Path('out'), help='where the plot goes')
    parser.add_argument('--only', nargs='+', metavar='DIRECTION:PHASE', type=_parse_case,
                        help='these cases only (e.g. left:double, forward:standing), with '
                        'every controller variant')
    parser.add_argument('--grid', action='store_true',
                        help='every variant on a grid of cases and impulses (no bisection)')
    parser.add_argument('--dense', action='store_true',
                        help='the package against the fixed footsteps and the stabiliser '
                        'alone walking, every impulse from 0.9 to 2.1 N s by 0.1 (no '
                        'bisection)')
    parser.add_argument('--picture', action='store_true',
                        help='only plot one recovered push (push_recovery.png)')
    parser.add_argument('--robot', default=None,
                        help='another robot (a params file or a name in config/robots): the '
                        'package only, standing and walking, impulses also as a share of '
                        'm sqrt(g h)')
    parser.add_argument('--at-com', action='store_true',
                        help="push through the whole robot's CoM (no moment about it), not at "
                        "the torso's: the LIPM's push, comparable between robots")
    parser.add_argument('--sim', type=_parse_sim, default={}, metavar='NAME=VALUE,...',
                        help='a variation of the simulated robot, SimConfig fields (e.g. '
                        'servo_gain_scale=0.8,command_latency=0.01)')
    args = parser.parse_args(argv)
    if args.grid:
        grid(args.jobs)
        return 0
    if args.dense:
        grid(args.jobs, (FREE, FIXED, STABILISER), DENSE_CASES, DENSE_IMPULSES)
        return 0
    if args.picture:
        args.out.mkdir(parents=True, exist_ok=True)
        print(push_picture(args.out / 'push_recovery.png'))
        return 0
    directions = MAIN_DIRECTIONS if args.quick else tuple(DIRECTIONS)
    variants = (BETWEEN_SAMPLES, FIXED, STABILISER, WHOLE_STEPS)
    try:
        profile = load_robot(args.robot)
    except ConfigError as error:
        parser.error(str(error))
    scale = capturability_scale(profile)
    nominal = profile.sim
    args.sim = nominal.with_changes(**args.sim)
    if args.robot is not None:
        # The same pushes relative to the robot's size: the bisection range scaled.
        top = MAX_IMPULSE * scale / capturability_scale(load_robot(None))
        cases = [PushCase(d, p, robot_variant(profile), args.sim, profile.urdf, top,
                          args.at_com) for d in directions for p in PHASES]
        args.only, args.quick, args.free_only = None, False, True
    else:
        cases = [PushCase(d, p, sim=args.sim, at_com=args.at_com) for d in directions
                 for p in PHASES]
    compare = not (args.quick or args.free_only)
    if compare:
        # Step timing acts on the steps from standing only: the whole steps stand.
        cases += [PushCase(d, p, c, args.sim, at_com=args.at_com) for c in variants
                  for d in MAIN_DIRECTIONS
                  for p in PHASES if c is not WHOLE_STEPS or p == 'standing']
    if args.only:
        cases = [PushCase(d, p, c, args.sim, at_com=args.at_com) for d, p in args.only
                 for c in (FREE,) + variants]
        directions = tuple(dict.fromkeys(c.direction for c in cases))
        compare = True
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        rows = list(pool.map(largest_recovered, cases))
    results = {(c.controller.name, c.direction, c.phase): j for c, j, _ in rows}
    faults = sum(f for _, _, f in rows)
    where = "through the robot's CoM" if args.at_com else "at the torso's CoM"
    print(f'robot {profile.name}: largest recovered impulse [N s] (0.1 s pushes {where}; '
          f'walking at '
          f'{WALK_SPEED} m/s; bisection to {cases[0].max_impulse / 2 ** BISECTIONS:.3f} N s); '
          f'm sqrt(g h) = {scale:.2f} N s')
    if args.sim != nominal:
        print(f'simulated robot: {args.sim}')
    controllers = [FREE] + (list(variants) if compare else [])
    for controller in controllers:
        print(f'\n{controller.name}')
        print(f'{"direction":16s}' + ''.join(f'{p:>16s}' for p in PHASES)
              + f'{"LIPM ankles":>13s}')
        for d in directions:
            values = [results.get((controller.name, d, p)) for p in PHASES]
            if all(v is None for v in values):
                continue
            cells = ''.join(f'{"-" if v is None else f"{v:.2f}":>16s}' for v in values)
            reference = LIPM_ANKLE.get(d) if args.robot is None else None
            print(f'{d:16s}{cells}{"" if reference is None else f"{reference:.1f}":>13s}')
    print('\nas a share of m sqrt(g h) (robot-independent), footsteps free:')
    for d in directions:
        values = [results.get((FREE.name, d, p)) for p in PHASES]
        print(f'{d:16s}' + ''.join(f'{"-" if v is None else f"{v / scale:.3f}":>16s}'
                                   for v in values))
    print(f'\nruns with a NaN or out-of-limit joint command: {faults}')
    args.out.mkdir(parents=True, exist_ok=True)
    polar_plot(results, args.out / 'push_polar.png')
    print(f'polar plot: {args.out / "push_polar.png"}')
    return 0 if faults == 0 else 1


if __name__ == '__main__':
    sys.exit(main())

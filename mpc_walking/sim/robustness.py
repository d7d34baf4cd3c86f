"""
Randomized-model trials: fall rates over robots and schedules the controller was not tuned on.

Usage: ``python -m mpc_walking.sim.robustness [--count N] [--first SEED] [--held-out]
[--extremes] [--nominal] [--duration S] [--jobs N] [--out DIR] [--set FIELD=VALUE]
[--nominal-params NAME ...]``
(``make robustness``).

Each trial draws a simulated robot from :data:`RANGES` (servos, gearbox, encoders, latency,
sensor timing and noise, masses, contact model, floor) and a schedule of random commands
over the shipped command limits that passes through every kind of transition, both from
its seed, and runs them in the in-process walking loop (the nodes' core objects, the
shipped configuration). It prints one row per trial, then the fall rate with its 95 %
(Wilson) interval, the fall rate by range bin of each drawn parameter (which parameter
kills it), and the trial table's figures over the runs that did not fall. ``--extremes``
runs each parameter alone at both ends of its range instead. The trial seeds are
:data:`TRIAL_SEEDS`; :data:`HELD_OUT_SEEDS` are kept aside and run only with
``--held-out``. ``--nominal`` runs the nominal robot on the same schedules (what the
schedules alone do), and every fall is named by the command transition it came after.
``--nominal-params`` puts some drawn parameters (or a group of them, :data:`GROUPS`) back to
nominal in every draw: which ones the falls need.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from functools import partial
import math
from pathlib import Path
import random
import sys
from typing import Any

from mpc_walking.core.planning.command_filter import CommandLimits
from mpc_walking.core.walk_types import VelocityCommand
from mpc_walking.sim.config import SimConfig
from mpc_walking.sim.metrics import evaluate
from mpc_walking.sim.schedule import Schedule, Segment
from mpc_walking.sim.walking_loop import ControllerSetup, WalkingLoop

_NOMINAL = SimConfig()
RANGES: dict[str, tuple[float, float]] = {
    'servo_gain_scale': (0.6, 1.6),
    'servo_damping_scale': (0.5, 2.0),
    'armature': (0.5 * _NOMINAL.armature, 2.0 * _NOMINAL.armature),
    'frictionloss': (0.0, 3.0 * _NOMINAL.frictionloss),
    'servo_torque_limit': (3.5, 5.0),
    'backlash': (0.0, math.radians(0.5)),
    'command_latency': (0.0, 0.015),
    'latency_jitter': (0.0, 0.003),
    'joint_state_period': (0.005, 0.01),
    'joint_state_delay': (0.0, 0.01),
    'imu_period': (0.005, 0.01),
    'imu_delay': (0.0, 0.01),
    'gyro_noise': (0.0, 0.03),
    'gyro_bias': (-0.01, 0.01),
    'accel_noise': (0.0, 0.2),
    'link_mass_spread': (0.0, 0.1),
    'torso_com_x': (-0.01, 0.01),
    'torso_com_y': (-0.01, 0.01),
    'friction': (0.5, 1.2),
    'contact_timeconst': (0.002, 0.02),
    'solimp_d0': (0.85, 0.95),
    'floor_tilt': (-math.radians(2.0), math.radians(2.0)),
    'bump_height': (0.0, 0.005),
}
"""The continuous parameters drawn, uniform in these ranges (SI units)."""
CHOICES: dict[str, tuple[Any, ...]] = {
    'encoder_ticks': (0, 4096),
    'pyramidal_cone': (False, True),
    'contact_condim': (3, 4, 6),
}
"""The discrete parameters drawn, each choice equally likely."""
TRIAL_SEEDS = tuple(range(1000, 1200))
"""The seeds of the randomized set (every figure reproducible from them)."""
GROUPS: dict[str, tuple[str, ...]] = {
    'servo': ('servo_gain_scale', 'servo_damping_scale', 'armature', 'frictionloss',
              'servo_torque_limit', 'backlash', 'encoder_ticks'),
    'timing': ('command_latency', 'latency_jitter', 'joint_state_period', 'joint_state_delay',
               'imu_period', 'imu_delay'),
    'latency': ('command_latency', 'latency_jitter'),
    'sensor_timing': ('joint_state_period', 'joint_state_delay', 'imu_period', 'imu_delay'),
    'noise_and_mass': ('gyro_noise', 'gyro_bias', 'accel_noise', 'link_mass_spread',
                       'torso_com_x', 'torso_com_y'),
    'floor': ('friction', 'pyramidal_cone', 'contact_condim', 'contact_timeconst', 'solimp_d0',
              'floor_tilt', 'bump_height'),
}
"""Named groups of drawn parameters, for putting a whole group back to nominal."""
HELD_OUT_SEEDS = tuple(range(9000, 9040))
"""Seeds kept aside from all tuning: run only with ``--held-out``."""
KINDS = ('forward', 'backward', 'sideways', 'turn in place', 'diagonal', 'walk and turn',
         'stop')
"""The kinds of command segment; consecutive segments differ, so every transition occurs."""


@dataclass(frozen=True)
class Draw:
    """
    One randomized trial.

    :param seed: its seed.
    :param values: the drawn parameters, name -> value (:data:`RANGES`, :data:`CHOICES`).
    :param sim: the simulated robot they make.
    :param schedule: the commands.
    """

    seed: int
    values: dict[str, Any]
    sim: SimConfig
    schedule: Schedule


def sim_config(values: dict[str, Any], seed: int) -> SimConfig:
    """
    Return the simulated robot of some drawn parameters (the others nominal).

    :param values: parameter name -> value.
    :param seed: the noise, mass and bump seed.
    :return: the configuration.
    """
    fields = {k: v for k, v in values.items()
              if k not in ('torso_com_x', 'torso_com_y', 'solimp_d0')}
    if 'torso_com_x' in values or 'torso_com_y' in values:
        fields['torso_com_offset'] = (values.get('torso_com_x', 0.0),
                                      values.get('torso_com_y', 0.0), 0.0)
    if 'solimp_d0' in values:
        d0 = values['solimp_d0']
        fields['contact_solimp'] = (d0, max(d0, _NOMINAL.contact_solimp[1]),
                                    _NOMINAL.contact_solimp[2])
    return SimConfig(seed=seed, **fields)


def transition_schedule(seed: int, duration: float = 60.0,
                        limits: CommandLimits | None = None) -> Schedule:
    """
    Return random commands over the command limits, 3-7 s each, changing kind every time.

    :param seed: the random seed.
    :param duration: total time [s].
    :param limits: the command limits (default: the shipped ones).
    :return: the schedule (standing for its first 3 s).
    """
    limits = limits or CommandLimits()
    rng = random.Random(seed)
    segments = [Segment(0.0, VelocityCommand(0.0, 0.0, 0.0), 'stand')]
    t, previous = 3.0, 'stop'
    while t < duration - 3.0:
        kind = rng.choice([k for k in KINDS if k != previous])
        forward = lateral = yaw = 0.0
        if kind in ('forward', 'diagonal', 'walk and turn'):
            forward = rng.uniform(0.3, 1.0) * limits.max_forward
        if kind == 'backward':
            forward = -rng.uniform(0.3, 1.0) * limits.max_forward
        if kind in ('sideways', 'diagonal'):
            lateral = rng.choice((-1.0, 1.0)) * rng.uniform(0.3, 1.0) * limits.max_lateral
        if kind in ('turn in place', 'walk and turn'):
            yaw = rng.choice((-1.0, 1.0)) * rng.uniform(0.3, 1.0) * limits.max_yaw_rate
        if kind == 'diagonal' and rng.random() < 0.5:
            forward = -forward / 2.0
        segments.append(Segment(round(t, 1), VelocityCommand(round(forward, 3),
                                                             round(lateral, 3),
                                                             round(yaw, 3)), kind))
        t += rng.uniform(3.0, 7.0)
        previous = kind
    return Schedule(tuple(segments), duration)


def draw(seed: int, duration: float = 60.0, limits: CommandLimits | None = None) -> Draw:
    """
    Return the robot and schedule of one seed.

    :param seed: the seed.
    :param duration: the schedule's length [s].
    :param limits: the command limits the schedule spans (default: the shipped ones).
    :return: the draw.
    """
    rng = random.Random(seed)
    values: dict[str, Any] = {name: rng.uniform(*bounds) for name, bounds in RANGES.items()}
    values.update({name: rng.choice(options) for name, options in CHOICES.items()})
    return Draw(seed, values, sim_config(values, seed),
                transition_schedule(seed, duration, limits))


def nominal_names(names: list[str]) -> tuple[str, ...]:
    """
    Return drawn parameter names, with group names (:data:`GROUPS`) expanded.

    :param names: parameter or group names.
    :return: the parameter names, each once.
    :raises ValueError: for a name that is neither.
    """
    expanded: list[str] = []
    for name in names:
        members = GROUPS.get(name, (name,))
        for member in members:
            if member not in RANGES and member not in CHOICES:
                raise ValueError(f'{name} is neither a drawn parameter nor a group '
                                 f'({", ".join(GROUPS)})')
            if member not in expanded:
                expanded.append(member)
    return tuple(expanded)


def with_nominal(trial: Draw, names: tuple[str, ...]) -> Draw:
    """
    Return a draw with some of its parameters back at their nominal values.

    Which parameter makes the randomized robots fall, by removing it: a fall rate by range
    bin cannot say where falls need two parameters off at once.

    :param trial: the draw.
    :param names: the parameters put back (:func:`nominal_names`).
    :return: the same seed and schedule, the robot without those variations.
    """
    values = {k: v for k, v in trial.values.items() if k not in names}
    return Draw(trial.seed, values, sim_config(values, trial.seed), trial.schedule)


def extremes(duration: float = 60.0, schedule_seeds: tuple[int, ...] = (1, 2),
             limits: CommandLimits | None = None) -> list[Draw]:
    """
    Return each parameter alone at both ends of its range (discrete: every choice).

    :param duration: the schedules' length [s].
    :param schedule_seeds: the schedules each is run on.
    :param limits: the command limits the schedules span (default: the shipped ones).
    :return: the draws.
    """
    ends: list[tuple[str, Any]] = [(name, bound) for name, bounds in RANGES.items()
                                   for bound in bounds]
    ends += [(name, choice) for name, options in CHOICES.items() for choice in options]
    return [Draw(seed, {name: value}, sim_config({name: value}, seed),
                 transition_schedule(seed, duration, limits))
            for name, value in ends for seed in schedule_seeds]


@dataclass(frozen=True)
class Outcome:
    """
    What one trial gave.

    :param draw: the trial.
    :param fell_at: time of the fall [s], or None.
    :param velocity_error: worst settled velocity error against the command [-].
    :param max_tilt: largest torso roll or pitch [deg].
    :param max_slip: largest sole slip during a stance [m].
    :param clipped_share: share of joint targets clipped [-].
    :param pushes_detected: push recoveries started (none is pushed here) [-].
    :param unsafe_commands: joint commands with a NaN or outside the limits (never sent).
    """

    draw: Draw
    fell_at: float | None
    velocity_error: float
    max_tilt: float
    max_slip: float
    clipped_share: float
    pushes_detected: int
    unsafe_commands: int


def controller_setup(overrides: tuple[tuple[str, float], ...] = (),
                     base: ControllerSetup | None = None) -> ControllerSetup:
    """
    Return the shipped controller with some fields changed (for a sweep).

    :param overrides: dotted field paths below the setup (``legs.com_gain``,
        ``legs.servo.tracking_gain``) and their values.
    :param base: the controller to change (default: the shipped one for the OP3-like robot).
    :return: the setup.
    :raises ValueError: for a path that names no field.
    """
    setup = base or ControllerSetup()
    for path, value in overrides:
        names = path.split('.')
        chain = [setup]
        for name in names[:-1]:
            chain.append(getattr(chain[-1], name))
        if not hasattr(chain[-1], names[-1]):
            raise ValueError(f'{path} names no field of the controller setup')
        fields: dict[str, Any] = {names[-1]: value}
        changed: Any = replace(chain[-1], **fields)
        for parent, name in zip(reversed(chain[:-1]), reversed(names[:-1])):
            changed = replace(parent, **{name: changed})
        setup = changed
    return setup


def parse_overrides(texts: list[str]) -> tuple[tuple[str, float], ...]:
    """
    Return ``FIELD=VALUE`` arguments as controller overrides, checked against the setup.

    :param texts: the arguments.
    :return: (dotted field path, value) pairs.
    :raises ValueError: for an argument that is not ``FIELD=NUMBER`` or names no field.
    """
    overrides = []
    for text in texts:
        path, equals, value = text.partition('=')
        try:
            overrides.append((path, float(value)))
        except ValueError:
            raise ValueError(f'{text}: expected FIELD=NUMBER') from None
        if not equals:
            raise ValueError(f'{text}: expected FIELD=NUMBER')
    controller_setup(tuple(overrides))  # (a wrong name fails here, not in every worker)
    return tuple(overrides)


def run(trial: Draw, overrides: tuple[tuple[str, float], ...] = ()) -> Outcome:
    """
    Run one trial in the in-process walking loop with the shipped configuration.

    :param trial: the draw.
    :param overrides: controller fields changed from the shipped ones (a sweep).
    :return: its outcome.
    """
    loop = WalkingLoop(controller_setup(overrides), trial.sim)
    log = loop.run(trial.schedule)
    result = evaluate(log, trial.schedule)
    return Outcome(trial, result.fell_at, result.worst_velocity_error(), result.max_tilt,
                   result.max_slip, result.clipped_share, log.pushes_detected,
                   result.non_finite_commands + result.out_of_limit_commands)


def wilson_interval(falls: int, count: int, z: float = 1.96) -> tuple[float, float]:
    """
    Return the 95 % Wilson score interval of a fall rate.

    :param falls: runs that fell.
    :param count: runs.
    :param z: the normal quantile (1.96: 95 %).
    :return: (low, high) [-].
    """
    if count == 0:
        return 0.0, 1.0
    p = falls / count
    centre = (p + z * z / (2 * count)) / (1 + z * z / count)
    half = z * math.sqrt(p * (1 - p) / count + z * z / (4 * count * count)) / (1 + z * z / count)
    return max(0.0, centre - half), min(1.0, centre + half)


def _bins(name: str) -> list[tuple[str, Any, Any]]:
    """Return a parameter's bins: label, low, high (discrete: one per choice)."""
    if name in CHOICES:
        return [(str(choice), choice, choice) for choice in CHOICES[name]]
    low, high = RANGES[name]
    edges = [low + (high - low) * i / 3.0 for i in range(4)]
    return [(f'{edges[i]:.4g}..{edges[i + 1]:.4g}', edges[i], edges[i + 1]) for i in range(3)]


def _in_bin(value: Any, low: Any, high: Any, discrete: bool) -> bool:
    return bool(value == low) if discrete else bool(low <= value <= high)


def fall_rates_by_bin(outcomes: list[Outcome]
                      ) -> dict[str, list[tuple[str, int, int]]]:
    """
    Return, for each drawn parameter, the falls and runs in each of its bins.

    :param outcomes: the trials.
    :return: name -> [(bin label, falls, runs)].
    """
    table: dict[str, list[tuple[str, int, int]]] = {}
    for name in (*RANGES, *CHOICES):
        rows = []
        for label, low, high in _bins(name):
            inside = [o for o in outcomes if name in o.draw.values
                      and _in_bin(o.draw.values[name], low, high, name in CHOICES)]
            rows.append((label, sum(o.fell_at is not None for o in inside), len(inside)))
        table[name] = rows
    return table


def report(outcomes: list[Outcome]) -> list[str]:
    """
    Return the report's lines: the fall rate, the bins, the figures of the runs that walked.

    :param outcomes: the trials.
    :return: the lines.
    """
    falls = [o for o in outcomes if o.fell_at is not None]
    low, high = wilson_interval(len(falls), len(outcomes))
    lines = [f'falls: {len(falls)} of {len(outcomes)} '
             f'({100 * len(falls) / max(1, len(outcomes)):.1f} %, '
             f'95 % interval {100 * low:.1f}-{100 * high:.1f} %)']
    walked = [o for o in outcomes if o.fell_at is None]
    if walked:
        def spread(values: list[float]) -> str:
            ordered = sorted(values)
            return f'median {ordered[len(ordered) // 2]:.3g}, worst {ordered[-1]:.3g}'
        lines += [
            f'over the {len(walked)} runs that walked:',
            f'  velocity error [%]: {spread([100 * o.velocity_error for o in walked])}',
            f'  torso tilt [deg]: {spread([o.max_tilt for o in walked])}',
            f'  sole slip [mm]: {spread([1000 * o.max_slip for o in walked])}',
            f'  clipped targets [%]: {spread([100 * o.clipped_share for o in walked])}']
    lines.append(f'push recoveries started (no run is pushed): '
                 f'{sum(o.pushes_detected for o in outcomes)} in '
                 f'{sum(o.pushes_detected > 0 for o in outcomes)} runs; unsafe joint '
                 f'commands (never sent): {sum(o.unsafe_commands for o in outcomes)}')
    lines.append('fall rate by range bin (falls / runs):')
    table = {**fall_rates_by_bin(outcomes),
             'servo damping ratio': fall_rates_by_damping_ratio(outcomes)}
    for name, rows in table.items():
        cells = '  '.join(f'{label}: {f}/{n}' for label, f, n in rows if n)
        if cells:
            lines.append(f'  {name:20s} {cells}')
    return lines


def servo_damping_ratio(sim: SimConfig) -> float:
    """
    Return the simulated servo's damping ratio on its rotor inertia, b / (2 sqrt(k J)).

    The link's own inertia lowers it further; the nominal servo's is 0.56.

    :param sim: the simulated robot.
    :return: the ratio [-].
    """
    stiffness = sim.servo_kp * sim.servo_gain_scale
    damping = sim.servo_damping * sim.servo_damping_scale
    return damping / (2.0 * math.sqrt(stiffness * sim.armature))


def fall_rates_by_damping_ratio(outcomes: list[Outcome], bins: int = 5
                                ) -> list[tuple[str, int, int]]:
    """
    Return the falls and runs by quantile of the drawn servos' damping ratio.

    Three drawn parameters (damping, stiffness, armature) make it: no one of them alone
    says how far a servo rings.

    :param outcomes: the trials.
    :param bins: how many quantiles.
    :return: [(ratio range, falls, runs)], lowest ratios first.
    """
    ranked = sorted(outcomes, key=lambda o: servo_damping_ratio(o.draw.sim))
    rows = []
    for index in range(bins):
        part = ranked[index * len(ranked) // bins:(index + 1) * len(ranked) // bins]
        if part:
            low, high = (servo_damping_ratio(o.draw.sim) for o in (part[0], part[-1]))
            rows.append((f'{low:.2f}..{high:.2f}', sum(o.fell_at is not None for o in part),
                         len(part)))
    return rows


def plot(outcomes: list[Outcome], path: Path) -> None:
    """
    Draw the fall rate per range bin of every parameter, one panel.

    :param outcomes: the trials.
    :param path: the PNG to write.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    table = fall_rates_by_bin(outcomes)
    figure, axes = plt.subplots(figsize=(10, 0.32 * len(table) + 1.0))
    labels, colours = [], ('#9ecae1', '#4292c6', '#08519c')
    for row, (name, bins) in enumerate(table.items()):
        for index, (_label, falls, runs) in enumerate(bins):
            rate = 100.0 * falls / runs if runs else 0.0
            axes.barh(row + (index - 1) * 0.27, rate, height=0.25,
                      color=colours[index % len(colours)])
        labels.append(name)
    axes.set_yticks(range(len(labels)), labels)
    axes.invert_yaxis()
    axes.set_xlabel('fall rate in the range bin [%] (bars: low, middle, high third)')
    falls = sum(o.fell_at is not None for o in outcomes)
    axes.set_title(f'randomized models: {falls} falls in {len(outcomes)} trials')
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=90)
    plt.close(figure)


def fell_after(outcome: Outcome) -> str:
    """
    Return the command transition a fall came after, and how long after it.

    :param outcome: a trial.
    :return: e.g. ``'sideways -> backward +0.8 s'``; empty when it did not fall.
    """
    if outcome.fell_at is None:
        return ''
    schedule = outcome.draw.schedule
    index = schedule.index_at(outcome.fell_at)
    segment = schedule.segments[index]
    before = schedule.segments[index - 1].name if index else ''
    return f'{before} -> {segment.name} +{outcome.fell_at - segment.start:.1f} s'


def _row(outcome: Outcome) -> str:
    fell = '-' if outcome.fell_at is None else f'{outcome.fell_at:.1f}'
    varied = ', '.join(f'{k}={v:.3g}' if isinstance(v, float) else f'{k}={v}'
                       for k, v in outcome.draw.values.items()) if len(
        outcome.draw.values) <= 2 else ''
    return (f'{outcome.draw.seed:6d} {fell:>6s} {100 * outcome.velocity_error:7.1f} '
            f'{outcome.max_tilt:6.1f} {1000 * outcome.max_slip:6.1f} '
            f'{100 * outcome.clipped_share:6.2f} {outcome.pushes_detected:6d}  '
            f'{varied}{"  " if varied else ""}{fell_after(outcome)}')


def main(argv: list[str] | None = None) -> int:
    """
    Run the randomized trials and print the report.

    :param argv: arguments (default: sys.argv).
    :return: 0 when nothing fell, 1 otherwise.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--count', type=int, default=len(TRIAL_SEEDS),
                        help='trials of the randomized set, from its first seed')
    parser.add_argument('--first', type=int, default=0, help='index of the first seed')
    parser.add_argument('--held-out', action='store_true',
                        help='run the held-out seeds (only at the end of a change)')
    parser.add_argument('--extremes', action='store_true',
                        help='each parameter alone at both ends of its range instead')
    parser.add_argument('--nominal', action='store_true',
                        help="the nominal robot on the seeds' schedules (the schedules alone)")
    parser.add_argument('--duration', type=float, default=60.0, help='schedule length [s]')
    parser.add_argument('--jobs', type=int, default=2, help='parallel processes')
    parser.add_argument('--out', type=Path, default=None, help='folder for the plot')
    parser.add_argument('--set', action='append', default=[], metavar='FIELD=VALUE',
                        help='change a controller field, e.g. legs.com_gain=0.1 (a sweep)')
    parser.add_argument('--nominal-params', nargs='+', default=[], metavar='NAME',
                        help='drawn parameters or groups (' + ', '.join(GROUPS) + ') put '
                        'back to nominal in every draw (which ones make it fall)')
    args = parser.parse_args(argv)
    try:
        overrides = parse_overrides(args.set)
        kept_nominal = nominal_names(args.nominal_params)
    except ValueError as error:
        parser.error(str(error))
    if kept_nominal and (args.extremes or args.nominal):
        parser.error('--nominal-params changes the randomized draws: not with --extremes or '
                     '--nominal')
    pool_of_seeds = HELD_OUT_SEEDS if args.held_out else TRIAL_SEEDS
    seeds = pool_of_seeds[args.first:args.first + args.count]
    # The schedules span the command limits the controller runs with (a sweep may change them).
    limits = controller_setup(overrides).limits
    if args.extremes:
        trials = extremes(args.duration, limits=limits)
    elif args.nominal:
        trials = [Draw(s, {}, SimConfig(seed=s), transition_schedule(s, args.duration, limits))
                  for s in seeds]
    else:
        trials = [with_nominal(draw(s, args.duration, limits), kept_nominal) for s in seeds]
    print(f'{"seed":>6s} {"fell":>6s} {"v err":>7s} {"tilt":>6s} {"slip":>6s} {"clip":>6s} '
          f'{"push":>6s}\n{"":6s} {"[s]":>6s} {"[%]":>7s} {"[deg]":>6s} {"[mm]":>6s} '
          f'{"[%]":>6s}', flush=True)
    outcomes = []
    with ProcessPoolExecutor(max(1, args.jobs)) as pool:
        for outcome in pool.map(partial(run, overrides=overrides), trials):
            print(_row(outcome), flush=True)
            outcomes.append(outcome)
    print('\n'.join(report(outcomes)))
    if args.out is not None:
        plot(outcomes, args.out / 'robustness.png')
    return 0 if all(o.fell_at is None for o in outcomes) else 1


if __name__ == '__main__':
    sys.exit(main())

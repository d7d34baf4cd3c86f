"""
Measure a robot's position servos: stiffness, damping, rotor inertia and delay, from steps.

Usage: ``python -m mpc_walking.tools.identify_servos [--robot R] [--sim NAME=VALUE,...]``.

The robot hangs by its torso, feet free. Each leg's knee and hip pitch are stepped in turn
(every other joint held), and the joint states are recorded at 200 Hz. A servo driving
the links (mass matrix M(q), weight G(q)) obeys, about its joint j,

    k (q_cmd(t - d) - q_j) - b dq_j/dt - J d2q_j/dt2 - f sgn(dq_j/dt) = [M(q) q'' + G(q)]_j

with the right-hand side known from the URDF and every measured joint (the held ones move
a little too): linear in the servo's stiffness k, damping b, rotor inertia J and dry
friction f, so a least-squares fit over every step gives them, and then the delay d
(command latency plus measurement age, 0 to 40 ms) that best explains the steps' arrival
(the first 0.1 s after each step is left out of the first fit: the torque jumps there
faster than the derivative filter resolves). The knee moves the foot and shank, the hip
pitch the whole leg: two loads, which is what separates J from the links' own inertia.
Derivatives come from a Savitzky-Golay filter (7 samples, quadratic). This runs the
procedure in the simulator (``SimConfig.suspended``), prints the fit beside the simulated
servo's figures, and prints the ``configure_robot`` options to write. On a real robot,
record the same steps with the robot hung (any logger
of ``joint_states`` and the commands) and pass the arrays to :func:`fit_servo`.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import sys

from mpc_walking.core.errors import ConfigError
from mpc_walking.core.robot.robot_model import RobotModel
from mpc_walking.sim.config import parse_sim_changes
from mpc_walking.sim.robot_profile import load_robot, RobotProfile
from mpc_walking.sim.simulator import Simulator
import numpy as np
from numpy.typing import NDArray
import pinocchio as pin

FloatArray = NDArray[np.float64]
SAMPLE_PERIOD = 0.005
"""joint_states period of the recording [s]."""
STEPS = (0.1, -0.1, 0.06, -0.06)
"""The step sequence on each joint, from its held position [rad]: small enough that a
servo twice as stiff as the OP3's does not reach its torque limit (which the model has
not)."""
STEP_TIME = 0.6
"""Time each step is held [s]."""
DELAYS = np.arange(0.0, 0.0405, 0.001)
"""Delays tried [s]."""
SETTLING = 0.06
"""Samples this soon after a step are left out of the fit [s]."""
_FIRST = np.array([-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]) / 28.0
_SECOND = np.array([5.0, 0.0, -3.0, -4.0, -3.0, 0.0, 5.0]) / 42.0


@dataclass(frozen=True)
class StepRecord:
    """
    One joint stepped, as recorded.

    :param time: sample times [s].
    :param position: the joint's measured position [rad].
    :param command_time: when each command was sent [s].
    :param command: the commands sent [rad].
    :param load: the torque the links need about the joint at each sample, from every
        measured joint's acceleration (the held joints give a little too), M(q) q'' + G(q)
        [N m].
    """

    time: FloatArray
    position: FloatArray
    command_time: FloatArray
    command: FloatArray
    load: FloatArray


@dataclass(frozen=True)
class ServoFit:
    """
    The fitted servo.

    :param stiffness: k [N m/rad].
    :param damping: b [N m s/rad].
    :param armature: J [kg m^2].
    :param frictionloss: dry friction [N m].
    :param delay: command to measured response [s].
    :param residual: RMS torque the model leaves unexplained [N m].
    """

    stiffness: float
    damping: float
    armature: float
    frictionloss: float
    delay: float
    residual: float


def _rows(record: StepRecord, delay: float, settled_after: float | None
          ) -> tuple[FloatArray, FloatArray]:
    """
    Return the regression rows (k, b, J, f columns) and targets of one record.

    Where the servo's torque jumps (a step arriving) the acceleration changes faster than
    the filter's window resolves: the samples whose window straddles an arrival are left
    out, and with ``settled_after`` every sample sooner than that after a command was sent
    (the arrival's delay unknown: the figures are fitted apart from it).
    """
    velocity, acceleration = derivatives(record.time, record.position)
    commands = record.command_time
    half_window = 0.5 * len(_FIRST) * float(np.mean(np.diff(record.time)))
    index = np.searchsorted(commands, record.time - delay, 'right') - 1
    applied = record.command[np.clip(index, 0, None)]
    if settled_after is None:
        since = record.time - delay - commands[np.clip(index, 0, None)]
        keep = since > half_window
        following = index + 1
        lead = delay
    else:
        sent = np.searchsorted(commands, record.time, 'right') - 1
        keep = record.time - commands[np.clip(sent, 0, None)] > settled_after
        following, lead = sent + 1, 0.0
    until = np.where(following < len(commands),
                     commands[np.clip(following, 0, len(commands) - 1)] + lead - record.time,
                     np.inf)
    keep &= until > half_window
    keep[:len(_FIRST)] = keep[-len(_FIRST):] = False
    rows = np.column_stack([(applied - record.position)[keep], -velocity[keep],
                            -acceleration[keep], -np.tanh(velocity[keep] / 0.01)])
    return rows, record.load[keep]


def fit_servo(records: list[StepRecord], delays: FloatArray = DELAYS) -> ServoFit:
    """
    Fit one servo model to every recorded step.

    First the servo's figures, by least squares on the samples after each step has
    settled in (the delay does not matter there); then the delay, the one among ``delays``
    with which those figures best explain the samples of the steps' arrival too.

    :param records: the steps (same servo type on every joint).
    :param delays: the delays to try [s].
    :return: the fit.
    :raises ValueError: with too few samples to differentiate.
    """
    if any(len(record.time) < 4 * len(_FIRST) for record in records):
        raise ValueError('a step record needs at least 28 samples')
    settled = SETTLING + float(delays[-1])
    parts = [_rows(record, 0.0, settled) for record in records]
    a, y = np.vstack([rows for rows, _ in parts]), np.concatenate([t for _, t in parts])
    solution, *_ = np.linalg.lstsq(a, y, rcond=None)
    residual = float(np.sqrt(np.mean((a @ solution - y) ** 2)))
    errors = []
    for delay in delays:
        parts = [_rows(record, float(delay), None) for record in records]
        a, y = np.vstack([rows for rows, _ in parts]), np.concatenate([t for _, t in parts])
        errors.append(float(np.sqrt(np.mean((a @ solution - y) ** 2))))
    return ServoFit(float(solution[0]), float(solution[1]), float(solution[2]),
                    float(solution[3]), float(delays[int(np.argmin(errors))]), residual)


def record_in_simulator(profile: RobotProfile, changes: dict[str, float | int] | None = None
                        ) -> list[StepRecord]:
    """
    Run the step sequence on the suspended simulated robot and record it.

    :param profile: the robot.
    :param changes: SimConfig fields changed (a variation to identify).
    :return: one record per stepped joint.
    """
    sim = Simulator(profile.urdf, profile.sim.with_changes(suspended=True, **(changes or {})),
                    profile.sole_frames)
    robot = profile.legs.robot
    model = RobotModel(str(profile.urdf), robot.left, robot.right)
    hold = dict.fromkeys(sim.joint_names, 0.0)
    for leg in (robot.left, robot.right):   # a gentle bend: both joints free to move
        hold[leg.joints[2]], hold[leg.joints[3]] = -0.4, 0.8
    # Which way each model axis bends: the URDF's sign per joint.
    for side, leg in zip(model.geometry, (robot.left, robot.right)):
        signs = model.geometry[side].signs
        hold[leg.joints[2]] *= float(signs[2])
        hold[leg.joints[3]] *= float(signs[3])
    sim.reset(hold)
    names = list(sim.joint_names)
    records = []
    for leg in (robot.left, robot.right):
        for joint in (leg.joints[3], leg.joints[2]):
            index = names.index(joint)
            times, positions, configurations = [], [], []
            command_times, commands = [sim.time], [hold[joint]]
            for step in STEPS:
                target = dict(hold, **{joint: hold[joint] + step})
                sim.command(names, np.array([target[n] for n in names]))
                command_times.append(sim.time)
                commands.append(target[joint])
                for _ in range(round(STEP_TIME / SAMPLE_PERIOD)):
                    sim.step(SAMPLE_PERIOD)
                    reading = sim.sensors()
                    times.append(reading.time)
                    positions.append(reading.positions[index])
                    configurations.append(reading.positions.copy())
            records.append(StepRecord(np.array(times), np.array(positions),
                                      np.array(command_times), np.array(commands),
                                      link_load(model, names, joint, np.array(times),
                                                np.array(configurations))))
    return records


def derivatives(time: FloatArray, values: FloatArray) -> tuple[FloatArray, FloatArray]:
    """
    Return the first and second time derivatives of sampled values (Savitzky-Golay).

    :param time: evenly spaced sample times [s].
    :param values: samples, one row per time.
    :return: velocity and acceleration, the shape of ``values`` (the first and last three
        rows are not valid).
    """
    dt = float(np.mean(np.diff(time)))
    columns = values.reshape(len(time), -1)
    velocity = np.column_stack([np.convolve(c, _FIRST[::-1], 'same') for c in columns.T]) / dt
    acceleration = np.column_stack([np.convolve(c, _SECOND[::-1], 'same')
                                    for c in columns.T]) / dt ** 2
    return velocity.reshape(values.shape), acceleration.reshape(values.shape)


def link_load(model: RobotModel, names: list[str], joint: str, time: FloatArray,
              configurations: FloatArray) -> FloatArray:
    """
    Return M(q) q'' + G(q) about a joint, the torso held upright (the robot hung).

    :param model: the robot.
    :param names: the measured joints, in the columns' order.
    :param joint: the joint stepped.
    :param time: sample times [s].
    :param configurations: measured joint positions, one row per sample [rad].
    :return: one torque per sample [N m].
    """
    v = int(model.velocity_indices((joint,))[0])
    columns = model.velocity_indices(tuple(names))
    _, acceleration = derivatives(time, configurations)
    data = model.model.createData()
    load = []
    for values, qdd in zip(configurations, acceleration):
        q = model.set_joint_positions(model.neutral, names, values)
        inertia = pin.crba(model.model, data, q)
        inertia = np.triu(inertia) + np.triu(inertia, 1).T   # crba fills the upper half
        load.append(inertia[v, columns] @ qdd
                    + pin.computeGeneralizedGravity(model.model, data, q)[v])
    return np.array(load)


def main(argv: list[str] | None = None) -> int:
    """
    Identify the simulated robot's servos and print the fit.

    :param argv: arguments (default: sys.argv).
    :return: 0.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--robot', default=None,
                        help='a params file or a name in config/robots (default: OP3-like)')
    parser.add_argument('--sim', default='', metavar='NAME=VALUE,...',
                        help='SimConfig changes of the simulated robot (numbers)')
    args = parser.parse_args(argv)
    try:
        profile = load_robot(args.robot)
        changes = parse_sim_changes(args.sim)
        truth = profile.sim.with_changes(**changes)
    except ConfigError as error:
        parser.error(str(error))
    fit = fit_servo(record_in_simulator(profile, changes))
    print(f'robot {profile.name}, hung, knee and hip pitch stepped by {STEPS} rad:')
    print(f'{"":22s}{"fitted":>10s}{"simulated":>11s}')
    for label, fitted, simulated in (
            ('stiffness [N m/rad]', fit.stiffness, truth.servo_kp * truth.servo_gain_scale),
            ('damping [N m s/rad]', fit.damping,
             truth.servo_damping * truth.servo_damping_scale),
            ('armature [kg m^2]', fit.armature, truth.armature),
            ('dry friction [N m]', fit.frictionloss, truth.frictionloss),
            ('delay [s]', fit.delay, truth.command_latency)):
        print(f'{label:22s}{fitted:10.4f}{simulated:11.4f}')
    print(f'residual torque (rms): {fit.residual:.4f} N m')
    print(f'configure_robot --servo-stiffness {fit.stiffness:.3g} --servo-damping '
          f'{fit.damping:.3g} --servo-armature {fit.armature:.3g} --servo-frictionloss '
          f'{fit.frictionloss:.3g}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

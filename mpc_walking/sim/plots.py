"""
Figures of a physics run, readable at a glance.

- top view: planned footsteps and where the feet really landed, planned and true CoM path;
- CoM planned against measured, and the planned ZMP against the measured centre of
  pressure, in time;
- settled velocity against the command, per segment;
- torso roll and pitch.
"""

from __future__ import annotations

import math
from pathlib import Path

from mpc_walking.sim.metrics import STANCE_FORCE, TrialResult
from mpc_walking.sim.walking_loop import WalkLog
import numpy as np


def landed_feet(log: WalkLog) -> list[tuple[float, int, np.ndarray]]:
    """
    Return each touchdown seen in the ground truth.

    :param log: the run.
    :return: (time, foot 0 left / 1 right, sole position) at each rise of contact force.
    """
    forces = np.asarray(log.contact_force)
    soles = np.asarray(log.soles)
    landings: list[tuple[float, int, np.ndarray]] = []
    for foot in (0, 1):
        loaded = forces[:, foot] > STANCE_FORCE
        rises = np.flatnonzero(loaded[1:] & ~loaded[:-1]) + 1
        for k in rises:
            settle = min(int(k) + 10, len(loaded) - 1)   # 50 ms later: the foot is down
            landings.append((log.time[k], foot, soles[settle, foot]))
    return sorted(landings, key=lambda row: row[0])


def plot_run(log: WalkLog, result: TrialResult, out: Path, title: str) -> list[Path]:
    """
    Write the run's figures.

    :param log: the run.
    :param result: its metrics.
    :param out: directory (created).
    :param title: figure title.
    :return: the files written.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    t = np.asarray(log.time)
    com = np.asarray(log.true_com)
    planned = np.asarray(log.planned_com)
    zmp = np.asarray(log.planned_zmp)
    cop = np.asarray(log.cop)
    rpy = np.degrees(np.asarray(log.base_rpy))
    files = []

    fig, ax = plt.subplots(figsize=(9, 9))
    for _, foot in log.footsteps:
        ax.plot(foot.x, foot.y, 's', mfc='none', color='tab:blue' if foot.side > 0
                else 'tab:red', ms=7)
    for _, index, position in landed_feet(log):
        ax.plot(position[0], position[1], '.', color='tab:blue' if index == 0 else 'tab:red',
                ms=6)
    ax.plot(planned[:, 0], planned[:, 1], color='0.6', lw=1, label='planned CoM')
    ax.plot(com[:, 0], com[:, 1], color='k', lw=1, label='true CoM')
    ax.plot([], [], 's', mfc='none', color='0.3', label='planned footsteps (blue left)')
    ax.plot([], [], '.', color='0.3', label='landed (ground truth)')
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.legend(loc='best')
    ax.set_title(f'{title}: top view (planned world; the plan re-anchors on the feet)')
    files.append(out / 'top_view.png')
    fig.savefig(files[-1], dpi=110, bbox_inches='tight')
    plt.close(fig)

    fig, axes = plt.subplots(3, 1, figsize=(13, 9), sharex=True)
    start = int(np.argmax(np.isfinite(planned[:, 0])))   # the first plan
    for axis, name in ((0, 'x'), (1, 'y')):
        axes[axis].plot(t, planned[:, axis] - planned[start, axis], label=f'planned CoM {name}')
        axes[axis].plot(t, com[:, axis] - com[start, axis], label=f'true CoM {name}', lw=0.8)
        axes[axis].set_ylabel(f'{name} from start [m]')
        axes[axis].legend(loc='upper left')
    lateral_zmp = zmp[:, 1] - planned[start, 1]
    lateral_cop = cop[:, 1] - com[start, 1]
    axes[2].plot(t, lateral_zmp, label='planned ZMP y')
    axes[2].plot(t, lateral_cop, label='measured CoP y', lw=0.8)
    axes[2].set_ylabel('y from start [m]')
    axes[2].set_xlabel('time [s]')
    axes[2].legend(loc='upper left')
    axes[0].set_title(f'{title}: CoM planned vs true; ZMP planned vs centre of pressure')
    files.append(out / 'com_zmp.png')
    fig.savefig(files[-1], dpi=110, bbox_inches='tight')
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(14, 5))
    names = [s.name for s in result.segments]
    x = np.arange(len(names))
    for i, label in enumerate(('forward [m/s]', 'lateral [m/s]', 'yaw rate [rad/s]')):
        axes[0].bar(x + (i - 1) * 0.27, [s.command[i] for s in result.segments], 0.25,
                    color=f'C{i}', alpha=0.35)
        axes[0].bar(x + (i - 1) * 0.27, [s.measured[i] for s in result.segments], 0.12,
                    color=f'C{i}', label=label)
    axes[0].set_xticks(x, names, rotation=45, ha='right')
    axes[0].set_title('settled velocity (narrow) against the command (wide)')
    axes[0].legend()
    axes[1].plot(t, rpy[:, 0], label='roll')
    axes[1].plot(t, rpy[:, 1], label='pitch')
    axes[1].set_xlabel('time [s]')
    axes[1].set_ylabel('[deg]')
    axes[1].set_title(f'torso tilt (max {result.max_tilt:.1f} deg after start-up)')
    axes[1].legend()
    files.append(out / 'velocity_tilt.png')
    fig.savefig(files[-1], dpi=110, bbox_inches='tight')
    plt.close(fig)
    return files


def summary_lines(result: TrialResult) -> list[str]:
    """
    Return a readable summary of the metrics.

    :param result: the metrics.
    :return: lines.
    """
    lines = [f"fell: {'no' if result.fell_at is None else f'at {result.fell_at:.2f} s'}",
             f'{"segment":14s} {"command":>22s} {"measured":>22s}']
    for s in result.segments:
        command = ' '.join(f'{v:6.3f}' for v in s.command)
        measured = ' '.join(f'{v:6.3f}' for v in s.measured)
        still = '' if s.still is None else ('  still' if s.still else '  NOT STILL')
        lines.append(f'{s.name:14s} {command:>22s} {measured:>22s}{still}')
    lines += [
        f'worst settled velocity error: {100 * result.worst_velocity_error():.1f} %',
        f'heading drift walking straight: {result.heading_drift:.2f} deg / 10 s',
        f'max torso tilt: {result.max_tilt:.1f} deg',
        f'max foot slip in a stance: {1000 * result.max_slip:.1f} mm',
        f'stops end standing still: {result.stops_end_still}',
    ]
    if not math.isnan(result.clipped_share):
        lines.append(f'joint targets clipped: {100 * result.clipped_share:.2f} %')
    if not math.isnan(float(result.estimate_error[0])):
        lines.append(f'estimator CoM error (rms x, y): {1000 * result.estimate_error[0]:.2f}, '
                     f'{1000 * result.estimate_error[1]:.2f} mm')
    return lines

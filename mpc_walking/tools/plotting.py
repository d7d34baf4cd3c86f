"""
Figures of a walk in the style of the paper's Figures 1-4, and time plots.

matplotlib is imported here only, and only by the command-line tools.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
from matplotlib import patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from mpc_walking.core.geometry import SupportRectangle  # noqa: E402
from mpc_walking.core.walk_types import Side  # noqa: E402
from mpc_walking.tools.analysis import ExecutedWalk  # noqa: E402
import numpy as np  # noqa: E402

_COLOURS = {Side.LEFT: 'tab:blue', Side.RIGHT: 'tab:red'}


def _rectangle(rect: SupportRectangle, colour: str) -> patches.Rectangle:
    c, s = math.cos(rect.yaw), math.sin(rect.yaw)
    corner = (rect.centre - rect.half_length * np.array([c, s])
              + rect.half_width * np.array([s, -c]))
    return patches.Rectangle(tuple(corner), 2 * rect.half_length, 2 * rect.half_width,
                             angle=math.degrees(rect.yaw), fill=False, edgecolor=colour)


def plot_walk(walk: ExecutedWalk, title: str, path: Path) -> None:
    """
    Draw footsteps (rotated rectangles), the CoM path and the ZMP path, top view.

    :param walk: the executed walk.
    :param title: figure title.
    :param path: output PNG file.
    """
    cfg = walk.config
    fig, ax = plt.subplots(figsize=(8, 5))
    feet = [walk.plans[0].support_foot, walk.plans[0].swing_foot]
    feet += [landed for _, landed in walk.landings]
    for foot in feet:
        ax.add_patch(_rectangle(SupportRectangle.of_foot(foot, cfg.foot_length, cfg.foot_width),
                                _COLOURS[foot.side]))
    com = np.array([c[0] for c in walk.com])
    zmp = np.array(walk.zmp)
    ax.plot(com[:, 0], com[:, 1], 'k-', label='CoM')
    ax.plot(zmp[:, 0], zmp[:, 1], 'g.-', markersize=3, linewidth=0.8, label='ZMP')
    ax.plot([], [], color=_COLOURS[Side.LEFT], label='left foot')
    ax.plot([], [], color=_COLOURS[Side.RIGHT], label='right foot')
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_title(title)
    ax.legend(loc='best', fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_time_series(walk: ExecutedWalk, title: str, path: Path) -> None:
    """
    Plot CoM and ZMP per axis, and the CoM velocity against its reference, over time.

    :param walk: the executed walk.
    :param title: figure title.
    :param path: output PNG file.
    """
    t = np.array(walk.time)
    com = np.array([c[0] for c in walk.com])
    vel = np.array([c[1] for c in walk.com])
    zmp = np.array(walk.zmp)
    heading = np.array(walk.heading)
    cmd = walk.command
    ref = np.column_stack([np.cos(heading) * cmd.forward - np.sin(heading) * cmd.lateral,
                           np.sin(heading) * cmd.forward + np.cos(heading) * cmd.lateral])
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for axis, name in enumerate('xy'):
        axes[0, axis].plot(t, com[:, axis], 'k-', label=f'CoM {name}')
        axes[0, axis].plot(t, zmp[:, axis], 'g-', label=f'ZMP {name}')
        axes[0, axis].set_ylabel(f'{name} [m]')
        axes[1, axis].plot(t, vel[:, axis], 'k-', label=f'CoM v{name}')
        axes[1, axis].plot(t, ref[:, axis], 'r--', label='reference')
        axes[1, axis].set_ylabel(f'v{name} [m/s]')
        axes[1, axis].set_xlabel('t [s]')
        for row in (0, 1):
            axes[row, axis].legend(fontsize=8)
            axes[row, axis].grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)

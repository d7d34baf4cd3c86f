"""
Offscreen rendering of the simulation to an MP4 file, with what a viewer needs to follow it.

MuJoCo renders on the CPU through EGL (``MUJOCO_GL=egl``, set by the package when unset)
without a display; a camera follows the torso from the front-left. Shadows and reflections are off
for speed (about 15 ms a frame). imageio-ffmpeg encodes the frames as they come.

A grid of 0.1 m squares is drawn on the floor (the URDF import discards a model's textures
and materials, so the floor has none) so that the motion shows; the feet are coloured by
side (left blue, right red); the footsteps the planner has planned are drawn on the floor
as flat rectangles of the support polygon in the same colours; the simulated time and the
command are written in the top-left corner.
The plan lives in the planner's world frame, which drifts from the simulator's as the robot
walks: the planned footsteps are drawn relative to the foot the plan stands on, placed at
that sole's true pose (a picture, not a controller: it may read the ground truth).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Sequence

import imageio.v2 as imageio
from mpc_walking.core.walk_types import Footstep, Side
from mpc_walking.sim.simulator import Simulator
import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont

SIDE_COLOURS = {Side.LEFT: (0.2, 0.45, 0.95), Side.RIGHT: (0.95, 0.3, 0.2)}
"""Foot and footstep colours, RGB in [0, 1]."""
_SOLES = {Side.LEFT: 'left', Side.RIGHT: 'right'}
_STEP_THICKNESS = 0.001
"""Half height of a drawn footstep [m]: on the floor, under the sole."""
GRID_SPACING = 0.1
"""Distance between the floor's grid lines [m]."""
_GRID_LINES = 30
"""Grid lines each way, centred under the robot."""
_GRID_RGBA = np.array([0.75, 0.78, 0.82, 1.0], dtype=np.float32)


@dataclass(frozen=True)
class PlannedSteps:
    """
    What the planner has planned, in its own world frame.

    :param anchor: the foot the plan stands on first (it is where the plan says).
    :param targets: the landing footsteps, in order.
    """

    anchor: Footstep
    targets: tuple[Footstep, ...]


def _sole_box(model: mujoco.MjModel, body: int) -> tuple[float, float]:
    """Return the length and width of a foot's largest box (its sole) [m]."""
    boxes = [model.geom_size[g] for g in range(model.ngeom)
             if model.geom_bodyid[g] == body and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX]
    if not boxes:
        return 0.1, 0.06   # no box: a kid-size sole, for the drawing only
    size = max(boxes, key=lambda half: float(half[0] * half[1]))
    return 2.0 * float(size[0]), 2.0 * float(size[1])


class VideoRecorder:
    """
    Capture frames of a simulation at a fixed rate of simulated time.

    :param sim: the simulation.
    :param path: the MP4 file.
    :param fps: frames per simulated second [Hz].
    :param width: [px].
    :param height: [px].
    :param footprint: length and width of a drawn footstep [m] (default: the robot's sole,
        its foot's largest collision box).
    """

    def __init__(self, sim: Simulator, path: str, fps: float = 30.0, width: int = 640,
                 height: int = 480, footprint: tuple[float, float] | None = None) -> None:
        self.sim = sim
        self.path = path
        self.period = 1.0 / fps
        model = sim.model
        foot = model.body(sim.links.foot_bodies['left']).id
        self.footprint = footprint or _sole_box(model, foot)
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        for side, name in _SOLES.items():
            body = model.body(sim.links.foot_bodies[name]).id
            # Colour only: rgba takes no part in the physics.
            model.geom_rgba[model.geom_bodyid == body] = (*SIDE_COLOURS[side], 1.0)
        self._renderer = mujoco.Renderer(model, height, width)
        self._options = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self._camera.trackbodyid = model.body(sim.links.root).id
        self._camera.distance = 1.0
        self._camera.azimuth = 135.0
        self._camera.elevation = -20.0
        scene = self._renderer.scene
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self._writer = imageio.get_writer(path, fps=fps, codec='libx264', quality=6,
                                          macro_block_size=8)
        self._next = 0.0
        self.frames = 0
        self.command: tuple[float, float, float] | None = None
        """The last velocity command (forward, lateral [m/s], yaw rate [rad/s]), if any."""
        self.plan: PlannedSteps | None = None
        """The last planned footsteps, if any."""

    def maybe_capture(self) -> None:
        """Add a frame when one is due."""
        if self.sim.time + 1e-9 < self._next:
            return
        self._next += self.period
        self._renderer.update_scene(self.sim.data, self._camera, self._options)
        self._draw_grid()
        self._draw_footsteps()
        frame = self._renderer.render()
        self._writer.append_data(self._overlay(frame))
        self.frames += 1

    def _add_box(self, centre: tuple[float, float, float], half: tuple[float, float, float],
                 yaw: float, rgba: np.ndarray) -> bool:
        scene = self._renderer.scene
        if scene.ngeom >= scene.maxgeom:
            return False
        c, s = math.cos(yaw), math.sin(yaw)
        rotation = np.array([c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0])
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_BOX,
                            np.array(half), np.array(centre), rotation, rgba)
        scene.ngeom += 1
        return True

    def _draw_grid(self) -> None:
        # Lines on whole multiples of the spacing, so that they stay put as the robot walks.
        x, y = self.sim.data.xpos[self._camera.trackbodyid][:2]
        half_span = _GRID_LINES * GRID_SPACING / 2.0
        for k in range(-_GRID_LINES // 2, _GRID_LINES // 2 + 1):
            along_x = (round(x / GRID_SPACING) + k) * GRID_SPACING
            along_y = (round(y / GRID_SPACING) + k) * GRID_SPACING
            self._add_box((along_x, y, 0.0), (0.002, half_span, 0.0005), 0.0, _GRID_RGBA)
            self._add_box((x, along_y, 0.0), (half_span, 0.002, 0.0005), 0.0, _GRID_RGBA)

    def _draw_footsteps(self) -> None:
        if self.plan is None:
            return
        truth = self.sim.ground_truth()
        anchor = self.plan.anchor
        sole = truth.soles[_SOLES[anchor.side]]
        # The rigid motion that puts the plan's anchor foot on the true sole.
        turn = truth.sole_yaws[_SOLES[anchor.side]] - anchor.yaw
        c, s = math.cos(turn), math.sin(turn)
        half = (self.footprint[0] / 2.0, self.footprint[1] / 2.0, _STEP_THICKNESS)
        for step in self.plan.targets:
            dx, dy = step.x - anchor.x, step.y - anchor.y
            centre = (sole[0] + c * dx - s * dy, sole[1] + s * dx + c * dy, 2 * _STEP_THICKNESS)
            rgba = np.array([*SIDE_COLOURS[step.side], 0.5], dtype=np.float32)
            if not self._add_box(centre, half, step.yaw + turn, rgba):
                break

    def _overlay(self, frame: np.ndarray) -> np.ndarray:
        image = Image.fromarray(frame)
        draw = ImageDraw.Draw(image)
        font = ImageFont.load_default(size=15)
        lines = [f't = {self.sim.time:6.2f} s']
        if self.command is not None:
            forward, lateral, yaw_rate = self.command
            lines.append(f'cmd  vx {forward:+.2f} m/s  vy {lateral:+.2f} m/s  '
                         f'wz {yaw_rate:+.2f} rad/s')
        text = '\n'.join(lines)
        box = draw.multiline_textbbox((8, 6), text, font=font)
        draw.rectangle((box[0] - 4, box[1] - 3, box[2] + 4, box[3] + 3), fill=(0, 0, 0))
        draw.multiline_text((8, 6), text, fill=(255, 255, 255), font=font)
        return np.asarray(image)

    def close(self) -> None:
        """Finish the file."""
        self._writer.close()
        self._renderer.close()


def planned_steps(feet: Sequence[Footstep], targets: Sequence[Footstep],
                  first_swing: Side | None) -> PlannedSteps:
    """
    Return what a plan's footsteps show: the foot it stands on and where the others land.

    :param feet: the plan's feet (left, right) at its first event.
    :param targets: the landing footsteps, in order.
    :param first_swing: the side of the first step, or None without steps.
    :return: the steps to draw.
    """
    left, right = feet
    anchor = right if first_swing is Side.LEFT else left
    return PlannedSteps(anchor, tuple(targets))

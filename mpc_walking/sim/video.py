"""
Offscreen rendering of the simulation to an MP4 file.

MuJoCo renders on the CPU through EGL (``MUJOCO_GL=egl``, set by the package when unset)
without a display; a camera follows the torso from the front-left. Shadows and reflections are off
for speed (about 15 ms a frame). imageio-ffmpeg encodes the frames as they come.
"""

from __future__ import annotations

import imageio.v2 as imageio
from mpc_walking.sim.simulator import Simulator
import mujoco


class VideoRecorder:
    """
    Capture frames of a simulation at a fixed rate of simulated time.

    :param sim: the simulation.
    :param path: the MP4 file.
    :param fps: frames per simulated second [Hz].
    :param width: [px].
    :param height: [px].
    """

    def __init__(self, sim: Simulator, path: str, fps: float = 30.0, width: int = 640,
                 height: int = 480) -> None:
        self.sim = sim
        self.path = path
        self.period = 1.0 / fps
        model = sim.model
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self._renderer = mujoco.Renderer(model, height, width)
        self._options = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self._camera.trackbodyid = model.body('body_link').id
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

    def maybe_capture(self) -> None:
        """Add a frame when one is due."""
        if self.sim.time + 1e-9 < self._next:
            return
        self._next += self.period
        self._renderer.update_scene(self.sim.data, self._camera, self._options)
        self._writer.append_data(self._renderer.render())
        self.frames += 1

    def close(self) -> None:
        """Finish the file."""
        self._writer.close()
        self._renderer.close()

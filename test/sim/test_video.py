"""The demo video shows the time and command, the planned footsteps and the feet by side."""

from mpc_walking.core.walk_types import Footstep, Side
from mpc_walking.sim.simulator import Simulator
from mpc_walking.sim.video import planned_steps, SIDE_COLOURS, VideoRecorder
from mpc_walking.sim.walking_loop import DEFAULT_URDF
import numpy as np


def _pixels_near(frame, rgb, tolerance=40):
    return np.all(np.abs(frame.astype(int) - np.array(rgb) * 255) < tolerance, axis=-1)


def test_frames_carry_the_overlay_the_footsteps_and_the_coloured_feet(tmp_path):
    import imageio.v2 as imageio

    sim = Simulator(DEFAULT_URDF)
    sim.reset({})
    video = VideoRecorder(sim, str(tmp_path / 'run.mp4'), fps=10.0)
    left, right = Footstep(0.0, 0.05, 0.0, Side.LEFT), Footstep(0.0, -0.05, 0.0, Side.RIGHT)
    video.command = (0.1, 0.0, 0.2)
    video.plan = planned_steps((left, right), [Footstep(0.15, 0.05, 0.0, Side.LEFT),
                                               Footstep(0.3, -0.05, 0.0, Side.RIGHT)],
                               Side.LEFT)
    assert video.plan.anchor == right   # the first step lifts the left foot
    for _ in range(5):
        sim.step(0.1)
        video.maybe_capture()
    video.close()
    assert video.frames == 5
    reader = imageio.get_reader(str(tmp_path / 'run.mp4'))
    assert reader.count_frames() == 5
    frame = reader.get_data(4)
    reader.close()
    corner = frame[:50, :330]
    assert np.mean(np.all(corner > 200, axis=-1)) > 0.01   # white text on black
    assert np.mean(np.all(corner < 30, axis=-1)) > 0.5
    for side in (Side.LEFT, Side.RIGHT):
        # The feet and the planned footsteps in the side's colour (blended with the floor).
        assert _pixels_near(frame[60:], SIDE_COLOURS[side], tolerance=90).sum() > 100, side

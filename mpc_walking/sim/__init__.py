"""
A MuJoCo simulation of the robot, for the trials and the demo (never imported by the nodes).

MuJoCo picks its OpenGL platform when it is first imported: offscreen rendering on a
machine without a display needs ``MUJOCO_GL=egl``, set here unless the user chose one.
"""

import os

os.environ.setdefault('MUJOCO_GL', 'egl')

"""
Omnidirectional humanoid walking with model predictive control.

Importing the package imports nothing else (no rclpy). It only makes the BLAS and OpenMP
thread pools default to one thread: the matrices here are small, extra threads only add
jitter to a 10 Hz and a 200 Hz loop, and multi-threaded reductions made replays differ in
the last bits under load.
"""

import os

for _variable in ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ.setdefault(_variable, '1')

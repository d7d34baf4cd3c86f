"""run_node: an error that a stop signal causes exits 0, a fault of the node does not."""

import subprocess
import sys

import pytest

# A node whose timer callback raises. 'signal': as rclpy's take does when SIGINT lands
# while a message is being built (the KeyboardInterrupt comes out as pybind11's
# RuntimeError); 'fault': with no signal. The context is made to look ok throughout, as it
# does on a loaded machine before rclpy's shutdown thread has run.
_NODE = """
import os, signal, sys
from mpc_walking.ros import run
from rclpy.node import Node

run.ok = lambda: True


class Raising(Node):
    def __init__(self):
        super().__init__('raising')
        self.create_timer(0.02, self._tick)

    def _tick(self):
        if sys.argv[1] == 'signal':
            try:
                os.kill(os.getpid(), signal.SIGINT)
                while True:
                    pass
            except KeyboardInterrupt:
                raise RuntimeError("Unable to convert call argument '0'") from None
        raise RuntimeError('a fault of the node')


run.run_node(Raising, 'raising', [])
"""


@pytest.mark.parametrize('mode, code', [('signal', 0), ('fault', 1)])
def test_an_error_is_the_stop_only_after_a_stop_signal(mode, code):
    # -c: the source tree (the working directory) is importable, as for the other nodes.
    result = subprocess.run([sys.executable, '-c', _NODE, mode], capture_output=True,
                            text=True, timeout=60.0)
    assert result.returncode == code, result.stderr
    assert ('a fault of the node' in result.stderr) == (mode == 'fault')

"""The Jazzy ``main()`` of every node: init, spin, clean shutdown on SIGINT or external."""

from __future__ import annotations

import signal
import sys
import threading
from types import FrameType
from typing import Callable

from mpc_walking.core.errors import MpcWalkingError
from mpc_walking.ros import parameter_report
from mpc_walking.ros.lean_executor import LeanExecutor
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.node import Node
from rclpy.utilities import ok, try_shutdown


class SigintRecord:
    """
    Remembers a SIGINT, for the errors it causes before the context says so.

    rclpy's handler shuts the context down from a thread of its own and calls the handler it
    replaced: this one, in the main thread at its next bytecode, which raises the
    KeyboardInterrupt as Python's own would. Python code runs inside rclpy's take (the
    message's constructor), and a KeyboardInterrupt raised there comes out as pybind11's
    RuntimeError ("Unable to convert call argument '0' to Python object"); on a loaded
    machine the context can still be ok at that point (a CI run saw it: exit 1). SIGTERM
    is not chained to Python (its handler is the default), so it raises nothing inside a
    callback and the context is already down when the errors it causes come.
    """

    def __init__(self) -> None:
        self.received = False

    def install(self) -> None:
        """Handle SIGINT here, before ``rclpy.init`` puts its handler in front."""
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, self._on_sigint)

    def _on_sigint(self, _signum: int, _frame: FrameType | None) -> None:
        self.received = True
        raise KeyboardInterrupt


def run_node(make_node: Callable[[], Node], name: str, args: list[str] | None = None,
             executor_type: Callable[[], Executor] = LeanExecutor) -> None:
    """
    Create a node, spin it until shutdown and tear it down.

    rclpy's signal handler shuts the context down on SIGINT and SIGTERM wherever the node
    is; a callback running then (a publish, the next wait set, a message being taken) fails
    with an RCLError or a RuntimeError. Any error raised once a SIGINT arrived or the
    context is no longer ok is that stop, not a fault: exit 0. A second SIGINT (a
    terminal's Ctrl-C reaches ``ros2 launch`` and its children, which launch then
    forwards) must not interrupt the teardown, so it is swallowed there.

    :param make_node: builds the node (after ``rclpy.init``).
    :param name: logger name for start-up errors.
    :param args: command-line arguments (ROS arguments included).
    :param executor_type: makes the executor that spins the node (the nodes': LeanExecutor).
    :raises SystemExit: with code 2 when the node cannot start (invalid parameters or model).
    """
    sigint = SigintRecord()
    sigint.install()
    rclpy.init(args=args)
    node = None
    executor = executor_type()
    try:
        node = make_node()
        parameter_report.report(node, sys.argv if args is None else args)
        rclpy.spin(node, executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (MpcWalkingError, ParameterException) as error:
        rclpy.logging.get_logger(name).fatal(f'cannot start: {error}')
        raise SystemExit(2) from error
    except Exception:
        if ok() and not sigint.received:
            raise   # a fault of the node itself
    finally:
        try:
            executor.shutdown()
            if node is not None:
                node.destroy_node()
            try_shutdown()
        except KeyboardInterrupt:
            pass

"""The Jazzy ``main()`` of every node: init, spin, clean shutdown on SIGINT or SIGTERM."""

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
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import ok, try_shutdown

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""The signals that stop a node (a terminal's Ctrl-C; ``ros2 launch`` escalating)."""

WAKE_PERIOD = 0.1
"""The longest a wait of the spin blocks, so a stop signal is acted on in time [s]."""


class StopSignal:
    """
    The first SIGINT or SIGTERM, handled in the main thread; the ones after it ignored.

    rclpy's own handlers (``rclpy.init``'s default) shut the contexts down from a thread of
    their own at the signal, while the main thread, interrupted, goes on to destroy the
    node's entities: the two tear the middleware down at once, and mujoco_sim's exit
    crashed (SIGSEGV in ``Publisher.destroy``) in 1 of 40 SIGINTs here (docs/faults.md). So
    the nodes start rclpy without its handlers, and this one raises a KeyboardInterrupt in
    the main thread, as Python's own SIGINT handler does; the teardown (executor, node,
    context) then runs in order on that one thread, and a second signal (a terminal's
    Ctrl-C reaches ``ros2 launch`` and its children, which launch then forwards) does not
    interrupt it. Python code runs inside rclpy's take (the message's constructor), and a
    KeyboardInterrupt raised there comes out as pybind11's RuntimeError ("Unable to
    convert call argument '0' to Python object"): ``received`` tells that error from a
    fault of the node.
    """

    def __init__(self) -> None:
        self.received: signal.Signals | None = None
        self._ignored = False

    def ignore(self) -> None:
        """Ignore the stop signals from now on (the teardown has begun)."""
        self._ignored = True

    def install(self) -> None:
        """Handle the stop signals here (only the main thread can)."""
        if threading.current_thread() is threading.main_thread():
            for signum in STOP_SIGNALS:
                signal.signal(signum, self._on_signal)

    def _on_signal(self, signum: int, _frame: FrameType | None) -> None:
        if self.received is not None or self._ignored:
            return   # stopping already: let the teardown finish
        self.received = signal.Signals(signum)
        raise KeyboardInterrupt


def run_node(make_node: Callable[[], Node], name: str, args: list[str] | None = None,
             executor_type: Callable[[], Executor] = LeanExecutor) -> None:
    """
    Create a node, spin it until a stop signal or shutdown and tear it down.

    Any error raised once a stop signal arrived is that stop, not a fault: exit 0. The
    spin's waits are bounded by :data:`WAKE_PERIOD`: with no rclpy signal handler to wake
    them, a node without a timer (robot_description_publisher) would otherwise wait on.

    :param make_node: builds the node (after ``rclpy.init``).
    :param name: logger name for start-up errors.
    :param args: command-line arguments (ROS arguments included).
    :param executor_type: makes the executor that spins the node (the nodes': LeanExecutor).
    :raises SystemExit: with code 2 when the node cannot start (invalid parameters or model).
    """
    stop = StopSignal()
    stop.install()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    executor = executor_type()
    try:
        node = make_node()
        parameter_report.report(node, sys.argv if args is None else args)
        executor.add_node(node)
        while stop.received is None and executor.context.ok():
            executor.spin_once(timeout_sec=WAKE_PERIOD)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (MpcWalkingError, ParameterException) as error:
        rclpy.logging.get_logger(name).fatal(f'cannot start: {error}')
        raise SystemExit(2) from error
    except Exception:
        if ok() and stop.received is None:
            raise   # a fault of the node itself
    finally:
        stop.ignore()   # a signal first arriving now (after a start-up error) must not cut it
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        try_shutdown()

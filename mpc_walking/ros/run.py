"""The Jazzy ``main()`` of every node: init, spin, clean shutdown on SIGINT or external."""

from __future__ import annotations

import sys
from typing import Callable

from mpc_walking.core.errors import MpcWalkingError
from mpc_walking.ros import parameter_report
from mpc_walking.ros.lean_executor import LeanExecutor
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.utilities import ok, try_shutdown


def run_node(make_node: Callable[[], Node], name: str, args: list[str] | None = None) -> None:
    """
    Create a node, spin it until shutdown and tear it down.

    rclpy's signal handler shuts the context down on SIGINT and SIGTERM wherever the node
    is; a callback running then (a publish, the next wait set) fails with an RCLError. Any
    error raised once the context is no longer ok is that stop, not a fault: exit 0. A
    second SIGINT (a terminal's Ctrl-C reaches ``ros2 launch`` and its children, which
    launch then forwards) must not interrupt the teardown, so it is swallowed there.

    :param make_node: builds the node (after ``rclpy.init``).
    :param name: logger name for start-up errors.
    :param args: command-line arguments (ROS arguments included).
    :raises SystemExit: with code 2 when the node cannot start (invalid parameters or model).
    """
    rclpy.init(args=args)
    node = None
    executor = LeanExecutor()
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
        if ok():
            raise   # a fault of the node itself
    finally:
        try:
            executor.shutdown()
            if node is not None:
                node.destroy_node()
            try_shutdown()
        except KeyboardInterrupt:
            pass

"""
The executor the nodes spin on: rclpy's EventsExecutor, driven by ``spin_once``.

rclpy's SingleThreadedExecutor gathers every entity, builds a new wait set and wraps each
ready callback in a Task at every wake-up; the nodes wake some 300 (walk_planner) and 650
(leg_ik) times a second, and that bookkeeping cost about as much CPU as their own work
(docs/timing.md has the figures). The EventsExecutor (``rclpy.experimental``) queues the
middleware's events instead and runs the callbacks from its queue. Its ``spin()`` never
sleeps in rclpy 7.1 (one core at 100 % idle, measured), so :func:`spin` drives it by
``spin_once``, which blocks until an event or the timeout.
"""

from __future__ import annotations

from typing import Any

from rclpy.context import Context
from rclpy.executors import Executor
from rclpy.experimental.events_executor import EventsExecutor
from rclpy.node import Node

SPIN_TIMEOUT = 0.1
"""Longest wait of one ``spin_once`` without an event, so a shutdown is seen [s]."""


def make_executor(context: Context | None = None) -> Executor:
    """
    Return the nodes' executor.

    :param context: the context (None: rclpy's default one).
    :return: an EventsExecutor.
    """
    executor: Executor = EventsExecutor(context=context)
    return executor


def spin(node: Node, executor: Any) -> None:
    """
    Spin a node on an executor until its context shuts down.

    :param node: the node.
    :param executor: the executor (any rclpy executor; :func:`make_executor`'s here).
    """
    executor.add_node(node)
    try:
        while node.context.ok():
            executor.spin_once(timeout_sec=SPIN_TIMEOUT)
    finally:
        executor.remove_node(node)

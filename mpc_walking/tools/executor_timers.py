"""
How each executor runs a sim-time timer while /clock steps: the nodes' and rclpy's.

Usage: ``python -m mpc_walking.tools.executor_timers``. A node on sim time with one timer;
/clock advances one timer period at a time, each step published once the node has seen the
one before (as a simulator that does not wait for the timer would). Printed per executor
and period: the timer's calls over the steps, at how many distinct times, and how many
times ran twice (docs/timing.md, the executor).
"""

from __future__ import annotations

from collections import Counter
import sys
import time
from typing import Callable

from mpc_walking.ros.lean_executor import LeanExecutor
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.experimental.events_executor import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.time import Time
from rclpy.utilities import try_shutdown
from rosgraph_msgs.msg import Clock

EXECUTORS: dict[str, Callable[[Context], Executor]] = {
    "LeanExecutor (the nodes')": lambda context: LeanExecutor(context=context),
    'rclpy SingleThreadedExecutor': lambda context: SingleThreadedExecutor(context=context),
    'rclpy EventsExecutor': lambda context: EventsExecutor(context=context),
}
STEPS = 10


def timer_calls(make: Callable[[Context], Executor], period: float, domain: int
                ) -> list[int]:
    """
    Step the clock :data:`STEPS` periods and return the timer's call times.

    :param make: builds the executor.
    :param period: the timer's period and the clock's step [s].
    :param domain: ROS domain id (one per run: the runs must not hear each other).
    :return: the node's clock at each call [ns].
    """
    import rclpy

    context = Context()
    rclpy.init(context=context, domain_id=domain)
    node = Node('timer', context=context,
                parameter_overrides=[Parameter('use_sim_time', value=True)])
    executor = make(context)
    executor.add_node(node)
    calls: list[int] = []
    node.create_timer(period, lambda: calls.append(node.get_clock().now().nanoseconds))
    clock = node.create_publisher(Clock, '/clock', 10)

    def spin_until(done: Callable[[], bool], seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while not done() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)

    spin_until(lambda: False, 0.3)
    step = round(period * 1e9)
    try:
        for k in range(1, STEPS + 1):
            clock.publish(Clock(clock=Time(nanoseconds=k * step).to_msg()))

            def seen(target: int = k * step) -> bool:
                return bool(node.get_clock().now().nanoseconds == target)

            spin_until(seen, 1.0)
    finally:
        executor.shutdown()
        node.destroy_node()
        try_shutdown(context=context)
    return calls


def main() -> int:
    """
    Print the table.

    :return: exit code.
    """
    domain = 150
    print(f'sim-time timer, /clock stepped {STEPS} periods (each once the node has seen the '
          'one before)')
    for period in (0.1, 0.005):
        for name, make in EXECUTORS.items():
            domain += 1
            counts = Counter(timer_calls(make, period, domain))
            print(f'  period {period:g} s, {name:<29}: {sum(counts.values()):2d} calls at '
                  f'{len(counts):2d} distinct times, {sum(n > 1 for n in counts.values())} '
                  'ran twice')
    return 0


if __name__ == '__main__':
    sys.exit(main())

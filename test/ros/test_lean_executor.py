"""LeanExecutor runs what rclpy's single-threaded executor runs, without its rebuilding."""

import itertools
import threading
import time

from mpc_walking.ros.lean_executor import LeanExecutor
import pytest
import rclpy
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import ExternalShutdownException
from rclpy.task import Future
from std_msgs.msg import Int32
from std_srvs.srv import Trigger

_DOMAINS = itertools.count(61)


@pytest.fixture
def graph():
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=next(_DOMAINS))
    node = rclpy.create_node('lean_executor_test', context=context)
    executor = LeanExecutor(context=context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def _spin_until(executor, done, seconds=5.0):
    deadline = time.monotonic() + seconds
    while not done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    return done()


def test_timers_subscriptions_and_services_run(graph):
    node, executor = graph
    ticks, received, infos = [], [], []
    node.create_timer(0.01, lambda: ticks.append(1))
    node.create_subscription(Int32, 'numbers', lambda msg: received.append(msg.data), 10)
    node.create_subscription(Int32, 'numbers', lambda msg, info: infos.append(info), 10)
    node.create_service(Trigger, 'ping', lambda _, response: setattr(
        response, 'success', True) or response)
    publisher = node.create_publisher(Int32, 'numbers', 10)
    client = node.create_client(Trigger, 'ping')
    assert _spin_until(executor, lambda: publisher.get_subscription_count() == 2)
    for number in range(5):
        publisher.publish(Int32(data=number))
    assert _spin_until(executor, lambda: len(received) == 5 and len(infos) == 5)
    assert received == list(range(5))
    assert all('source_timestamp' in info for info in infos)
    assert _spin_until(executor, client.service_is_ready)
    # The client's response goes through rclpy's own path (a Future).
    future = client.call_async(Trigger.Request())
    executor.spin_until_future_complete(future, timeout_sec=5.0)
    assert future.done() and future.result().success
    assert _spin_until(executor, lambda: len(ticks) > 3)


def test_entities_created_and_destroyed_in_callbacks_are_followed(graph):
    node, executor = graph
    fired = {'first': 0, 'second': 0}

    def second():
        fired['second'] += 1

    def first():
        fired['first'] += 1
        node.destroy_timer(first_timer)
        node.create_timer(0.005, second)

    first_timer = node.create_timer(0.005, first)
    assert _spin_until(executor, lambda: fired['second'] >= 3)
    assert fired['first'] == 1


def test_coroutine_callbacks_and_tasks_go_through_rclpy(graph):
    node, executor = graph
    results = []

    async def on_number(msg):
        results.append(msg.data)

    node.create_subscription(Int32, 'numbers', on_number, 10)
    publisher = node.create_publisher(Int32, 'numbers', 10)
    assert _spin_until(executor, lambda: publisher.get_subscription_count() == 1)
    publisher.publish(Int32(data=7))
    assert _spin_until(executor, lambda: results == [7])
    task = executor.create_task(lambda: 42)
    executor.spin_until_future_complete(task, timeout_sec=5.0)
    assert task.result() == 42
    # After the task, the lean path again (its layout rebuilt).
    publisher.publish(Int32(data=8))
    assert _spin_until(executor, lambda: results == [7, 8])


def test_a_callbacks_error_leaves_spin_once(graph):
    node, executor = graph

    def broken():
        raise ValueError('from the callback')

    node.create_timer(0.001, broken)
    with pytest.raises(ValueError, match='from the callback'):
        _spin_until(executor, lambda: False, seconds=2.0)


def test_a_group_that_refuses_skips_the_callback(graph):
    node, executor = graph
    group = MutuallyExclusiveCallbackGroup()
    ticks = []
    node.create_timer(0.001, lambda: ticks.append(1), callback_group=group)
    timer = next(iter(node.timers))
    assert group.beginning_execution(timer)   # as if it ran in another thread
    _spin_until(executor, lambda: False, seconds=0.1)
    assert not ticks
    group.ending_execution(timer)
    assert _spin_until(executor, lambda: len(ticks) > 0)


def test_spin_until_future_complete_and_timeout(graph):
    node, executor = graph
    future = Future()
    node.create_timer(0.02, lambda: future.set_result('done'))
    executor.spin_until_future_complete(future, timeout_sec=5.0)
    assert future.result() == 'done'
    never = Future()
    start = time.monotonic()
    executor.spin_until_future_complete(never, timeout_sec=0.1)
    assert not never.done() and time.monotonic() - start < 2.0


def test_a_context_shut_down_from_elsewhere_ends_spin(graph):
    node, executor = graph
    stopper = threading.Timer(0.2, node.context.shutdown)
    stopper.start()
    try:
        with pytest.raises(ExternalShutdownException):
            executor.spin()
    finally:
        stopper.join()


def test_an_entity_destroyed_by_an_earlier_callback_of_the_same_wake_up_is_not_called(graph):
    node, executor = graph
    called = []
    subscriptions = {}

    def callback(name, other):
        def run(msg):
            called.append(name)
            node.destroy_subscription(subscriptions[other])
        return run

    subscriptions['a'] = node.create_subscription(Int32, 'n', callback('a', 'b'), 10)
    subscriptions['b'] = node.create_subscription(Int32, 'n', callback('b', 'a'), 10)
    publisher = node.create_publisher(Int32, 'n', 10)
    assert _spin_until(executor, lambda: publisher.get_subscription_count() == 2)
    # Both ready in one wait: the first one called destroys the other, which is skipped.
    publisher.publish(Int32(data=1))
    time.sleep(0.2)
    executor.spin_once(timeout_sec=1.0)
    _spin_until(executor, lambda: False, seconds=0.2)
    assert len(called) == 1

    timers = {}

    def tick(name, other):
        def run():
            called.append(name)
            node.destroy_timer(timers[other])
        return run

    del called[:]
    timers['a'] = node.create_timer(0.05, tick('a', 'b'))
    timers['b'] = node.create_timer(0.05, tick('b', 'a'))
    _spin_until(executor, lambda: len(called) >= 3, seconds=0.5)
    assert set(called) in ({'a'}, {'b'}) and len(called) >= 3


def test_the_rclpy_it_runs_on_is_the_one_it_was_written_for():
    from mpc_walking.ros.lean_executor import rclpy_version, WRITTEN_FOR_RCLPY

    version = rclpy_version()
    assert version.startswith(WRITTEN_FOR_RCLPY + '.'), (
        f'LeanExecutor was written against rclpy {WRITTEN_FOR_RCLPY} internals (its wait '
        f'set, _make_handler, the take methods) and this is rclpy {version}: check '
        'mpc_walking/ros/lean_executor.py against it, then update WRITTEN_FOR_RCLPY')


def test_a_sim_time_timer_runs_once_a_period_as_the_clock_steps():
    # Why the nodes keep this executor (docs/timing.md): rclpy's EventsExecutor ran such a
    # timer twice at one time and skipped periods.
    from collections import Counter

    from mpc_walking.tools.executor_timers import STEPS, timer_calls

    calls = Counter(timer_calls(lambda context: LeanExecutor(context=context), 0.005,
                                next(_DOMAINS)))
    assert max(calls.values()) == 1
    assert len(calls) >= STEPS - 1   # the last step's call may still be due

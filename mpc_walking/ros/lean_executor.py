"""
A single-threaded executor that keeps its wait set while the nodes' entities do not change.

rclpy's executors gather every entity of every node, enter each handle's context, build a
new wait set and wrap each ready callback in a Task (a coroutine) at every wake-up. The
nodes wake some 300 (walk_planner) and 650 (leg_ik) times a second, and that bookkeeping
cost about as much CPU as their own work. This executor builds the wait set's layout once,
rebuilds it only when an entity is created or destroyed (rclpy's nodes then call the
executor's ``wake``) or a node is added or removed, and calls plain-function callbacks of
subscriptions, timers and services directly. What it
does not handle itself goes through rclpy's own machinery, unchanged: coroutine callbacks
and pending tasks (``create_task``), clients, waitables (QoS event handlers) and guard
conditions with callbacks. Callback groups are honoured (a callback whose group refuses it
is skipped, as rclpy does).

It relies on rclpy's executor internals (``_rclpy.WaitSet``, ``Executor._make_handler``,
the take methods), as rclpy 7.1 (Jazzy) has them (:data:`WRITTEN_FOR_RCLPY`);
``test_lean_executor`` pins their behaviour and fails, naming both versions, on another
rclpy. Like rclpy it calls an entity only inside ``with entity.handle``: an entity that an
earlier callback of the same wake-up destroyed is skipped, not called.

Why not rclpy's EventsExecutor, which costs no more CPU here (docs/timing.md): on sim time
its timers are driven by a thread of their own, and after a clock jump a timer ran twice at
the jump's time and skipped its next period (leg_ik at 5 ms, the test harness's start from
0 to 1 s), where rclpy's executors and this one run it once and keep the period.
"""

from __future__ import annotations

from dataclasses import dataclass
import importlib.metadata
import inspect
from pathlib import Path
import re
from typing import Any, Callable

from rclpy.exceptions import InvalidHandle
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor, TimeoutObject
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.service import Service
from rclpy.subscription import Subscription
from rclpy.timer import Timer
from rclpy.utilities import timeout_sec_to_nsec

WRITTEN_FOR_RCLPY = '7.1'
"""The rclpy release (major.minor) whose internals this executor was written against."""


def rclpy_version() -> str:
    """
    Return the installed rclpy's version.

    :return: e.g. ``'7.1.6'``: from the PyPI wheel's metadata, else from rclpy's package.xml
        in the ament index (an apt install), else ``'unknown'``.
    """
    try:
        return importlib.metadata.version('ros-jazzy-rclpy')
    except importlib.metadata.PackageNotFoundError:
        pass
    try:
        from ament_index_python.packages import get_package_share_directory
        text = (Path(get_package_share_directory('rclpy')) / 'package.xml').read_text()
    except (LookupError, OSError, ValueError):
        return 'unknown'
    found = re.search(r'<version>([^<]+)</version>', text)
    return found.group(1) if found else 'unknown'


@dataclass
class _Layout:
    """The wait set, how to fill it, and what its ready pointers stand for."""

    wait_set: Any
    additions: list[tuple[Callable[[Any], Any], Any]]
    """(the wait set's add method, the handle) for every entity but the waitables."""
    guards: list[Any]
    waitables: list[tuple[Any, Node]]
    by_pointer: dict[tuple[str, int], tuple[Any, Node]]


def _inline(callback: Callable[..., Any] | None) -> bool:
    """Return whether a callback can run directly (a plain function, not a coroutine)."""
    return callback is not None and not inspect.iscoroutinefunction(callback)


class LeanExecutor(SingleThreadedExecutor):
    """
    rclpy's single-threaded executor without its per-wake-up rebuilding.

    :param context: the context (default: rclpy's default context).
    """

    def __init__(self, *, context: Any = None) -> None:
        super().__init__(context=context)
        self._layout: _Layout | None = None

    def wake(self) -> None:
        """Rebuild the layout at the next wait: a node created or destroyed an entity."""
        # rclpy's nodes call this at every create_* and destroy_* (rclpy 7.1).
        self._layout = None
        super().wake()

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        """
        Shut down as rclpy does, releasing the wait set first.

        The wait set must go before the context it was made in (a wait set finalised after
        its context crashed a node's exit).

        :param timeout_sec: as rclpy's [s].
        :return: as rclpy's: whether the callbacks under way finished in time.
        """
        self._layout = None
        return super().shutdown(timeout_sec)

    def add_node(self, node: Node) -> bool:
        """
        Add a node, as rclpy does; the layout is rebuilt at the next wait.

        :param node: the node.
        :return: whether it was added (False: it was already).
        """
        self._layout = None
        return super().add_node(node)

    def remove_node(self, node: Node) -> None:
        """
        Remove a node, as rclpy does; the layout is rebuilt at the next wait.

        :param node: the node.
        """
        self._layout = None
        super().remove_node(node)

    def _build(self) -> _Layout:
        counts = dict.fromkeys(('subscription', 'guard_condition', 'timer', 'client',
                                'service', 'event'), 0)
        counts['guard_condition'] = 2   # the executor's own and its SIGINT guard
        entities: list[tuple[str, Any, Node]] = []
        waitables: list[tuple[Any, Node]] = []
        for node in self.get_nodes():
            for kind, of_kind in (('subscription', node.subscriptions),
                                  ('timer', node.timers), ('service', node.services),
                                  ('client', node.clients),
                                  ('guard_condition', node.guards)):
                for entity in of_kind:
                    entities.append((kind, entity, node))
                    counts[kind] += 1
            for waitable in node.waitables:
                waitables.append((waitable, node))
                inside = waitable.get_num_entities()
                counts['subscription'] += inside.num_subscriptions
                counts['guard_condition'] += inside.num_guard_conditions
                counts['timer'] += inside.num_timers
                counts['client'] += inside.num_clients
                counts['service'] += inside.num_services
                counts['event'] += inside.num_events
        wait_set = _rclpy.WaitSet(*counts.values(), self._context.handle)
        additions = [(getattr(wait_set, f'add_{kind}'), entity.handle)
                     for kind, entity, _ in entities]
        additions += [(wait_set.add_guard_condition, self._guard.handle),
                      (wait_set.add_guard_condition, self._sigint_gc.handle)]
        return _Layout(wait_set, additions,
                       [entity for kind, entity, _ in entities if kind == 'guard_condition'],
                       waitables, {(kind, entity.handle.pointer): (entity, node)
                                   for kind, entity, node in entities})

    def _spin_once_impl(self, timeout_sec: float | TimeoutObject | None = None,
                        wait_condition: Callable[[], bool] = lambda: False) -> None:
        if self._tasks or self._is_shutdown:
            # Coroutines under way or a shutdown: rclpy's own path.
            self._layout = None
            super()._spin_once_impl(timeout_sec, wait_condition)
            return
        if wait_condition():
            return
        layout = self._layout
        if layout is None:
            layout = self._layout = self._build()
        # rclpy's generator may hold ready entities of a wait of its own: they are waited
        # for again here.
        self._cb_iter = None
        wait_set = layout.wait_set
        # rcl clears the entities that were not ready from the wait set: refilled each time.
        wait_set.clear_entities()
        for add, handle in layout.additions:
            add(handle)
        for waitable, _ in layout.waitables:
            waitable.add_to_wait_set(wait_set)
        timeout = timeout_sec.timeout if isinstance(timeout_sec, TimeoutObject) else timeout_sec
        wait_set.wait(timeout_sec_to_nsec(timeout))
        if self._is_shutdown:
            return
        if not self._context.ok():
            self._layout = None
            raise ExternalShutdownException()
        self._dispatch(layout, wait_set)

    def _dispatch(self, layout: _Layout, wait_set: Any) -> None:
        deferred: list[tuple[Any, Node, Callable[[Any], Any]]] = []
        for waitable, node in layout.waitables:
            if waitable.is_ready(wait_set):
                deferred.append((waitable, node, self._take_waitable))
        inline = (('timer', self._call_timer, self._take_timer),
                  ('subscription', self._call_subscription, self._take_subscription),
                  ('service', self._call_service, self._take_service),
                  ('client', None, self._take_client))
        for kind, call, take in inline:
            for pointer in wait_set.get_ready_entities(kind):
                # A waitable's own entities are its business (is_ready above).
                found = layout.by_pointer.get((kind, pointer))
                if found is None:
                    continue
                entity, node = found
                try:
                    with entity.handle:
                        if kind == 'timer' and not entity.handle.is_timer_ready():
                            continue   # cancelled meanwhile (rclpy checks it too)
                        if call is not None and _inline(entity.callback):
                            self._run(entity, call)
                            continue
                except InvalidHandle:
                    continue   # destroyed by an earlier callback of this wake-up
                deferred.append((entity, node, take))
        guards_ready = wait_set.get_ready_entities('guard_condition')
        for guard in layout.guards:
            if guard.handle.pointer in guards_ready and guard.callback is not None:
                guard._executor_triggered = True
                deferred.append((guard, layout.by_pointer[
                    ('guard_condition', guard.handle.pointer)][1], self._take_guard_condition))
        for entity, node, take in deferred:
            handler = self._make_handler(entity, node, take)
            handler()
            with self._tasks_lock:
                self._tasks = [task for task in self._tasks if not task[0].done()]
            if handler.exception() is not None:
                raise handler.exception()

    def _run(self, entity: Any, call: Callable[[Any], None]) -> None:
        group = entity.callback_group
        if not group.beginning_execution(entity):
            return
        try:
            with self._work_tracker:
                call(entity)
        finally:
            group.ending_execution(entity)

    @staticmethod
    def _call_timer(timer: Timer) -> None:
        timer.handle.call_timer()
        timer.callback()

    @staticmethod
    def _call_subscription(subscription: Subscription) -> None:
        taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
        if taken is None:
            return
        if subscription._callback_type is Subscription.CallbackType.MessageOnly:
            subscription.callback(taken[0])
        else:
            subscription.callback(*taken)

    @staticmethod
    def _call_service(service: Service) -> None:
        srv_type: Any = service.srv_type
        request, header = service.handle.service_take_request(srv_type.Request)
        if header is None:
            return
        response = service.callback(request, srv_type.Response())
        service.send_response(response, header)

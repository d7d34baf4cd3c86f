"""
The nodes' lifecycle: managed (lifecycle) nodes whose work runs in timers.

Built, a node has declared and validated its parameters and loaded its robot (``ros2 run``
fails at once on a bad one). With ``autostart`` (the default) it then configures and
activates itself, so ``ros2 run`` and a plain launch file need nothing more; without it a
lifecycle manager (ros2_control-style stacks, nav2's lifecycle manager) drives
configure / activate / deactivate. Active, the work timers run; inactive, they do not: the
node publishes no plans or joint commands (the servos hold the last one). A node refuses
to deactivate while the robot steps (the transition fails, the node stays active):
stopped mid-stride it would fall. Stop it first (``walk/stop``) and deactivate once standing.
"""

from __future__ import annotations

from typing import Any

from rclpy.callback_groups import CallbackGroup
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.timer import Timer

_LIFECYCLE_ATTRIBUTES = ('_state_machine', '_service_change_state', '_service_get_state',
                         '_service_get_available_states', '_service_get_available_transitions',
                         '_service_get_transition_graph')
"""rclpy's LifecycleNode attributes that reference the node back (rclpy 7.1)."""


class ManagedNode(LifecycleNode):
    """
    A lifecycle node whose work timers run only while it is active.

    :param node_name: the node's name.
    :param kwargs: passed to :class:`rclpy.lifecycle.LifecycleNode`.
    """

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self._work_timers: list[Timer] = []

    def create_publisher(self, msg_type: Any, topic: str,
                         qos_profile: QoSProfile | int, *,
                         callback_group: CallbackGroup | None = None,
                         event_callbacks: PublisherEventCallbacks | None = None,
                         qos_overriding_options: QoSOverridingOptions | None = None,
                         publisher_class: type[Publisher] = Publisher) -> Publisher:
        """
        Create a publisher as rclpy does, without its default QoS event handlers.

        rclpy gives each publisher two event handlers by default, and its executor walks
        every handler at every wake-up (some 300 a second here): they were 16 of
        walk_planner's 45 wait-set entities. A subscriber with incompatible QoS is still
        reported on its own side (rclpy and rclcpp warn there); the nodes' subscriptions
        keep their handlers.

        :param msg_type: the message type.
        :param topic: the topic.
        :param qos_profile: its QoS.
        :param callback_group: as rclpy's.
        :param event_callbacks: as rclpy's; None for none at all (not rclpy's defaults).
        :param qos_overriding_options: as rclpy's.
        :param publisher_class: as rclpy's.
        :return: the publisher.
        """
        return super().create_publisher(
            msg_type, topic, qos_profile, callback_group=callback_group,
            event_callbacks=(event_callbacks if event_callbacks is not None
                             else PublisherEventCallbacks(use_default_callbacks=False)),
            qos_overriding_options=qos_overriding_options, publisher_class=publisher_class)

    def manage(self, timers: list[Timer], autostart: bool) -> None:
        """
        Put the work timers under the lifecycle; come up active when ``autostart``.

        :param timers: the timers that run only while active.
        :param autostart: configure and activate now.
        """
        self._work_timers = timers
        for timer in timers:
            timer.cancel()
        if autostart:
            self.trigger_configure()
            self.trigger_activate()

    def busy(self) -> str | None:
        """Return why the node may not deactivate now (the robot steps), or None."""
        return None

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Configure: everything was built and validated with the node."""
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Activate: start the work timers."""
        self.resume()
        for timer in self._work_timers:
            timer.reset()
        self.get_logger().info('active')
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Deactivate: stop the work timers, unless the robot steps."""
        reason = self.busy()
        if reason is not None:
            self.get_logger().warning(f'deactivation refused: {reason}')
            return TransitionCallbackReturn.FAILURE
        for timer in self._work_timers:
            timer.cancel()
        self.get_logger().info('inactive: nothing commanded until activated')
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Clean up: nothing to release (the node keeps what it built)."""
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Shut down: stop the work timers whatever the robot does."""
        for timer in self._work_timers:
            timer.cancel()
        return TransitionCallbackReturn.SUCCESS

    def resume(self) -> None:
        """Prepare to run again after an inactive time (a subclass's hook)."""

    def destroy_node(self) -> None:
        """Destroy the node and break the reference cycles rclpy's lifecycle leaves."""
        super().destroy_node()
        # The lifecycle services hold methods bound to the node: a cycle the garbage
        # collector frees later, possibly in a forked child (a test runner's worker), where
        # freeing the rcl handles crashes. Broken here, the node is freed at once.
        for name in _LIFECYCLE_ATTRIBUTES:
            if hasattr(self, name):
                setattr(self, name, None)
        self._work_timers = []

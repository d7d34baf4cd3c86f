"""
``bag_record`` and ``bag_replay``: record and play MCAP bags on machines without rosbag2.

``ros2 run mpc_walking bag_record -o walk.mcap cmd_vel joint_states`` records until Ctrl-C;
``ros2 run mpc_walking bag_replay walk.mcap [--rate 2] [--clock [HZ]] [--topics /cmd_vel]``
publishes with the recorded timing (``--clock`` also publishes /clock from the bag's time at
1 kHz, for nodes on ``use_sim_time``; ``--fast`` does not wait between messages). Topics are
stored with their absolute names, as rosbag2 stores them; either form selects them.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import time
from typing import Any

from builtin_interfaces.msg import Time
from mpc_walking.bag.mcap_bag import (
    absolute,
    bag_topics,
    BagError,
    BagWriter,
    message_class,
    read_bag,
)
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.utilities import try_shutdown
from rosgraph_msgs.msg import Clock

CLOCK_RATE = 1000.0
"""Default rate of ``bag_replay --clock`` [Hz]: faster than leg_ik's 200 Hz servo loop."""


def _record(node: Node, out: Path, topics: list[str], discovery: float) -> int:
    deadline = time.monotonic() + discovery
    types: dict[str, str] = {}
    while time.monotonic() < deadline and len(types) < len(topics):
        for name, type_names in node.get_topic_names_and_types():
            if name.lstrip('/') in [t.lstrip('/') for t in topics] and type_names:
                types[name] = type_names[0]
        rclpy.spin_once(node, timeout_sec=0.1)
    missing = [t for t in topics if '/' + t.lstrip('/') not in types]
    if missing:
        node.get_logger().error(f'no publisher found for {missing} in {discovery:g} s')
        return 2
    writer = BagWriter(out)
    for topic, name in types.items():
        info = node.get_publishers_info_by_topic(topic)
        profile = info[0].qos_profile if info else QoSProfile(depth=10)
        qos = QoSProfile(depth=max(profile.depth, 10), reliability=profile.reliability)
        writer.add_topic(topic, name, profile)

        def store(msg: Any, topic: str = topic) -> None:
            writer.write(topic, msg, node.get_clock().now().nanoseconds)
        node.create_subscription(message_class(name), topic, store, qos)
    node.get_logger().info(f'recording {sorted(types)} to {out}; Ctrl-C to stop')
    try:
        rclpy.spin(node)
    finally:
        writer.close()
    return 0


def record_main(argv: list[str] | None = None) -> int:
    """
    Record topics to an MCAP bag until interrupted.

    :param argv: command-line arguments.
    :return: exit code.
    """
    args_in = sys.argv[1:] if argv is None else argv
    ros_args = rclpy.utilities.remove_ros_args(['bag_record', *args_in])[1:]
    parser = argparse.ArgumentParser(prog='bag_record', description='Record topics to MCAP.')
    parser.add_argument('topics', nargs='+', help='topics to record')
    parser.add_argument('-o', '--output', type=Path, required=True, help='the .mcap file')
    parser.add_argument('--discovery', type=float, default=5.0,
                        help='how long to wait for the topics to appear [s]')
    args = parser.parse_args(ros_args)
    rclpy.init(args=['bag_record', *args_in])
    node = rclpy.create_node('bag_record')
    try:
        return _record(node, args.output, args.topics, args.discovery)
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        node.destroy_node()
        try_shutdown()


def _clock_msg(nanoseconds: int) -> Clock:
    return Clock(clock=Time(sec=nanoseconds // 10**9, nanosec=nanoseconds % 10**9))


def replay(node: Node, path: Path, topics: list[str] | None, rate: float,
           clock_rate: float | None, fast: bool) -> int:
    """
    Publish a bag's messages with their recorded timing.

    :param node: the node to publish from.
    :param path: the bag.
    :param topics: topics to play, with or without the leading slash (all when None).
    :param rate: playback speed factor.
    :param clock_rate: publish /clock with the bag's time at this rate (and with every
        message), or None [Hz]. Nodes on sim time run their timers on it, so it must be
        faster than the fastest of them (leg_ik: 200 Hz).
    :param fast: do not wait between messages.
    :return: the number of messages published.
    """
    available = bag_topics(path)
    chosen = list(available) if topics is None else [absolute(t) for t in topics]
    publishers = {t: node.create_publisher(message_class(available[t]), t,
                                           QoSProfile(depth=100,
                                                      reliability=ReliabilityPolicy.RELIABLE))
                  for t in chosen if t in available}
    clock_pub = node.create_publisher(Clock, '/clock', 10) if clock_rate else None
    time.sleep(0.5)  # let subscribers match
    start_wall, start_bag, count = time.monotonic(), None, 0
    tick = 1.0 / clock_rate if clock_rate else None
    for item in read_bag(path, chosen):
        start_bag = item.log_time_ns if start_bag is None else start_bag
        due = (item.log_time_ns - start_bag) * 1e-9 / rate
        while not fast:
            elapsed = time.monotonic() - start_wall
            if elapsed >= due:
                break
            if clock_pub is not None and tick is not None:
                # The bag's time between its messages, so sim-time timers keep their rate.
                clock_pub.publish(_clock_msg(start_bag + round(elapsed * rate * 1e9)))
                time.sleep(min(tick, due - elapsed))
            else:
                time.sleep(due - elapsed)
        if clock_pub is not None:
            clock_pub.publish(_clock_msg(item.log_time_ns))
        publishers[item.topic].publish(item.message)
        count += 1
    return count


def replay_main(argv: list[str] | None = None) -> int:
    """
    Play an MCAP bag.

    :param argv: command-line arguments.
    :return: exit code (2 on a bag error).
    """
    args_in = sys.argv[1:] if argv is None else argv
    ros_args = rclpy.utilities.remove_ros_args(['bag_replay', *args_in])[1:]
    parser = argparse.ArgumentParser(prog='bag_replay', description='Play an MCAP bag.')
    parser.add_argument('bag', type=Path)
    parser.add_argument('--topics', nargs='+', help='only these topics')
    parser.add_argument('--rate', type=float, default=1.0, help='speed factor')
    parser.add_argument('--clock', type=float, nargs='?', const=CLOCK_RATE, default=None,
                        metavar='HZ', help='publish /clock from the bag (sim time) at this '
                        f'rate [Hz] (default {CLOCK_RATE:g})')
    parser.add_argument('--fast', action='store_true', help='as fast as possible')
    args = parser.parse_args(ros_args)
    if not args.rate > 0.0:
        parser.error('--rate must be > 0')
    if args.clock is not None and not 0.0 < args.clock <= 10_000.0:
        parser.error('--clock must be in (0, 10000] Hz')
    try:
        bag_topics(args.bag)
        if args.topics:
            next(read_bag(args.bag, args.topics), None)
    except BagError as error:
        print(f'bag_replay: {error}', file=sys.stderr)
        return 2
    rclpy.init(args=['bag_replay', *args_in])
    node = rclpy.create_node('bag_replay')
    try:
        count = replay(node, args.bag, args.topics, args.rate, args.clock, args.fast)
        node.get_logger().info(f'published {count} messages from {args.bag}')
        return 0
    except BagError as error:
        print(f'bag_replay: {error}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        node.destroy_node()
        try_shutdown()

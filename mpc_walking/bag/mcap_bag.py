"""
Write and read ROS 2 MCAP bags without rosbag2.

Files follow the MCAP ``ros2`` profile as rosbag2 (Jazzy's default storage) writes them:
CDR messages, ``ros2msg`` schemas with every dependency after 80 ``=`` and ``MSG: pkg/msg/Type``,
and each channel's QoS in ``offered_qos_profiles``. Messages are encoded with
mcap-ros2-support's CDR encoder (``rclpy.serialization.serialize_message`` pads some messages
with junk bytes) and decoded back into rclpy message instances.
"""

from __future__ import annotations

from dataclasses import dataclass
import importlib
from pathlib import Path
import re
import sys
from typing import Any, Iterable, Iterator

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from mcap_ros2._dynamic import serialize_dynamic
from mpc_walking.core.errors import MpcWalkingError
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message

_PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
               'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
_SEPARATOR = '=' * 80


class BagError(MpcWalkingError):
    """
    A bag cannot be written or read as asked.

    :param path: the bag file.
    :param reason: what is wrong.
    """

    def __init__(self, path: Path | str, reason: str) -> None:
        self.path = Path(path)
        self.reason = reason
        super().__init__(f'{path}: {reason}')


def type_name(message: Any) -> str:
    """
    Return a message's ROS type name.

    :param message: a message instance or class.
    :return: e.g. ``geometry_msgs/msg/Twist``.
    """
    cls = message if isinstance(message, type) else type(message)
    package = cls.__module__.split('.')[0]
    return f'{package}/msg/{cls.__name__}'


def message_class(name: str) -> type:
    """
    Return the rclpy class of a ROS type name.

    :param name: ``pkg/msg/Type`` (or ``pkg/Type``).
    :return: the message class.
    :raises BagError: when the type is not installed.
    """
    parts = name.split('/')
    package, kind, message = (parts[0], 'msg', parts[-1]) if len(parts) != 3 else parts
    try:
        return getattr(importlib.import_module(f'{package}.{kind}'), message)
    except (ImportError, AttributeError) as error:
        raise BagError(name, f'unknown message type {name!r}') from error


def _msg_file(package: str, message: str) -> Path:
    candidates = [Path(sys.prefix) / 'share' / package / 'msg' / f'{message}.msg']
    try:
        from ament_index_python.packages import get_package_share_directory

        candidates.insert(0, Path(get_package_share_directory(package)) / 'msg' / f'{message}.msg')
    except (ImportError, LookupError, OSError):
        pass
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    raise BagError(f'{package}/msg/{message}', 'no .msg definition found')


def _dependencies(package: str, text: str) -> list[str]:
    found = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        tokens = line.split()
        if len(tokens) < 2 or '=' in tokens[1]:
            continue  # a constant, NAME=value
        base = re.sub(r'<=\d+', '', re.sub(r'\[.*\]$', '', tokens[0]))
        if base in _PRIMITIVES:
            continue
        found.append(base if '/' in base else f'{package}/{base}')
    return found


def message_definition(name: str) -> str:
    """
    Return the complete ``ros2msg`` definition of a type, dependencies included.

    :param name: ``pkg/msg/Type``.
    :return: the concatenated definition, as rosbag2 stores it.
    """
    package, _, message = name.split('/')
    parts = [_msg_file(package, message).read_text().rstrip('\n')]
    seen, queue = {name}, _dependencies(package, parts[0])
    while queue:
        dependency = queue.pop(0)
        dep_package, dep_message = dependency.split('/')[0], dependency.split('/')[-1]
        full = f'{dep_package}/msg/{dep_message}'
        if full in seen:
            continue
        seen.add(full)
        text = _msg_file(dep_package, dep_message).read_text().rstrip('\n')
        parts.append(f'{_SEPARATOR}\nMSG: {full}\n{text}')
        queue.extend(_dependencies(dep_package, text))
    return '\n'.join(parts) + '\n'


def qos_metadata(profile: QoSProfile) -> str:
    """
    Return the ``offered_qos_profiles`` YAML of one publisher, as rosbag2 writes it.

    :param profile: the publisher's QoS.
    :return: a YAML list with one profile.
    """
    forever = '{sec: 2147483647, nsec: 4294967295}'
    return (f'- history: {int(profile.history)}\n  depth: {profile.depth}\n'
            f'  reliability: {int(profile.reliability)}\n'
            f'  durability: {int(profile.durability)}\n  deadline: {forever}\n'
            f'  lifespan: {forever}\n  liveliness: {int(profile.liveliness)}\n'
            f'  liveliness_lease_duration: {forever}\n'
            '  avoid_ros_namespace_conventions: false')


def _encodable(value: Any) -> Any:
    """Return a message as nested dicts the CDR encoder takes (bytes as integers)."""
    if hasattr(value, 'get_fields_and_field_types'):
        return {name: _encodable(getattr(value, name))
                for name in value.get_fields_and_field_types()}
    if isinstance(value, bytes):
        return value[0] if len(value) == 1 else list(value)
    if isinstance(value, (list, tuple)):
        return [_encodable(v) for v in value]
    if hasattr(value, 'tolist'):  # numpy arrays and array.array of fixed-size fields
        return value.tolist()
    return value


class BagWriter:
    """
    Write messages to an MCAP bag; use as a context manager.

    :param path: output file (created, parents too).
    """

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = self.path.open('wb')
        self._writer = McapWriter(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile='ros2', library='mpc_walking')
        self._channels: dict[str, tuple[int, Any]] = {}
        self._schemas: dict[str, tuple[int, Any]] = {}

    def add_topic(self, topic: str, name: str, qos: QoSProfile) -> None:
        """
        Declare a topic (done implicitly by :meth:`write` with the default QoS).

        :param topic: topic name.
        :param name: its type, ``pkg/msg/Type``.
        :param qos: the QoS it is offered with.
        """
        topic = absolute(topic)
        if name not in self._schemas:
            text = message_definition(name)
            schema_id = self._writer.register_schema(name, 'ros2msg', text.encode())
            self._schemas[name] = (schema_id, serialize_dynamic(name, text)[name])
        schema_id, encoder = self._schemas[name]
        channel = self._writer.register_channel(topic, 'cdr', schema_id,
                                                {'offered_qos_profiles': qos_metadata(qos)})
        self._channels[topic] = (channel, encoder)

    def write(self, topic: str, message: Any, log_time_ns: int,
              qos: QoSProfile | None = None) -> None:
        """
        Append one message.

        :param topic: topic name.
        :param message: an rclpy message.
        :param log_time_ns: receive time [ns].
        :param qos: the topic's QoS, used when the topic is new (default: reliable, 10).
        """
        topic = absolute(topic)
        if topic not in self._channels:
            self.add_topic(topic, type_name(message), qos or QoSProfile(depth=10))
        channel, encoder = self._channels[topic]
        self._writer.add_message(channel, log_time=log_time_ns, data=encoder(_encodable(message)),
                                 publish_time=log_time_ns)

    def close(self) -> None:
        """Finish the file (summary and footer)."""
        if not self._file.closed:
            self._writer.finish()
            self._file.close()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass(frozen=True)
class BagMessage:
    """
    One message read back.

    :param topic: topic name.
    :param type_name: ``pkg/msg/Type``.
    :param log_time_ns: receive time [ns].
    :param message: the decoded rclpy message.
    :param data: its CDR bytes as stored.
    """

    topic: str
    type_name: str
    log_time_ns: int
    message: Any
    data: bytes


def absolute(topic: str) -> str:
    """
    Return a topic name with its leading slash, as rosbag2 stores it.

    :param topic: ``cmd_vel`` or ``/cmd_vel``.
    :return: ``/cmd_vel``.
    """
    return '/' + topic.lstrip('/')


def bag_topics(path: Path | str) -> dict[str, str]:
    """
    Return the topics of a bag and their types.

    :param path: the bag.
    :return: topic -> type name.
    :raises BagError: for a missing or unreadable file.
    """
    try:
        summary = _reader(path).get_summary()
    except (McapError, ValueError, EOFError) as error:
        raise BagError(path, f'truncated or corrupt: {type(error).__name__} {error}') from error
    if summary is None:
        raise BagError(path, 'no summary: the file is truncated or not finished')
    # Absolute names, whatever the bag stores (older bags of this package stored relative ones).
    return {absolute(c.topic): summary.schemas[c.schema_id].name
            for c in summary.channels.values()}


def _reader(path: Path | str) -> Any:
    path = Path(path)
    if not path.is_file():
        raise BagError(path, 'no such file')
    try:
        return make_reader(path.open('rb'))
    except (McapError, ValueError) as error:
        raise BagError(path, f'not an MCAP file: {error}') from error


def read_bag(path: Path | str, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
    """
    Yield a bag's messages in log-time order.

    :param path: the bag.
    :param topics: only these topics, with or without the leading slash (all when None).
    :return: the messages, their topics absolute.
    :raises BagError: missing or truncated file, unknown type, or a topic not in the bag.
    """
    available = bag_topics(path)
    wanted = None if topics is None else {absolute(t) for t in topics}
    if wanted is not None:
        missing = sorted(wanted - set(available))
        if missing:
            raise BagError(path, f'topics not in the bag: {missing}; it has {sorted(available)}')
    classes = {topic: message_class(name) for topic, name in available.items()}
    try:
        for schema, channel, record in _reader(path).iter_messages(log_time_order=True):
            topic = absolute(channel.topic)
            if wanted is None or topic in wanted:
                message = deserialize_message(record.data, classes[topic])
                yield BagMessage(topic, schema.name, record.log_time, message, record.data)
    except McapError as error:
        raise BagError(path, f'unreadable: {error}') from error

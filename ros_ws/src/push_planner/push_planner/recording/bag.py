"""A rosbag2 directory with MCAP storage, written and read without ROS (mcap, mcap-ros2-support).

    <dir>/metadata.yaml      rosbag2's index of the bag (version 5: read by `ros2 bag info`)
    <dir>/<dir>_0.mcap       one MCAP file, profile "ros2": per topic a `ros2msg` schema with the
                             full message definition and a `cdr` channel; messages as serialized
"""
from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.reader import make_reader
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import Writer

from push_planner.recording.msgdefs import message_definition

METADATA_VERSION = 5


@dataclass
class Topic:
    name: str
    type: str               # 'pkg/msg/Type'
    qos: str = ''           # rosbag2's offered_qos_profiles (YAML text)


class BagWriter:
    """Writes serialized messages into a new bag directory; `close()` writes metadata.yaml."""

    def __init__(self, path, definition=message_definition):
        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(f'{self.path} exists already: choose a new bag directory')
        self.path.mkdir(parents=True)
        self._file_name = f'{self.path.name}_0.mcap'
        self._stream = open(self.path / self._file_name, 'wb')
        self._writer = Writer(self._stream)
        self._writer.start(profile='ros2', library='push_planner record')
        self._definition = definition
        self._channels: dict[str, int] = {}
        self.topics: dict[str, Topic] = {}
        self.counts: Counter = Counter()
        self._first = self._last = None

    def add_topic(self, topic: Topic) -> None:
        """Registers a topic's schema (its full definition) and channel; once per topic."""
        if topic.name in self._channels:
            return
        schema = self._writer.register_schema(
            topic.type, SchemaEncoding.ROS2, self._definition(topic.type).encode())
        self._channels[topic.name] = self._writer.register_channel(
            topic.name, MessageEncoding.CDR, schema, {'offered_qos_profiles': topic.qos})
        self.topics[topic.name] = topic

    def write(self, topic: str, data: bytes, log_time_ns: int | None = None) -> None:
        """One serialized (CDR) message on a registered topic, received at `log_time_ns`."""
        stamp = time.time_ns() if log_time_ns is None else int(log_time_ns)
        self._writer.add_message(self._channels[topic], stamp, bytes(data), stamp,
                                 self.counts[topic])
        self.counts[topic] += 1
        self._first = stamp if self._first is None else min(self._first, stamp)
        self._last = stamp if self._last is None else max(self._last, stamp)

    def close(self) -> None:
        self._writer.finish()
        self._stream.close()
        (self.path / 'metadata.yaml').write_text(yaml.safe_dump(self.metadata(), sort_keys=False))

    def metadata(self) -> dict:
        start = self._first or 0
        duration = (self._last - self._first) if self._first is not None else 0
        total = sum(self.counts.values())
        return {'rosbag2_bagfile_information': {
            'version': METADATA_VERSION,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': total,
            'topics_with_message_count': [
                {'topic_metadata': {'name': t.name, 'type': t.type, 'serialization_format': 'cdr',
                                    'offered_qos_profiles': t.qos},
                 'message_count': self.counts[t.name]} for t in self.topics.values()],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self._file_name],
            'files': [{'path': self._file_name, 'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration}, 'message_count': total}],
        }}

    def __enter__(self):
        return self

    def __exit__(self, *_exc):
        self.close()


def mcap_path(bag) -> Path:
    """The MCAP file of a bag directory (or the file itself)."""
    bag = Path(bag)
    if bag.is_file():
        return bag
    files = sorted(bag.glob('*.mcap'))
    if not files:
        raise FileNotFoundError(f'no .mcap file in {bag}')
    return files[0]


@dataclass
class BagMessage:
    topic: str
    type: str
    log_time_ns: int
    data: bytes             # serialized (CDR)


def read_messages(bag, topics=None):
    """Every message of a bag in log-time order (optionally only `topics`), still serialized."""
    with open(mcap_path(bag), 'rb') as stream:
        for schema, channel, message in make_reader(stream).iter_messages(topics=topics):
            yield BagMessage(channel.topic, schema.name, message.log_time, message.data)


def read_decoded(bag, topics=None):
    """(topic, type, log_time_ns, message) with messages decoded from the stored definitions."""
    from mcap_ros2.decoder import DecoderFactory
    with open(mcap_path(bag), 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(topics=topics):
            yield channel.topic, schema.name, message.log_time, decoded


def summary(bag) -> dict[str, tuple[str, int]]:
    """{topic: (type, message count)} from the MCAP file's own statistics."""
    with open(mcap_path(bag), 'rb') as stream:
        info = make_reader(stream).get_summary()
    counts = info.statistics.channel_message_counts
    return {ch.topic: (info.schemas[ch.schema_id].name, counts.get(ch.id, 0))
            for ch in info.channels.values()}


def bag_topics(bag) -> list[Topic]:
    """The topics of a bag (name, type, offered QoS text), from the MCAP summary."""
    with open(mcap_path(bag), 'rb') as stream:
        info = make_reader(stream).get_summary()
    return [Topic(ch.topic, info.schemas[ch.schema_id].name, ch.metadata.get('offered_qos_profiles', ''))
            for ch in info.channels.values()]

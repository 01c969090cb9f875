"""Read a file the view saved (`view --save FILE`): every message decoded, protobuf and JSON alike."""
from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass

from mcap.reader import make_reader

from push_planner.view.proto import Schemas


@dataclass
class ViewMessage:
    topic: str
    schema: str              # 'foxglove.SceneUpdate', 'push_view.Errors', ...
    log_time_ns: int
    data: dict


def read_view(path, topics=None) -> list[ViewMessage]:
    """The file's messages in log-time order (optionally only `topics`), decoded to dicts."""
    decoders: dict[int, Schemas] = {}
    out = []
    with open(path, 'rb') as stream:
        for schema, channel, message in make_reader(stream).iter_messages(topics=topics):
            if channel.message_encoding == 'json':
                data = json.loads(message.data)
            elif channel.message_encoding == 'protobuf':
                if schema.id not in decoders:
                    decoders[schema.id] = Schemas(schema.data)
                data = decoders[schema.id].decode(schema.name, message.data)
            else:
                raise ValueError(f'{channel.topic}: unknown message encoding {channel.message_encoding!r}')
            out.append(ViewMessage(channel.topic, schema.name if schema else '', message.log_time, data))
    return out


def counts(path) -> Counter:
    """Messages per channel, from the file's own statistics."""
    with open(path, 'rb') as stream:
        summary = make_reader(stream).get_summary()
    return Counter({summary.channels[i].topic: n
                    for i, n in summary.statistics.channel_message_counts.items()})


def final_scene(messages) -> dict[str, dict]:
    """The entities shown at the end: every SceneUpdate applied in order (id -> entity dict)."""
    shown: dict[str, dict] = {}
    for m in messages:
        if m.schema != 'foxglove.SceneUpdate':
            continue
        for d in m.data['deletions']:
            if d['type'] == 1:                                   # All
                shown.clear()
            else:
                shown.pop(d['id'], None)
        for e in m.data['entities']:
            shown[e['id']] = e
    return shown

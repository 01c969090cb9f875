"""Messages <-> YAML the way ros2cli writes and reads them (rosidl_runtime_py's conventions)."""
import importlib
import sys
from collections import OrderedDict

import yaml

TRUNCATE_LENGTH = 128   # ros2 topic echo's default truncation of long arrays and strings


def message_class(type_name: str):
    """`pkg/msg/Name` or `pkg/Name` -> the generated Python class; ValueError if unknown."""
    parts = type_name.strip('/').split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or not all(parts):
        raise ValueError(f"the passed message type '{type_name}' is invalid")
    package, kind, name = parts
    try:
        return getattr(importlib.import_module(f'{package}.{kind}'), name)
    except (ImportError, AttributeError):
        raise ValueError(f"the passed message type '{type_name}' is invalid") from None


def is_message(value) -> bool:
    return hasattr(value, 'get_fields_and_field_types')


def to_plain(value, truncate_length=None):
    """A message (or field value) as nested OrderedDicts, lists and scalars."""
    if is_message(value):
        return OrderedDict((name, to_plain(getattr(value, name), truncate_length))
                           for name in value.get_fields_and_field_types())
    if isinstance(value, (bytes, str)):
        if truncate_length is not None and len(value) > truncate_length:
            return value[:truncate_length] + ('...' if isinstance(value, str) else b'...')
        return value
    if hasattr(value, '__len__') and not isinstance(value, dict):
        items = list(value)
        if truncate_length is not None and len(items) > truncate_length:
            return [to_plain(v, truncate_length) for v in items[:truncate_length]] + ['...']
        return [to_plain(v, truncate_length) for v in items]
    if hasattr(value, 'item'):          # numpy scalars from array fields
        return value.item()
    return value


def _represent_ordereddict(dumper, data):
    return dumper.represent_mapping('tag:yaml.org,2002:map', data.items())


yaml.add_representer(OrderedDict, _represent_ordereddict)


def to_yaml(value, truncate_length=TRUNCATE_LENGTH) -> str:
    return yaml.dump(to_plain(value, truncate_length), allow_unicode=True, width=sys.maxsize,
                     default_flow_style=False)


def _now(clock):
    return clock().now().to_msg()


def set_fields(msg, values, clock=None):
    """Fill `msg` from a dict as `ros2 topic pub` does; `stamp: now` and `header: auto` are allowed."""
    if values is None:
        return msg
    if not isinstance(values, dict):
        raise ValueError(f'expected a mapping of fields for {type(msg).__name__}, got {values!r}')
    fields = msg.get_fields_and_field_types()
    for name, value in values.items():
        if name not in fields:
            raise ValueError(f"{type(msg).__name__} has no field '{name}' (fields: {', '.join(fields)})")
        current = getattr(msg, name)
        if is_message(current):
            if value == 'now' and type(current).__name__ == 'Time' and clock:
                setattr(msg, name, _now(clock))
            elif value == 'auto' and type(current).__name__ == 'Header' and clock:
                current.stamp = _now(clock)
            else:
                set_fields(current, value, clock)
        elif fields[name].startswith('sequence<') and '/' in fields[name]:
            item_type = fields[name][len('sequence<'):].split(',')[0].rstrip('>')
            cls = message_class(item_type)
            setattr(msg, name, [set_fields(cls(), v, clock) for v in value])
        else:
            if isinstance(current, float) and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            try:
                setattr(msg, name, value)
            except (AssertionError, TypeError, ValueError) as error:
                raise ValueError(f"bad value for field '{name}' ({fields[name]}): {value!r}") from error
    return msg

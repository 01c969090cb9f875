"""Full ROS 2 message definitions (`ros2msg`, as rosbag2 stores them in MCAP schemas), ROS-free.

The text of a type is its installed `share/<pkg>/msg/<Type>.msg`, followed by every message type it
uses, depth first, each once, under a line of 80 '=' and `MSG: <pkg>/<Type>`.
"""
from __future__ import annotations

import importlib
import os
import re
from pathlib import Path

PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
              'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
SEPARATOR = '=' * 80
_FIELD = re.compile(r'^\s*([A-Za-z][\w/]*)(?:<=\d+)?(?:\[[^\]]*\])?\s+\w+\s*(=)?')


def share_dirs() -> list[Path]:
    """`<prefix>/share` of every prefix on AMENT_PREFIX_PATH, in order."""
    return [Path(p) / 'share' for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]


def message_class(type_name: str):
    """'pkg/msg/Type' -> the generated Python class (ImportError, AttributeError if none)."""
    package, name = split_type(type_name)
    return getattr(importlib.import_module(f'{package}.msg'), name)


def split_type(type_name: str) -> tuple[str, str]:
    """'geometry_msgs/msg/Point' or 'geometry_msgs/Point' -> ('geometry_msgs', 'Point')."""
    parts = type_name.split('/')
    if len(parts) == 3 and parts[1] == 'msg':
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise ValueError(f"'{type_name}' is not a message type name (pkg/msg/Type)")


def msg_file(package: str, name: str, dirs: list[Path]) -> Path:
    for share in dirs:
        path = share / package / 'msg' / f'{name}.msg'
        if path.is_file():
            return path
    raise FileNotFoundError(f'no {package}/msg/{name}.msg under {", ".join(map(str, dirs)) or "[]"}')


def field_types(text: str, package: str) -> list[str]:
    """The message types ('pkg/Type') of the fields of a .msg text, in order (constants skipped)."""
    out = []
    for line in text.splitlines():
        match = _FIELD.match(line.split('#', 1)[0])
        if not match or match.group(2) or match.group(1) in PRIMITIVES:
            continue
        base = 'std_msgs/Header' if match.group(1) == 'Header' else match.group(1)
        out.append(base if '/' in base else f'{package}/{base}')
    return out


def message_definition(type_name: str, dirs: list[Path] | None = None) -> str:
    """The concatenated definition of `type_name` and every message type it depends on."""
    dirs = share_dirs() if dirs is None else dirs
    package, name = split_type(type_name)
    main = msg_file(package, name, dirs).read_text()
    parts, seen = [main.rstrip('\n')], {f'{package}/{name}'}

    def visit(text: str, pkg: str) -> None:
        for dep in field_types(text, pkg):
            dep_pkg, dep_name = split_type(dep)
            key = f'{dep_pkg}/{dep_name}'
            if key in seen:
                continue
            seen.add(key)
            dep_text = msg_file(dep_pkg, dep_name, dirs).read_text()
            parts.append(f'{SEPARATOR}\nMSG: {key}\n{dep_text.rstrip(chr(10))}')
            visit(dep_text, dep_pkg)

    visit(main, package)
    return '\n'.join(parts) + '\n'

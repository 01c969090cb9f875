"""Decode protobuf messages with nothing but the schema an MCAP file stores (a FileDescriptorSet).

The Foxglove SDK writes its well-known messages as protobuf; reading them back needs no protobuf
library: the descriptor set is itself protobuf, read with the same wire-format parser. Messages
become dicts by field name, with proto3 defaults for absent fields (0, '', False, [], None for a
message) and enums as their numbers.
"""
from __future__ import annotations

import struct

VARINT, FIXED64, LENGTH, FIXED32 = 0, 1, 2, 5
DOUBLE, FLOAT, MESSAGE, BYTES, STRING, BOOL, ENUM = 1, 2, 11, 12, 9, 8, 14
SINT32, SINT64, FIXED32_T, FIXED64_T, SFIXED32, SFIXED64 = 17, 18, 7, 6, 15, 16
REPEATED = 3
_DEFAULTS = {DOUBLE: 0.0, FLOAT: 0.0, STRING: '', BYTES: b'', BOOL: False}


def _varint(data: bytes, i: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        byte = data[i]
        i += 1
        value |= (byte & 0x7F) << shift
        if byte < 0x80:
            return value, i
        shift += 7


def fields(data: bytes):
    """(field number, wire type, raw value) of every field on the wire, in order."""
    i = 0
    while i < len(data):
        key, i = _varint(data, i)
        number, wire = key >> 3, key & 7
        if wire == VARINT:
            value, i = _varint(data, i)
        elif wire == FIXED64:
            value, i = data[i:i + 8], i + 8
        elif wire == LENGTH:
            size, i = _varint(data, i)
            value, i = data[i:i + size], i + size
        elif wire == FIXED32:
            value, i = data[i:i + 4], i + 4
        else:
            raise ValueError(f'unsupported protobuf wire type {wire} (field {number})')
        yield number, wire, value


def _signed(value: int, bits: int = 64) -> int:
    return value - (1 << bits) if value >= 1 << (bits - 1) else value


def _scalar(kind: int, wire: int, raw):
    if kind == DOUBLE:
        return struct.unpack('<d', raw)[0]
    if kind == FLOAT:
        return struct.unpack('<f', raw)[0]
    if kind in (FIXED32_T, SFIXED32):
        return struct.unpack('<I' if kind == FIXED32_T else '<i', raw)[0]
    if kind in (FIXED64_T, SFIXED64):
        return struct.unpack('<Q' if kind == FIXED64_T else '<q', raw)[0]
    if kind == BOOL:
        return bool(raw)
    if kind == STRING:
        return bytes(raw).decode('utf-8')
    if kind == BYTES:
        return bytes(raw)
    if kind in (SINT32, SINT64):
        return (raw >> 1) ^ -(raw & 1)
    return _signed(raw)                      # int32, int64, uint32, uint64, enum


def _packed(kind: int, raw: bytes) -> list:
    if kind in (DOUBLE, FIXED64_T, SFIXED64):
        return [_scalar(kind, FIXED64, raw[j:j + 8]) for j in range(0, len(raw), 8)]
    if kind in (FLOAT, FIXED32_T, SFIXED32):
        return [_scalar(kind, FIXED32, raw[j:j + 4]) for j in range(0, len(raw), 4)]
    out, i = [], 0
    while i < len(raw):
        value, i = _varint(raw, i)
        out.append(_scalar(kind, VARINT, value))
    return out


class Schemas:
    """The message types of one FileDescriptorSet: `decode(type_name, data)` -> dict."""

    def __init__(self, descriptor_set: bytes):
        self.types: dict[str, dict[int, tuple[str, int, int, str]]] = {}
        for number, _, raw in fields(descriptor_set):
            if number == 1:                                   # FileDescriptorSet.file
                self._file(raw)

    def _file(self, data: bytes) -> None:
        package = ''.join(bytes(v).decode() for n, _, v in fields(data) if n == 2)
        for number, _, raw in fields(data):
            if number == 4:                                   # FileDescriptorProto.message_type
                self._message(raw, package)

    def _message(self, data: bytes, scope: str) -> None:
        name = next(bytes(v).decode() for n, _, v in fields(data) if n == 1)
        full = f'{scope}.{name}' if scope else name
        table = self.types.setdefault(full, {})
        for number, _, raw in fields(data):
            if number == 2:                                   # DescriptorProto.field
                f = {n: v for n, _, v in fields(raw)}
                table[f[3]] = (bytes(f[1]).decode(), f.get(5, 0), f.get(4, 1),
                               bytes(f.get(6, b'')).decode().lstrip('.'))
            elif number == 3:                                 # DescriptorProto.nested_type
                self._message(raw, full)

    def decode(self, type_name: str, data: bytes) -> dict:
        table = self.types[type_name]
        out = {name: ([] if label == REPEATED else None if kind == MESSAGE else _DEFAULTS.get(kind, 0))
               for name, kind, label, _ in table.values()}
        for number, wire, raw in fields(data):
            if number not in table:
                continue
            name, kind, label, sub = table[number]
            if kind == MESSAGE:
                value = self.decode(sub, raw)
            elif wire == LENGTH and kind not in (STRING, BYTES):
                out[name].extend(_packed(kind, raw))
                continue
            else:
                value = _scalar(kind, wire, raw)
            if label == REPEATED:
                out[name].append(value)
            else:
                out[name] = value
        return out

"""rclpy message <-> rosbags message, field by field, and the log time of CDR bytes.

The recorder writes the CDR bytes the middleware delivered as they are; a message is re-encoded
from its field values through the rosbags typestore only where those bytes are not exact CDR
(``rclpy.serialization.serialize_message`` can append junk that rosbags rejects, DEVELOPERS.md
"Pitfalls").  Both conversion directions are driven by the typestore's field definitions, so any
registered type works (std/sensor/geometry/diagnostic/rosgraph msgs and the suite's own).
"""

from __future__ import annotations

import importlib
import struct
from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys.store import Typestore

# rosbags primitive name -> numpy dtype for array fields
_DTYPES = {
    'bool': np.bool_, 'byte': np.uint8, 'char': np.uint8, 'int8': np.int8, 'uint8': np.uint8,
    'int16': np.int16, 'uint16': np.uint16, 'int32': np.int32, 'uint32': np.uint32,
    'int64': np.int64, 'uint64': np.uint64, 'float32': np.float32, 'float64': np.float64,
}


@cache
def rclpy_type(typename: str) -> type:
    """Import the rclpy message class of ``'pkg/msg/Name'``.

    Raises:
        ValueError: the name is not of the form ``pkg/msg/Name``.
        ModuleNotFoundError: the interface package is not on the Python path.
    """
    parts = typename.split('/')
    if len(parts) != 3:
        msg = f'message type {typename!r}: expected "pkg/msg/Name"'
        raise ValueError(msg)
    pkg, kind, name = parts
    cls: type = getattr(importlib.import_module(f'{pkg}.{kind}'), name)
    return cls


def typename_of(msg_or_cls: Any) -> str:
    """``'pkg/msg/Name'`` of an rclpy message instance or class."""
    cls = msg_or_cls if isinstance(msg_or_cls, type) else type(msg_or_cls)
    pkg = cls.__module__.split('.')[0]
    return f'{pkg}/msg/{cls.__name__}'


def _element_converter(store: Typestore, desc: tuple[Any, Any], to_bag: bool) -> Callable[[Any], Any]:
    kind, arg = desc
    if kind == Nodetype.NAME:
        return _converter(store, arg, to_bag)
    if arg[0] == 'byte':  # rclpy: a length-1 bytes object; rosbags: an int
        return (lambda value: value[0]) if to_bag else (lambda value: bytes([value]))
    return lambda value: value  # other BASE elements map one to one


def _field_converter(store: Typestore, desc: tuple[Any, Any], to_bag: bool) -> Callable[[Any], Any]:
    kind, arg = desc
    if kind in (Nodetype.BASE, Nodetype.NAME):
        return _element_converter(store, desc, to_bag)
    elem_desc, _length = arg
    if elem_desc[0] == Nodetype.BASE and elem_desc[1][0] in _DTYPES:
        dtype = _DTYPES[elem_desc[1][0]]
        if to_bag:
            return lambda value: np.asarray(value, dtype=dtype)
        if elem_desc[1][0] in ('byte', 'char', 'uint8'):
            return lambda value: bytes(np.asarray(value, dtype=np.uint8))
        return lambda value: np.asarray(value, dtype=dtype).tolist() if kind == Nodetype.SEQUENCE \
            else np.asarray(value, dtype=dtype)
    conv = _element_converter(store, elem_desc, to_bag)
    return lambda value: [conv(v) for v in value]


@cache
def _converter(store: Typestore, typename: str, to_bag: bool) -> Callable[[Any], Any]:
    """The field-by-field converter of ``typename``, built once per typestore and direction."""
    _consts, fields = store.fielddefs[typename]
    convs = [(name, _field_converter(store, desc, to_bag)) for name, desc in fields]
    if to_bag:
        bag_cls = store.types[typename]

        def to_bag_msg(msg: Any) -> Any:
            return bag_cls(**{name: conv(getattr(msg, name)) for name, conv in convs})

        return to_bag_msg
    ros_cls = rclpy_type(typename)

    def to_ros_msg(msg: Any) -> Any:
        out = ros_cls()
        for name, conv in convs:
            setattr(out, name, conv(getattr(msg, name)))
        return out

    return to_ros_msg


def to_bag_message(store: Typestore, msg: Any, typename: str | None = None) -> Any:
    """Convert an rclpy message to the rosbags dataclass of the same type."""
    return _converter(store, typename or typename_of(msg), to_bag=True)(msg)


def from_bag_message(store: Typestore, msg: Any, typename: str) -> Any:
    """Convert a rosbags message (as ``AnyReader.deserialize`` returns it) to an rclpy message."""
    return _converter(store, typename, to_bag=False)(msg)


def serialize(store: Typestore, msg: Any, typename: str | None = None) -> bytes:
    """CDR bytes of an rclpy message, built from its field values through ``store``."""
    name = typename or typename_of(msg)
    return bytes(store.serialize_cdr(to_bag_message(store, msg, name), name))


# Leading fields that carry a message's own time: a std_msgs/Header (its stamp comes first) or a
# rosgraph_msgs/Clock's time.  Any other type has no stamp of its own.
_STAMP_FIELDS = {('header', 'std_msgs/msg/Header'), ('clock', 'builtin_interfaces/msg/Time')}
_TIME_LE, _TIME_BE = struct.Struct('<iI'), struct.Struct('>iI')  # builtin_interfaces/Time: sec, nanosec
_COUNT_LE, _COUNT_BE = struct.Struct('<I'), struct.Struct('>I')    # a sequence's length


def _leads_with_stamp(store: Typestore, typename: str) -> bool:
    """``typename``'s first field is a header or a clock time."""
    _consts, fields = store.fielddefs[typename]
    return bool(fields) and fields[0][1][0] == Nodetype.NAME and (fields[0][0], fields[0][1][1]) in _STAMP_FIELDS


@cache
def cdr_stamp_reader(store: Typestore, typename: str) -> Callable[[bytes], int | None] | None:
    """A function giving the stamp [ns] of a CDR-encoded ``typename`` without decoding it, or None
    if the type does not start with a ``header`` (std_msgs/Header) or a ``clock`` time, or with a
    sequence of such messages.

    CDR lays a struct's first field at offset 0 of the payload, after the 4-byte encapsulation
    header (byte 1 odd: little endian); a Header starts with its stamp, builtin_interfaces/Time is
    int32 sec then uint32 nanosec, 4-byte aligned: the stamp is always bytes 4..12.  A type without
    a header of its own whose first field is a sequence of stamped messages
    (``visualization_msgs/MarkerArray``, ``tf2_msgs/TFMessage``) is stamped by its first element:
    uint32 length at bytes 4..8, that element's stamp at bytes 8..16; the function gives None for
    an empty sequence.
    """
    _consts, fields = store.fielddefs[typename]
    if not fields:
        return None
    _, (kind, arg) = fields[0]
    element = arg[0][1] if kind == Nodetype.SEQUENCE and arg[0][0] == Nodetype.NAME else None
    if _leads_with_stamp(store, typename):
        offset = 4
    elif isinstance(element, str) and _leads_with_stamp(store, element):
        offset = 8  # the first element's stamp, after the sequence length
    else:
        return None

    def stamp_ns(data: bytes) -> int | None:
        little = data[1] & 1
        if offset == 8 and not (_COUNT_LE if little else _COUNT_BE).unpack_from(data, 4)[0]:
            return None
        time: tuple[int, int] = (_TIME_LE if little else _TIME_BE).unpack_from(data, offset)
        return time[0] * 1_000_000_000 + time[1]

    return stamp_ns

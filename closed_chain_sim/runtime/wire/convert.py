"""rclpy message <-> rosbags message, field by field, and the log time of CDR bytes.

The recorder writes the CDR bytes the middleware delivered as they are; a message is re-encoded
from its field values through the rosbags typestore only where those bytes are not exact CDR
(``rclpy.serialization.serialize_message`` can append junk that rosbags rejects, DEVELOPERS.md
"Pitfalls").  Both conversion directions are driven by the typestore's field definitions, so any
registered type works (std/sensor/geometry/diagnostic/rosgraph msgs and the suite's own).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys.store import Typestore

from .cdr_plan import DTYPES, fields
from .cdr_reader import CdrReader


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
    if elem_desc[0] == Nodetype.BASE and elem_desc[1][0] in DTYPES:
        dtype = DTYPES[elem_desc[1][0]]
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
_STAMP_FIELDS = {('header', 'std_msgs/msg/Header'): ('header.stamp.sec', 'header.stamp.nanosec'),
                 ('clock', 'builtin_interfaces/msg/Time'): ('clock.sec', 'clock.nanosec')}


def _stamp_paths(store: Typestore, typename: str) -> tuple[str, str] | None:
    """The sec and nanosec paths of ``typename``'s leading stamp, or of the first element's of a
    leading sequence of stamped messages; None if it has neither."""
    first = next(iter(fields(store, typename)), None)
    if first is None or not first.message or first.length is not None:
        return None
    if not first.array:
        return _STAMP_FIELDS.get((first.name, first.kind))
    inner = _stamp_paths(store, first.kind)
    if inner is None or '[' in inner[0]:
        return None
    return f'{first.name}[0].{inner[0]}', f'{first.name}[0].{inner[1]}'


@cache
def cdr_stamp_reader(store: Typestore, typename: str) -> Callable[[bytes], int | None] | None:
    """A function giving the stamp [ns] of a CDR-encoded ``typename`` without decoding it, or None
    if the type does not start with a ``header`` (std_msgs/Header) or a ``clock`` time, or with a
    sequence of such messages.

    A type without a header of its own whose first field is a sequence of stamped messages
    (``visualization_msgs/MarkerArray``, ``tf2_msgs/TFMessage``) is stamped by its first element;
    the function gives None for an empty sequence.  The stamp is read in place by a
    :class:`~.cdr_reader.CdrReader` (its offsets from the type store's definition; either byte order).
    """
    paths = _stamp_paths(store, typename)
    if paths is None:
        return None
    read = CdrReader(store, typename, paths)

    def stamp_ns(data: bytes) -> int | None:
        time = read(data)
        return None if time is None else int(time[0]) * 1_000_000_000 + int(time[1])

    return stamp_ns

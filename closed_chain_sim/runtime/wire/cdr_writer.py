"""CDR bytes of messages whose point lists are numpy arrays, laid out by the type store's plan.

A visuals node sends a ``MarkerArray`` of a few hundred points every tick.  As rclpy or rosbags
messages each ``geometry_msgs/Point`` is a Python object (about 3 µs a point on the rclpy route,
docs/decisions/visuals-marker-cdr.md; rosbags' ``serialize_cdr`` walks them one by one too).  In CDR a sequence of a
message made of one primitive kind (``Point``: 3 float64, ``ColorRGBA``: 4 float32) is a count,
the alignment of that kind, then the elements back to back: the bytes of a C-ordered numpy array
with one row per element.  :class:`CdrWriter` serialises a rosbags message in which such a
sequence may be that array, and is otherwise rosbags' encoding field for field: the bytes equal
``store.serialize_cdr`` of the same message with the rows as messages (:func:`as_plain`), tested
for every type of the store and for random MarkerArrays (``test/runtime/test_cdr.py``).

The writer of a type is Python source generated from its plan (:mod:`.cdr_plan`), one function per
message type, each step inlined, compiled once — as rosbags compiles its own serialisers — so a
tick's MarkerArray costs no interpretation of the plan; :attr:`CdrWriter.source` shows it.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache, lru_cache
from typing import Any

import numpy as np
from rosbags.typesys.store import Typestore

from .cdr_plan import (
    COUNT,
    DTYPES,
    HEADER,
    LITTLE_ENDIAN_HEADER,
    Messages,
    Primitives,
    Run,
    Source,
    Step,
    Strings,
    fields,
    kind_size,
    pad,
    type_plan,
)

__all__ = ['CdrWriter', 'as_plain', 'cdr_writer']

Write = Callable[[Any, bytearray], None]
_PAD = {a: tuple(bytes(pad(k - HEADER, a)) for k in range(8)) for a in (1, 2, 4, 8)}  # by len(buf) mod 8
_EMPTY = tuple(p + COUNT['<'].pack(0) for p in _PAD[4])  # an empty sequence: its count 0, aligned


def _rows(value: Any, dtype: np.dtype[Any], width: int, length: int | None, path: str) -> np.ndarray:
    """``value`` (numpy rows of ``width``, or a primitive array-like with ``width`` 0) C-ordered."""
    array = np.frombuffer(value, np.uint8) if isinstance(value, bytes) else np.asarray(value)
    array = np.ascontiguousarray(array, dtype=dtype)
    if width and (array.ndim != 2 or array.shape[1] != width):
        msg = f'field {path}: numpy rows need shape (K, {width}), got {array.shape}'
        raise ValueError(msg)
    rows: np.ndarray = _items(array, length, path)
    return rows


def _items(value: Any, length: int | None, path: str) -> Any:
    if length is not None and len(value) != length:
        msg = f'field {path}: a fixed array of {length} elements, got {len(value)}'
        raise ValueError(msg)
    return value


@lru_cache(maxsize=4096)
def _string(text: str) -> bytes:
    """A CDR string after its alignment: uint32 length (NUL included), UTF-8 bytes, NUL (memoised:
    a visuals node writes the same few names every tick)."""
    data = text.encode()
    return COUNT['<'].pack(len(data) + 1) + data + b'\x00'


class _Source(Source):
    """A writer function being generated: ``msg`` and ``buf`` are its arguments.  Alignment padding
    is looked up by ``len(buf) & 7`` (the header is 4 bytes): ``PAD4[len(buf) & 7]`` aligns to 4."""

    def __init__(self) -> None:
        super().__init__({**{f'PAD{a}': _PAD[a] for a in _PAD}, 'COUNT': COUNT['<'].pack, 'EMPTY': _EMPTY,
                          'rows': _rows, 'items': _items, 'string': _string, 'ndarray': np.ndarray})

    def string(self, indent: int, expr: str) -> None:
        self.add(indent, f'buf += PAD4[len(buf) & 7] + string({expr})')

    def array(self, indent: int, expr: str, kind: str, width: int, length: int | None, path: str) -> None:
        """Primitives or numpy rows of messages (not empty): (count,) alignment of the kind, the bytes."""
        dtype = self.const(np.dtype(DTYPES[kind]).newbyteorder('<'))
        self.add(indent, f'a = rows({expr}, {dtype}, {width}, {length}, {path!r})')
        if length is None:
            self.add(indent, 'buf += PAD4[len(buf) & 7] + COUNT(len(a))')
        self.add(indent, f'buf += PAD{kind_size(kind)}[len(buf) & 7]')
        self.add(indent, 'buf += a.data')  # the array's buffer, no copy in between

    def unless_empty(self, indent: int, expr: str, length: int | None) -> int:
        """A sequence: its count alone if empty, else the lines that follow (indented once more)."""
        if length is not None:
            return indent
        self.add(indent, f'if not len({expr}):')
        self.add(indent + 1, 'buf += EMPTY[len(buf) & 7]')
        self.add(indent, 'else:')
        return indent + 1


def _emit(store: Typestore, src: _Source, plan: tuple[Step, ...], indent: int) -> None:
    """The statements writing ``msg`` by ``plan`` into ``buf``."""
    for step in plan:
        if isinstance(step, Run):
            structs = src.const(tuple(step.struct('<', k - HEADER) for k in range(8)))  # by len(buf) mod 8
            src.add(indent, f'buf += {structs}[len(buf) & 7].pack({", ".join(f"msg.{p}" for p in step.paths)})')
        elif isinstance(step, Strings):
            if step.one:
                src.string(indent, f'msg.{step.path}')
                continue
            src.add(indent, f'v = items(msg.{step.path}, {step.length}, {step.path!r})')
            if step.length is None:
                src.add(indent, 'buf += PAD4[len(buf) & 7] + COUNT(len(v))')
            src.add(indent, 'for s in v:')
            src.string(indent + 1, 's')
        elif isinstance(step, Primitives):
            inner = src.unless_empty(indent, f'msg.{step.path}', step.length)
            src.array(inner, f'msg.{step.path}', step.kind, 0, step.length, step.path)
        else:
            _emit_messages(store, src, step, indent)


def _emit_messages(store: Typestore, src: _Source, step: Messages, indent: int) -> None:
    element = src.const(writer_function(store, step.typename))
    src.add(indent, f'v = msg.{step.path}')
    inner = src.unless_empty(indent, 'v', step.length)
    if step.width:  # numpy rows, else the messages one by one
        src.add(inner, 'if isinstance(v, ndarray):')
        src.array(inner + 1, 'v', step.kind, step.width, step.length, step.path)
        src.add(inner, 'else:')
        inner += 1
    src.add(inner, f'v = items(v, {step.length}, {step.path!r})')
    if step.length is None:
        src.add(inner, 'buf += PAD4[len(buf) & 7] + COUNT(len(v))')
    src.add(inner, 'for m in v:')
    src.add(inner + 1, f'{element}(m, buf)')


@cache
def writer_function(store: Typestore, typename: str) -> Write:
    """The compiled ``write(msg, buf)`` of ``typename``: appends the message's CDR to ``buf``
    (which holds the 4-byte encapsulation header and whatever precedes the message)."""
    src = _Source()
    src.add(0, f'def write(msg, buf):  # {typename}')
    _emit(store, src, type_plan(store, typename), 1)
    write: Write = src.compile(f'CDR writer of {typename}')
    return write


class CdrWriter:
    """CDR bytes (little endian, as rmw_fastrtps sends them here) of messages of one type.

    The message is a rosbags message of ``store`` (as ``store.types[typename](...)`` builds it, or
    any object with the same attribute paths); a sequence or fixed array of a message made of one
    primitive kind may instead be a numpy array of shape (K, fields), its rows the elements'
    fields in definition order.

    Raises (on call):
        ValueError: a fixed array of the wrong length, numpy rows of the wrong width (field named).
    """

    def __init__(self, store: Typestore, typename: str) -> None:
        self.typename = typename
        self.write = writer_function(store, typename)

    @property
    def source(self) -> str:
        """The generated writer function of the type (Python source)."""
        return self.write.__doc__ or ''

    def __call__(self, msg: Any) -> bytes:
        """The serialised message, encapsulation header first."""
        buf = bytearray(LITTLE_ENDIAN_HEADER)
        self.write(msg, buf)
        return bytes(buf)


@cache
def cdr_writer(store: Typestore, typename: str) -> CdrWriter:
    """The (cached) :class:`CdrWriter` of ``typename``."""
    return CdrWriter(store, typename)


def as_plain(store: Typestore, typename: str, msg: Any) -> Any:
    """``msg`` with every sequence given as numpy rows turned into a list of messages: rosbags' own
    form, which ``store.serialize_cdr`` and ``convert.from_bag_message`` take (the readable route)."""
    values: dict[str, Any] = {}
    for f in fields(store, typename):
        value = getattr(msg, f.name)
        if f.message and not f.array:
            value = as_plain(store, f.kind, value)
        elif f.message:
            element, names = store.types[f.kind], [e.name for e in fields(store, f.kind)]
            value = [element(**dict(zip(names, row.tolist(), strict=True))) for row in value] \
                if isinstance(value, np.ndarray) else [as_plain(store, f.kind, item) for item in value]
        values[f.name] = value
    return store.types[typename](**values)

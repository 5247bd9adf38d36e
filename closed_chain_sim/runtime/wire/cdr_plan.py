"""The CDR layout of a message type, compiled from the rosbags type store (no byte offsets by hand).

ROS 2 messages travel as CDR, as rmw_fastrtps writes them (XCDR1): a 4-byte encapsulation header
(``00 01``: little endian, ``00 00``: big endian; two option bytes), then the fields in their
definition order, nested messages inline, every primitive aligned to its size (at most 8) counted
from the end of the header; a string is a uint32 length (its NUL included), the UTF-8 bytes and
the NUL; a sequence is a uint32 count and the elements, a fixed array the elements alone; no
padding after the last field.  rosbags' ``serialize_cdr`` / ``deserialize_cdr`` implement that in
full (the suite's plain serialisers, :mod:`.convert`).

A *plan* is that layout for one type, derived once from ``store.fielddefs``: the leaves in order,
consecutive fixed-size primitives (across nested messages) grouped into a :class:`Run` packed by one
``struct.Struct`` per byte order and start offset modulo 8, and a step of its own for each string,
primitive array or sequence, and array or sequence of messages.  :mod:`.cdr_writer` and
:mod:`.cdr_reader` follow it on the graph's hot paths.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from typing import Any, cast

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys.store import Typestore

__all__ = ['COUNT', 'DTYPES', 'HEADER', 'LITTLE_ENDIAN_HEADER', 'Field', 'Messages', 'Primitives', 'Run', 'Source',
           'Step', 'Strings', 'fields', 'kind_size', 'pad', 'type_plan']

#: rosbags primitive name -> numpy dtype of its arrays (rosbags' own mapping: byte and char are uint8;
#: a single byte is an int8 there, a char a uint8)
DTYPES: dict[str, type[np.generic]] = {
    'bool': np.bool_, 'byte': np.uint8, 'char': np.uint8, 'int8': np.int8, 'uint8': np.uint8,
    'int16': np.int16, 'uint16': np.uint16, 'int32': np.int32, 'uint32': np.uint32,
    'int64': np.int64, 'uint64': np.uint64, 'float32': np.float32, 'float64': np.float64,
}
_CODES = {'bool': '?', 'byte': 'b', 'char': 'B', 'int8': 'b', 'uint8': 'B', 'int16': 'h', 'uint16': 'H',
          'int32': 'i', 'uint32': 'I', 'int64': 'q', 'uint64': 'Q', 'float32': 'f', 'float64': 'd'}
HEADER = 4                                   # bytes before the payload; alignment counts from its end
LITTLE_ENDIAN_HEADER = b'\x00\x01\x00\x00'   # CDR_LE, options 0: what rmw_fastrtps sends here
COUNT = {'<': struct.Struct('<I'), '>': struct.Struct('>I')}  # a string's length, a sequence's count


def kind_size(kind: str) -> int:
    """Size (= alignment) of a primitive [bytes]."""
    return np.dtype(DTYPES[kind]).itemsize


def pad(offset: int, size: int) -> int:
    """Bytes to skip at payload ``offset`` before a value aligned to ``size``."""
    return -offset % size


@dataclass(eq=False)
class Run:
    """Consecutive fixed-size primitives (``paths`` from the message, ``kinds`` rosbags names)."""

    paths: tuple[str, ...]
    kinds: tuple[str, ...]
    _structs: dict[tuple[str, int], struct.Struct] = field(default_factory=dict, repr=False)

    def struct(self, order: str, offset: int) -> struct.Struct:
        """The struct of the run in byte order ``order`` ('<' or '>') starting at payload
        ``offset``, the padding before each member included (zero bytes when packed)."""
        key = (order, offset & 7)
        s = self._structs.get(key)
        if s is None:
            fmt, at = [order], offset & 7
            for kind in self.kinds:
                skip = pad(at, kind_size(kind))
                fmt.append(f'{skip}x{_CODES[kind]}' if skip else _CODES[kind])
                at += skip + kind_size(kind)
            s = self._structs[key] = struct.Struct(''.join(fmt))
        return s


@dataclass(eq=False)
class Strings:
    """A string (``one``), a fixed array (``length`` n) or a sequence (``length`` None) of strings."""

    path: str
    length: int | None
    one: bool = False


@dataclass(eq=False)
class Primitives:
    """A fixed array (``length`` n) or a sequence (``length`` None) of one primitive ``kind``."""

    path: str
    kind: str
    length: int | None

    @property
    def dtype(self) -> np.dtype[np.generic]:
        """The numpy dtype of the elements (native byte order)."""
        return np.dtype(DTYPES[self.kind])


@dataclass(eq=False)
class Messages:
    """A fixed array (``length`` n) or a sequence (``length`` None) of messages of ``typename``
    (their ``plan``); ``width`` > 0 when the message is ``width`` primitives of one ``kind``
    (``Point``: 3 float64), whose elements are then contiguous rows of a numpy array."""

    path: str
    typename: str
    plan: tuple[Step, ...]
    length: int | None
    kind: str = ''
    width: int = 0


Step = Run | Strings | Primitives | Messages


@dataclass(frozen=True)
class Field:
    """One field of a message type, as ``store.fielddefs`` defines it."""

    name: str
    kind: str              # the primitive ('string' included) or message type, of the elements for arrays
    message: bool          # a message (or an array / sequence of messages)
    array: bool            # a fixed array or a sequence
    length: int | None     # a fixed array's length; None for a sequence or a single value


def fields(store: Typestore, typename: str) -> list[Field]:
    """The fields of ``typename`` in definition order."""
    out = []
    for name, (node, arg) in store.fielddefs[typename][1]:
        if node == Nodetype.NAME:
            out.append(Field(name, str(arg), message=True, array=False, length=None))
        elif node == Nodetype.BASE:
            out.append(Field(name, str(arg[0]), message=False, array=False, length=None))
        else:  # ARRAY (arg: element, length) or SEQUENCE (arg: element, bound)
            (sub, subarg), n = cast('tuple[tuple[Nodetype, Any], int]', arg)
            message = sub == Nodetype.NAME
            out.append(Field(name, str(subarg if message else subarg[0]), message=message, array=True,
                             length=int(n) if node == Nodetype.ARRAY else None))
    return out


def _check_kind(kind: str, path: str) -> str:
    if kind not in _CODES:
        msg = f'field {path}: primitive {kind!r} is not supported (supported: {sorted(_CODES)})'
        raise ValueError(msg)
    return kind


def _flatten(store: Typestore, typename: str, prefix: str = '') -> list[tuple[str, str] | Step]:
    """The fields of ``typename`` in order: (path, primitive) leaves, nested messages inline."""
    out: list[tuple[str, str] | Step] = []
    for f in fields(store, typename):
        path = f'{prefix}{f.name}'
        if f.message and not f.array:
            out += _flatten(store, f.kind, f'{path}.')
        elif f.kind == 'string':
            out.append(Strings(path, f.length) if f.array else Strings(path, None, one=True))
        elif not f.array:
            out.append((path, _check_kind(f.kind, path)))
        elif f.message:
            plan = type_plan(store, f.kind)
            kinds = plan[0].kinds if len(plan) == 1 and isinstance(plan[0], Run) else ()
            one_kind = len(set(kinds)) == 1
            out.append(Messages(path, f.kind, plan, f.length, kinds[0] if one_kind else '',
                                len(kinds) if one_kind else 0))
        else:
            out.append(Primitives(path, _check_kind(f.kind, path), f.length))
    return out


@cache
def type_plan(store: Typestore, typename: str) -> tuple[Step, ...]:
    """The plan of ``typename``: its leaves in order, fixed-size primitives grouped into runs.

    Raises:
        KeyError: ``typename`` is not in ``store``.
        ValueError: a primitive the suite does not handle (``wstring``, ``float128``), named.
    """
    steps: list[Step] = []
    leaves: list[tuple[str, str]] = []
    for item in [*_flatten(store, typename), None]:
        if isinstance(item, tuple):
            leaves.append(item)
            continue
        if leaves:
            paths, kinds = zip(*leaves, strict=True)
            steps.append(Run(paths, kinds))
            leaves = []
        if item is not None:
            steps.append(item)
    return tuple(steps)


class Source:
    """The lines and constants of one generated function (a writer's or a reader's of a plan).

    The function is compiled once; its text is kept as its ``__doc__`` for reading what runs.
    """

    def __init__(self, env: dict[str, Any]) -> None:
        self.lines: list[str] = []
        self.env = dict(env)   # the names the generated code uses

    def const(self, value: Any) -> str:
        """The name under which the generated code sees ``value``."""
        name = f'C{len(self.env)}'
        self.env[name] = value
        return name

    def add(self, indent: int, line: str) -> None:
        """One line of the function body, ``indent`` levels deep."""
        self.lines.append('    ' * indent + line)

    def compile(self, what: str) -> Callable[..., Any]:
        """The function defined by the lines (the first names it), ``what`` its file name in tracebacks."""
        text = '\n'.join(self.lines) + '\n'
        exec(compile(text, f'<{what}>', 'exec'), self.env)  # the source is built from the plan
        name = self.lines[0].split()[1].split('(')[0]
        function: Callable[..., Any] = self.env[name]
        function.__doc__ = text
        return function

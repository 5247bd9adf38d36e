"""A few fields of serialised messages, read in place at the offsets of the type store's plan.

The recorder and the clock need only the stamp of every message they take
(docs/decisions/runtime-bag-log-time.md), the diamond nodes only the tool point of a
``ReferencePoint`` (docs/decisions/speed-diamond-message-reading.md); decoding the whole message
(rclpy: a Python object per sub-message; rosbags' ``deserialize_cdr`` alike) costs ten to fifty
times more.  :class:`CdrReader` walks the plan of the type (:mod:`.cdr_plan`) over the bytes,
in either byte order, with the wanted fields resolved once: per step the values it yields, nothing
after the last one.  Tested equal to rosbags' decoding for every field of every type of the store
(``test/runtime/test_cdr.py``).
"""

from __future__ import annotations

import operator
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cache
from typing import Any

import numpy as np
from rosbags.typesys.store import Typestore

from .cdr_plan import COUNT, HEADER, Messages, Primitives, Run, Source, Step, Strings, kind_size, type_plan

__all__ = ['CdrReader', 'cdr_reader', 'leaf_paths']


@dataclass(frozen=True, eq=False)
class _Read:
    """One plan step and what to take from it: ``picks`` (position in a run, or 0; output index);
    for a message sequence the programs of the elements read (by index) and of the others."""

    step: Step
    picks: tuple[tuple[int, int], ...] = ()
    elements: dict[int, tuple[_Read, ...]] = field(default_factory=dict)
    skip: tuple[_Read, ...] = ()


def _program(plan: tuple[Step, ...], wanted: dict[str, int], *, whole: bool = False) -> tuple[_Read, ...]:
    """The read program of ``plan`` for ``wanted`` (path relative to the plan -> output index): up
    to the last value wanted, or every step (``whole``: a message read or skipped before others)."""
    def takes(step: Step) -> bool:
        if isinstance(step, Run):
            return any(p in wanted for p in step.paths)
        if isinstance(step, Messages):
            return any(w.startswith(f'{step.path}[') for w in wanted)
        return step.path in wanted

    last = len(plan) - 1 if whole else max((i for i, step in enumerate(plan) if takes(step)), default=-1)
    out: list[_Read] = []
    for i, step in enumerate(plan[:last + 1]):
        if isinstance(step, Messages):
            by_index: dict[int, dict[str, int]] = {}
            for path, index in wanted.items():
                if path.startswith(f'{step.path}['):
                    k, rest = path[len(step.path) + 1:].split('].', 1)
                    by_index.setdefault(int(k), {})[rest] = index
            final = max(by_index, default=-1)  # only the last element read, last of all, may stop early
            elements = {k: _program(step.plan, sub, whole=whole or i < last or k < final)
                        for k, sub in by_index.items()}
            out.append(_Read(step, elements=elements, skip=_program(step.plan, {}, whole=True)))
        elif isinstance(step, Run):
            out.append(_Read(step, tuple((j, wanted[p]) for j, p in enumerate(step.paths) if p in wanted)))
        else:
            out.append(_Read(step, ((0, wanted[step.path]),) if step.path in wanted else ()))
    return tuple(out)


# -- the generated reader of a program --------------------------------------------------------
# Locals of a generated function: data (the bytes), pos (absolute offset), o (0: little endian,
# 1: big endian), out (the values by output index); it returns the offset after what it read, or -1
# when an element it reads lies beyond its sequence.
_COUNTS = (COUNT['<'].unpack_from, COUNT['>'].unpack_from)


def _text(data: bytes, pos: int, n: int) -> str:
    """The string of length ``n`` (NUL included) at ``pos``."""
    if n < 1 or pos + n > len(data) or data[pos + n - 1] != 0:
        msg = f'invalid string of length {n} at offset {pos - 4}'
        raise ValueError(msg)
    return data[pos:pos + n - 1].decode()


def _array(data: bytes, pos: int, n: int, dtypes: tuple[np.dtype[Any], np.dtype[Any]], order: int) -> np.ndarray:
    """``n`` elements at ``pos`` of ``dtypes[order]`` (little, big endian), as a native array."""
    return np.frombuffer(data, dtypes[order], n, pos).astype(dtypes[order].newbyteorder('='))


class _Source(Source):
    """A reader function being generated: ``data``, ``pos``, ``o`` and ``out`` are its arguments."""

    def __init__(self) -> None:
        super().__init__({'COUNT': _COUNTS, 'text': _text, 'array': _array})

    def count(self, indent: int, length: int | None) -> None:
        """``n``: a fixed array's length, or a sequence's uint32 count (aligned to 4)."""
        if length is not None:
            self.add(indent, f'n = {length}')
            return
        self.add(indent, 'pos += -pos & 3')  # HEADER is a multiple of 4: align the absolute offset
        self.add(indent, 'n = COUNT[o](data, pos)[0]')
        self.add(indent, 'pos += 4')


def _emit(src: _Source, program: tuple[_Read, ...]) -> None:
    for r in program:
        step = r.step
        if isinstance(step, Run):
            structs = src.const(tuple(tuple(step.struct(order, k - HEADER) for k in range(8)) for order in '<>'))
            src.add(1, f's = {structs}[o][pos & 7]')
            if r.picks:
                src.add(1, 'v = s.unpack_from(data, pos)')
                for i, index in r.picks:
                    src.add(1, f'out[{index}] = v[{i}]')
            src.add(1, 'pos += s.size')
        elif isinstance(step, Strings):
            wanted = r.picks[0][1] if r.picks else None
            if step.one:
                src.count(1, None)
                if wanted is not None:
                    src.add(1, f'out[{wanted}] = text(data, pos, n)')
                src.add(1, 'pos += n')
                continue
            src.count(1, step.length)
            src.add(1, 'texts = []')
            src.add(1, 'for _ in range(n):')
            src.add(2, 'pos += -pos & 3')
            src.add(2, 'k = COUNT[o](data, pos)[0]')
            src.add(2, 'texts.append(text(data, pos + 4, k))')
            src.add(2, 'pos += 4 + k')
            if wanted is not None:
                src.add(1, f'out[{wanted}] = texts')
        elif isinstance(step, Primitives):
            size = kind_size(step.kind)
            src.count(1, step.length)
            src.add(1, f'pos += -(pos - {HEADER}) % {size} if n else 0')
            if r.picks:
                dtypes = src.const((step.dtype.newbyteorder('<'), step.dtype.newbyteorder('>')))
                src.add(1, f'out[{r.picks[0][1]}] = array(data, pos, n, {dtypes}, o)')
            src.add(1, f'pos += n * {size}')
        else:
            _emit_messages(src, r, step)


def _emit_messages(src: _Source, r: _Read, step: Messages) -> None:
    src.count(1, step.length)
    if not r.elements and step.width:  # skipped whole: n rows of one primitive kind
        size = kind_size(step.kind)
        src.add(1, f'pos += (-(pos - {HEADER}) % {size} if n else 0) + n * {step.width * size}')
        return
    skip = src.const(_function(r.skip))
    if r.elements:
        last = max(r.elements)
        elements = src.const({k: _function(p) for k, p in r.elements.items()})
        src.add(1, f'if n <= {last}:')
        src.add(2, 'return -1')
        src.add(1, f'for k in range({last + 1}):')
        src.add(2, f'pos = {elements}.get(k, {skip})(data, pos, o, out)')
        src.add(2, 'if pos < 0:')
        src.add(3, 'return -1')
    else:
        src.add(1, 'for k in range(n):')
        src.add(2, f'pos = {skip}(data, pos, o, out)')


def _function(program: tuple[_Read, ...]) -> Callable[[bytes, int, int, list[Any]], int]:
    """The compiled ``read(data, pos, o, out) -> pos`` of a program."""
    src = _Source()
    src.add(0, 'def read(data, pos, o, out):')
    _emit(src, program)
    src.add(1, 'return pos')
    read: Callable[[bytes, int, int, list[Any]], int] = src.compile('CDR reader')
    return read


def leaf_paths(plan: tuple[Step, ...]) -> list[str]:
    """The paths a reader takes: primitives, strings, primitive arrays and sequences; ``[i]`` an
    element of a message array or sequence."""
    out: list[str] = []
    for step in plan:
        if isinstance(step, Run):
            out += step.paths
        elif isinstance(step, Messages):
            out += [f'{step.path}[i].{p}' for p in leaf_paths(step.plan)]
        else:
            out.append(step.path)
    return out


class CdrReader:
    """Selected fields of serialised messages of one type, read in place.

    ``paths`` name leaves (primitives, strings, primitive arrays and sequences) by attribute path,
    an element of a message array or sequence by its index: ``'header.stamp.sec'``,
    ``'markers[0].header.stamp.nanosec'``.  Called on CDR bytes (either byte order) the reader
    gives their values in that order (primitive arrays as numpy arrays, string sequences as
    lists), or None when an indexed element lies beyond its sequence; bytes after the last wanted
    field are not looked at.

    Raises:
        ValueError: a path that is no leaf of the type (the leaves are listed); on call, bytes
            that are not CDR (the encapsulation named) or end too early.
    """

    def __init__(self, store: Typestore, typename: str, paths: Sequence[str]) -> None:
        self.typename = typename
        self.paths = tuple(paths)
        plan = type_plan(store, typename)
        leaves = leaf_paths(plan)
        for path in self.paths:
            generic = ''.join(f'[i]{part.split("]", 1)[1]}' if ']' in part else part for part in path.split('['))
            if generic not in leaves:
                msg = f'{typename} has no field {path!r} (its fields: {", ".join(leaves)})'
                raise ValueError(msg)
        self.read = _function(_program(plan, {p: i for i, p in enumerate(self.paths)}))
        # Every wanted field in the leading run (a header's stamp, the recorder's and the clock's
        # read of every message): one unpack at the payload's start, no walk.
        first = plan[0] if plan else None
        self._leading: tuple[struct.Struct, struct.Struct] | None = None
        if isinstance(first, Run) and self.paths and set(self.paths) <= set(first.paths):
            self._leading = (first.struct('<', 0), first.struct('>', 0))
            self._pick = operator.itemgetter(*[first.paths.index(p) for p in self.paths])

    @property
    def source(self) -> str:
        """The generated reader function (Python source)."""
        return self.read.__doc__ or ''

    def __call__(self, data: bytes) -> tuple[Any, ...] | None:
        """The values of ``paths`` in ``data`` (None: an indexed element is missing)."""
        if len(data) < HEADER or data[0] != 0 or data[1] > 1:
            msg = f'{self.typename}: encapsulation {bytes(data[:4]).hex()} is not CDR (00 01 or 00 00)'
            raise ValueError(msg)
        if self._leading is not None:
            values = self._pick(self._leading[1 - data[1]].unpack_from(data, HEADER)) if len(data) >= \
                HEADER + self._leading[0].size else self._truncated(data)
            return values if len(self.paths) > 1 else (values,)
        out: list[Any] = [None] * len(self.paths)
        try:
            found = self.read(data, HEADER, 1 - data[1], out) >= 0
        except struct.error as err:
            msg = f'{self.typename}: {len(data)} bytes end too early: {err}'
            raise ValueError(msg) from None
        return tuple(out) if found else None

    def _truncated(self, data: bytes) -> Any:
        msg = f'{self.typename}: {len(data)} bytes end too early'
        raise ValueError(msg)


@cache
def cdr_reader(store: Typestore, typename: str, paths: tuple[str, ...]) -> CdrReader:
    """The (cached) :class:`CdrReader` of ``paths`` of ``typename``."""
    return CdrReader(store, typename, paths)

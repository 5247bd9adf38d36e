"""The run spec of a robot: its sections, and what is read off a spec as a whole.

A robot's run spec subclasses :class:`RunSpec` (a frozen dataclass of :class:`~.fields.Section`
fields, each with a default) and adds its own sections before the two every run has
(:class:`~.execution.Execution`, :class:`~.execution.Output`). :func:`fields_of` lists every
field with its section (flat names unique); :func:`flat`, :func:`changed` and
:func:`with_values` read and replace fields by flat name or path.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar, Self, TypeVar

from closed_chain_sim.core.errors import ParameterError

from .execution import Execution, Output
from .fields import Section, SpecField, field_info
from .param import ParamValue

__all__ = ['SHARED_SECTIONS', 'RunSpec', 'changed', 'field_named', 'fields_of', 'flat', 'items', 'with_values']

S = TypeVar('S', bound='RunSpec')
#: the sections every run spec has, after the robot's own
SHARED_SECTIONS = ('execution', 'output')


@dataclass(frozen=True, kw_only=True)
class RunSpec:
    """Base of a robot's run spec: its sections as fields (each a :class:`Section` with a default).

    A subclass sets :attr:`ROBOT` (the registry name), declares its sections, implements
    :meth:`run_name` and :meth:`parse_run_name`, and may add checks across sections in
    :meth:`check` (a value the chosen graph cannot use, e.g. plant options without a plant).
    """

    ROBOT: ClassVar[str] = ''

    execution: Execution = field(default_factory=Execution)
    output: Output = field(default_factory=Output)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, Section):
                msg = f'{type(self).__name__}.{f.name}: expected a section, got {value!r}'
                raise TypeError(msg)
        self.check()

    def check(self) -> None:
        """Checks across sections (none by default).

        Raises:
            ParameterError: a combination the run cannot have, naming the options.
        """

    @classmethod
    def of(cls, **values: object) -> Self:
        """The run with these fields (flat names) and every other at its default, e.g.
        ``DiamondRun.of(trajectory_set='T1', controller='pd')``.

        Raises:
            ParameterError: an unknown name, or a bad value or combination (the option named).
        """
        return with_values(cls(), values)

    def with_values(self, **values: object) -> Self:
        """This run with these fields (flat names) changed.

        Raises:
            ParameterError: an unknown name, or a bad value or combination (the option named).
        """
        return with_values(self, values)

    def run_name(self) -> str:
        """The run's name, a pure function of its non-default named fields (override)."""
        raise NotImplementedError

    def bag_path(self) -> Path:
        """Where the run's bag goes: ``<output_dir>/<run name>`` (``output/<robot>`` by default)."""
        return Path(self.output.output_dir or f'output/{self.ROBOT}') / self.run_name()

    @classmethod
    def parse_run_name(cls, name: str) -> dict[str, object]:
        """The fields a run name names, by flat name (override); free text as a
        :class:`~closed_chain_sim.spec.names.Digest`."""
        raise NotImplementedError


_FIELDS: dict[type[RunSpec], tuple[SpecField, ...]] = {}


def fields_of(cls: type[RunSpec]) -> tuple[SpecField, ...]:
    """Every field of the spec class ``cls``, section by section in declaration order.

    Raises:
        TypeError: two sections declare one flat name (or one flag), or a section field is not
            declared with :func:`param`, :func:`optional` or :func:`option`.
    """
    if cls in _FIELDS:
        return _FIELDS[cls]
    out: list[SpecField] = []
    sections = sorted(dataclasses.fields(cls), key=lambda s: s.name in SHARED_SECTIONS)  # the robot's first
    for section in sections:
        factory = section.default_factory
        if factory is dataclasses.MISSING:
            msg = f'{cls.__name__}.{section.name}: a section needs a default (field(default_factory=...))'
            raise TypeError(msg)
        section_type = type(factory())
        out += [SpecField(section.name, f.name, field_info(f)) for f in dataclasses.fields(section_type)]
    for key in ('name', 'flag'):
        seen: dict[str, str] = {}
        for f in out:
            value = f.name if key == 'name' else f.info.flag
            if value in seen:
                msg = f'{cls.__name__}: {key} {value!r} of {f.path} is also that of {seen[value]}'
                raise TypeError(msg)
            seen[value] = f.path
    _FIELDS[cls] = tuple(out)
    return _FIELDS[cls]


def field_named(cls: type[RunSpec], key: str) -> SpecField:
    """The field of ``cls`` with flat name or path ``key``.

    Raises:
        ParameterError: no such field (the valid names listed).
    """
    for f in fields_of(cls):
        if key in (f.name, f.path):
            return f
    names = sorted(f.path for f in fields_of(cls))
    msg = f'{cls.ROBOT or cls.__name__} runs have no option {key!r}; valid: {names}'
    raise ParameterError(msg)


def flat(spec: RunSpec) -> dict[str, ParamValue | None]:
    """Every field value of ``spec`` by flat name."""
    return {f.name: getattr(getattr(spec, f.section), f.name) for f in fields_of(type(spec))}


def items(spec: RunSpec) -> Iterator[tuple[SpecField, ParamValue | None]]:
    """(field, value) of every field of ``spec``."""
    for f in fields_of(type(spec)):
        yield f, getattr(getattr(spec, f.section), f.name)


def changed(spec: RunSpec) -> dict[str, ParamValue]:
    """The named fields of ``spec`` whose value differs from their default, by flat name."""
    return {f.name: v for f, v in items(spec) if f.info.named and v is not None and v != f.default}


def with_values(spec: S, values: Mapping[str, object]) -> S:
    """``spec`` with the fields of ``values`` (flat names or paths) replaced, validated anew.

    Raises:
        ParameterError: an unknown name, or a bad value or combination (the option named).
    """
    by_section: dict[str, dict[str, object]] = {}
    for key, value in values.items():
        f = field_named(type(spec), key)
        by_section.setdefault(f.section, {})[f.name] = value
    sections = {name: dataclasses.replace(getattr(spec, name), **fields) for name, fields in by_section.items()}
    return dataclasses.replace(spec, **sections)


"""A run described by data: frozen sections of typed, validated fields (the run spec).

A robot's run spec (``<robot>/runspec.py``) is a frozen dataclass of sections (robot, plan,
graph, dynamics, plant, ...), each a frozen dataclass of fields. A field is either a node
parameter (:func:`param`: its type, default, bounds, unit and help come from the node's one
:class:`~closed_chain_sim.spec.param.ParamSpec`) or an option of the run itself (:func:`option`,
with a ParamSpec of its own). The field's name is its flat name: the command-line option
(``--<name>``, ``_`` as ``-``), the launch argument, the key of a sweep (``'plant.friction'`` or
``'friction'``); flat names are unique across a spec's sections (:func:`~.run.fields_of` checks).

Everything else derives from the spec alone: the command line (:mod:`.cli`), the run name and its
parse (the robot's ``run_name``, helpers in :mod:`.names`), the graph (``<robot>/graph.py``), the
launch arguments, the YAML written beside every bag (:mod:`.files`) and the grid of a sweep
(:mod:`.sweep`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TypeVar, cast

from closed_chain_sim.core.errors import ParameterError

from .param import ParamSpec, ParamValue

__all__ = ['FieldInfo', 'Section', 'SpecField', 'field_info', 'option', 'optional', 'param']

T = TypeVar('T')
_INFO = 'closed_chain_sim.spec'


@dataclass(frozen=True)
class FieldInfo:
    """What a field of a section is.

    Attributes:
        spec: type, default, bounds, unit and help (a node parameter's own declaration, or the
            run option's).
        flag: the command-line option, ``--<name>`` unless the robot keeps another (``--set``).
        named: a value other than the default appears in the run name (False for how a run is
            executed or recorded, which does not change what it computes).
        optional: the field's default is None: "derived from the other fields" (said in ``note``).
        note: what None means, for ``--help``.
        node: the field is a node parameter (the graph passes it by name to the nodes that
            declare it); False for an option of the run itself.
    """

    spec: ParamSpec[ParamValue]
    flag: str
    named: bool = True
    optional: bool = False
    note: str = ''
    node: bool = True


def _info(spec: ParamSpec[ParamValue], flag: str, named: bool, optional: bool = False, note: str = '',
          node: bool = True) -> FieldInfo:
    return FieldInfo(spec, flag or f'--{spec.name.replace("_", "-")}', named, optional, note, node)


def param(spec: ParamSpec[T], *, flag: str = '', named: bool = True) -> T:
    """A field that is the node parameter ``spec`` (its default, type, bounds, unit, help)."""
    info = _info(cast('ParamSpec[ParamValue]', spec), flag, named)
    return cast('T', field(default=spec.default, metadata={_INFO: info}))


def optional(spec: ParamSpec[T], note: str, *, flag: str = '', named: bool = True, node: bool = True) -> T | None:
    """A field declared by ``spec`` (a node parameter, or with ``node=False`` an option of the run)
    whose default, None, is derived from the other fields or the environment (``note`` says how,
    e.g. "the controller's gains")."""
    info = _info(cast('ParamSpec[ParamValue]', spec), flag, named, optional=True, note=note, node=node)
    return cast('T | None', field(default=None, metadata={_INFO: info}))


def option(spec: ParamSpec[T], *, flag: str = '', named: bool = True) -> T:
    """A field that is an option of the run itself, not a node parameter (the graph kind, a drive
    mode, how the graph is executed): declared by its own ``spec``, the same way."""
    info = _info(cast('ParamSpec[ParamValue]', spec), flag, named, node=False)
    return cast('T', field(default=spec.default, metadata={_INFO: info}))


@dataclass(frozen=True)
class SpecField:
    """One field of a run spec: its section, its name (the flat name) and what it is."""

    section: str
    name: str
    info: FieldInfo

    @property
    def path(self) -> str:
        """``'<section>.<name>'``, e.g. ``'plant.friction'``."""
        return f'{self.section}.{self.name}'

    @property
    def default(self) -> ParamValue | None:
        """The field's default (None for an optional one)."""
        return None if self.info.optional else self.info.spec.default


@dataclass(frozen=True, kw_only=True)
class Section:
    """Base of a spec section: every field converted and checked on construction.

    An integer for a float field is that float, a list for a tuple field that tuple; a bad value
    raises one message naming the option and the bound (``--duration: parameter duration =
    -1.0 s: must be > 0``). :meth:`check` (override) adds checks across the section's fields.
    """

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            info = field_info(f)
            value = getattr(self, f.name)
            if value is None and info.optional:
                continue
            try:
                object.__setattr__(self, f.name, info.spec.validate(value))
            except ParameterError as err:
                msg = f'{info.flag}: {err}'
                raise ParameterError(msg) from err
        self.check()

    def check(self) -> None:
        """Checks across the section's fields (none by default).

        Raises:
            ParameterError: a combination the run cannot have, naming the options.
        """


def field_info(f: dataclasses.Field[object]) -> FieldInfo:
    info = f.metadata.get(_INFO)
    if not isinstance(info, FieldInfo):
        msg = f'field {f.name}: declare it with param(), optional() or option()'
        raise TypeError(msg)
    if info.spec.name != f.name:
        msg = f'field {f.name}: its ParamSpec is named {info.spec.name!r}'
        raise TypeError(msg)
    return info

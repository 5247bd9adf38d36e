"""Node parameters declared once: type, default, bounds, choices, unit and help text.

A :class:`ParamSpec` is the one description of a ROS parameter of a node (or of a run option,
:mod:`closed_chain_sim.spec.fields`). From it come the validation of a value
(:meth:`ParamSpec.validate`: one message naming the parameter and the bound, e.g.
``parameter duration = -2.0 s: must be > 0``; an integer given for a float parameter is that
float), the help text of a command-line option, of a node's ``--help`` and of the
``ros__parameters`` files, and the ROS ``ParameterDescriptor``
(:mod:`closed_chain_sim.runtime.nodes.ros_params`). Plain Python: robot graphs, run specs,
``--help`` and launch files read the specs without rclpy.

:class:`ParamValues` holds the validated values of a node's parameters; ``values[SPEC]`` is typed
by the declaration (``values[DURATION]`` is a ``float``), so node cores read their parameters
without ``Any``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from typing import Generic, TypeVar, cast

from closed_chain_sim.core.errors import ParameterError

__all__ = ['KINDS', 'ParamSpec', 'ParamValue', 'ParamValues', 'validate_values']

KINDS = ('float', 'int', 'str', 'bool', 'float_list', 'str_list')
#: what a parameter holds: a number, a string, a flag, or a tuple of numbers or of strings
ParamValue = float | int | str | bool | tuple[float, ...] | tuple[str, ...]
T_co = TypeVar('T_co', covariant=True)  # a declaration of floats is one of numbers
V = TypeVar('V')


def _kind_of(value: object) -> str:
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'int'
    if isinstance(value, float):
        return 'float'
    if isinstance(value, str):
        return 'str'
    if isinstance(value, tuple) and value:
        if all(isinstance(v, float) for v in value):
            return 'float_list'
        if all(isinstance(v, str) for v in value):
            return 'str_list'
    msg = f'default {value!r}: expected a float, int, str, bool or a non-empty tuple of floats or of strs'
    raise TypeError(msg)


def number_text(value: float) -> str:
    """``0`` for 0.0, ``0.5`` for 0.5: bounds as a user writes them."""
    return str(int(value)) if float(value).is_integer() else repr(value)


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


@dataclass(frozen=True)
class ParamSpec(Generic[T_co]):
    """One ROS parameter of a node (or one option of a run).

    The type follows the default (floats as ``1.0``; tuples of floats or of strings for list
    parameters). Bounds are pydantic-style: ``gt``/``ge`` (lower, exclusive/inclusive),
    ``lt``/``le`` (upper).

    Attributes:
        name: ROS parameter name.
        default: typed default value.
        description: one line of help (without the unit).
        unit: SI unit of the value (``'s'``, ``'m'``, ``'rad'``, ``'Hz'``), '' if none.
        choices: the allowed values of a string parameter.
        length: the exact length of a list parameter (None: any non-empty list).
        constraint: the bound in words where the bounds alone read badly (``'|beta| < pi/2'``);
            it replaces the generated text in messages and in ``additional_constraints``.
    """

    name: str
    default: T_co
    description: str
    unit: str = ''
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    choices: tuple[str, ...] = ()
    length: int | None = None
    constraint: str = ''
    kind: str = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'kind', _kind_of(self.default))
        self.validate(self.default)  # a spec whose default breaks its own bounds is a bug

    # ------------------------------------------------------------------ text
    def bound_text(self) -> str:
        """The constraint in words, e.g. ``'> 0'``, ``"one of ['zoh', 'linear']"``; '' if none."""
        if self.constraint:
            return self.constraint
        bounds = (('>', self.gt), ('>=', self.ge), ('<', self.lt), ('<=', self.le))
        parts = [f'{op} {number_text(v)}' for op, v in bounds if v is not None]
        if self.choices:
            parts.append(f'one of {list(self.choices)}')
        if self.length is not None:
            parts.append(f'{self.length} values')
        return ' and '.join(parts)

    def help_text(self, *, choices: bool = True) -> str:
        """Description, unit and constraint in one line (``--help``, YAML comments); without the
        choices if not ``choices`` (argparse lists them itself)."""
        unit = f' [{self.unit}]' if self.unit else ''
        bound = self.bound_text() if choices or not self.choices else replace(self, choices=()).bound_text()
        return f'{self.description}{unit}' + (f'; {bound}' if bound else '')

    def default_text(self) -> str:
        """The default as a user types it (lists space-separated)."""
        value: object = self.default
        return ' '.join(map(str, value)) if isinstance(value, tuple) else str(value)

    def _fail(self, value: object, requirement: str) -> ParameterError:
        unit = f' {self.unit}' if self.unit and _is_number(value) else ''
        return ParameterError(f'parameter {self.name} = {value!r}{unit}: {requirement}')

    # ------------------------------------------------------------------ validation
    def validate(self, value: object) -> T_co:
        """``value`` converted to the parameter's type and checked against its bounds.

        Integers are accepted for floats (and integer lists for float lists: lists and tuples
        both give a tuple) and converted.

        Raises:
            ParameterError: wrong type, NaN/inf, outside the bounds, not a choice, wrong length;
                the message names the parameter, the value and the bound.
        """
        kind = self.kind
        if kind == 'float':
            if not _is_number(value):
                raise self._fail(value, 'expected a number')
            number = float(cast('float', value))
            self._check_number(number, number)
            return cast('T_co', number)
        if kind == 'int':
            if not isinstance(value, int) or isinstance(value, bool):
                raise self._fail(value, 'expected an integer')
            self._check_number(value, value)
        elif kind == 'bool':
            if not isinstance(value, bool):
                raise self._fail(value, 'expected true or false')
        elif kind == 'str':
            if not isinstance(value, str):
                raise self._fail(value, 'expected a string')
            if self.choices and value not in self.choices:
                raise self._fail(value, f'expected one of {list(self.choices)}')
        else:
            return cast('T_co', self._validate_list(value))
        return cast('T_co', value)

    def _check_number(self, value: float, shown: object) -> None:
        if not math.isfinite(value):
            raise self._fail(shown, 'must be finite')
        ok = ((self.gt is None or value > self.gt) and (self.ge is None or value >= self.ge)
              and (self.lt is None or value < self.lt) and (self.le is None or value <= self.le))
        if not ok:
            raise self._fail(shown, f'must {"satisfy" if self.constraint else "be"} {self.bound_text()}')

    def _validate_list(self, value: object) -> tuple[float, ...] | tuple[str, ...]:
        floats = self.kind == 'float_list'
        items = list(value) if isinstance(value, (list, tuple)) else []
        ok = all(_is_number(v) for v in items) if floats else all(isinstance(v, str) for v in items)
        if not items or not ok:
            raise self._fail(value, f'expected a non-empty list of {"numbers" if floats else "strings"}')
        if self.length is not None and len(items) != self.length:
            raise self._fail(value, f'expected {self.length} values, got {len(items)}')
        if floats:
            out = tuple(float(cast('float', v)) for v in items)
            for v in out:
                self._check_number(v, value)
            return out
        return tuple(cast('str', v) for v in items)


class ParamValues:
    """The validated values of a node's parameters: ``values[SPEC]`` typed by its declaration.

    Built by :func:`validate_values`; a value is looked up by its :class:`ParamSpec` (the one the
    node declares), so a node core reads ``values[DURATION]`` as a ``float``.
    """

    def __init__(self, values: Mapping[str, ParamValue]) -> None:
        self._values = dict(values)

    def __getitem__(self, spec: ParamSpec[V]) -> V:
        """The value of ``spec`` (declared by the node).

        Raises:
            KeyError: the node does not declare ``spec`` (a bug of the node).
        """
        return cast('V', self._values[spec.name])

    def get(self, spec: ParamSpec[V]) -> V:
        """The value of ``spec``, or its default if the node does not declare it."""
        return cast('V', self._values[spec.name]) if spec.name in self._values else spec.default

    def __contains__(self, spec: object) -> bool:
        return isinstance(spec, ParamSpec) and spec.name in self._values

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def by_name(self) -> dict[str, ParamValue]:
        """Every value by parameter name (a copy)."""
        return dict(self._values)


def validate_values(specs: Iterable[ParamSpec[object]], values: Mapping[str, object], *,
                    who: str = '') -> ParamValues:
    """Every spec's value from ``values`` (default where absent), converted and checked.

    Raises:
        ParameterError: the first bad value (``who`` prefixed: the node name), or a name in
            ``values`` that no spec declares (the valid names listed).
    """
    specs = tuple(specs)
    names = {s.name for s in specs}
    unknown = sorted(set(values) - names - {'use_sim_time'})
    prefix = f'{who}: ' if who else ''
    if unknown:
        msg = f'{prefix}unknown parameter(s) {unknown}; valid: {sorted(names)}'
        raise ParameterError(msg)
    out: dict[str, ParamValue] = {}
    for spec in specs:
        try:
            out[spec.name] = cast('ParamValue', spec.validate(values.get(spec.name, spec.default)))
        except ParameterError as err:
            raise ParameterError(f'{prefix}{err}') from err
    return ParamValues(out)

"""Node parameters declared once: type, default, bounds, choices, unit and help text.

A :class:`ParamSpec` is the one description of a ROS parameter. From it come

- the validation of a value (:meth:`ParamSpec.validate`): one message naming the parameter and
  the bound, e.g. ``parameter duration = -2.0 s: must be > 0``; an integer given for a float
  parameter (``duration: 10`` in a YAML file, ``-p duration:=10``) is accepted as that float;
- the ROS ``ParameterDescriptor`` (:meth:`ParamSpec.descriptor`): description with the unit,
  ``floating_point_range`` / ``integer_range``, ``additional_constraints``, ``read_only``;
- the declaration on a node (:func:`declare_parameters`), the command-line option of the runner
  (:func:`add_option`) and the ``ros__parameters`` YAML files in ``config/`` (:func:`parameters_yaml`).

No rclpy at import time: robot graphs, the runner's ``--help`` and launch files use the specs too.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from closed_chain_sim.core.errors import ParameterError

KINDS = ('float', 'int', 'str', 'bool', 'float_list', 'str_list')
_INT64_MAX = 2**63 - 1


def _kind_of(value: Any) -> str:
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'int'
    if isinstance(value, float):
        return 'float'
    if isinstance(value, str):
        return 'str'
    if isinstance(value, (list, tuple)) and value:
        if all(isinstance(v, float) for v in value):
            return 'float_list'
        if all(isinstance(v, str) for v in value):
            return 'str_list'
    msg = f'default {value!r}: expected a float, int, str, bool or a non-empty list of floats or of strs'
    raise TypeError(msg)


def _number_text(value: float) -> str:
    """``0`` for 0.0, ``0.5`` for 0.5: bounds as a user writes them."""
    return str(int(value)) if float(value).is_integer() else repr(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


@dataclass(frozen=True)
class ParamSpec:
    """One ROS parameter of a node.

    The type follows the default (floats as ``1.0``; lists of floats or of strings). Bounds are
    pydantic-style: ``gt``/``ge`` (lower, exclusive/inclusive), ``lt``/``le`` (upper).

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
    default: Any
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
        if isinstance(self.default, tuple):
            object.__setattr__(self, 'default', list(self.default))
        self.validate(self.default)  # a spec whose default breaks its own bounds is a bug

    # ------------------------------------------------------------------ text
    def bound_text(self) -> str:
        """The constraint in words, e.g. ``'> 0'``, ``"one of ['zoh', 'linear']"``; '' if none."""
        if self.constraint:
            return self.constraint
        bounds = (('>', self.gt), ('>=', self.ge), ('<', self.lt), ('<=', self.le))
        parts = [f'{op} {_number_text(v)}' for op, v in bounds if v is not None]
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

    def _fail(self, value: Any, requirement: str) -> ParameterError:
        unit = f' {self.unit}' if self.unit and _is_number(value) else ''
        return ParameterError(f'parameter {self.name} = {value!r}{unit}: {requirement}')

    # ------------------------------------------------------------------ validation
    def validate(self, value: Any) -> Any:
        """``value`` converted to the parameter's type and checked against its bounds.

        Integers are accepted for floats (and integer lists for float lists) and converted.

        Raises:
            ParameterError: wrong type, NaN/inf, outside the bounds, not a choice, wrong length;
                the message names the parameter, the value and the bound.
        """
        kind = self.kind
        if kind == 'float':
            if not _is_number(value):
                raise self._fail(value, 'expected a number')
            value = float(value)
            self._check_number(value, value)
        elif kind == 'int':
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
            value = self._validate_list(value)
        return value

    def _check_number(self, value: float, shown: Any) -> None:
        if not math.isfinite(value):
            raise self._fail(shown, 'must be finite')
        ok = ((self.gt is None or value > self.gt) and (self.ge is None or value >= self.ge)
              and (self.lt is None or value < self.lt) and (self.le is None or value <= self.le))
        if not ok:
            raise self._fail(shown, f'must {"satisfy" if self.constraint else "be"} {self.bound_text()}')

    def _validate_list(self, value: Any) -> list[Any]:
        floats = self.kind == 'float_list'
        item_ok = _is_number if floats else (lambda v: isinstance(v, str))
        if not isinstance(value, (list, tuple)) or not value or not all(item_ok(v) for v in value):
            raise self._fail(value, f'expected a non-empty list of {"numbers" if floats else "strings"}')
        if self.length is not None and len(value) != self.length:
            raise self._fail(value, f'expected {self.length} values, got {len(value)}')
        if floats:
            out = [float(v) for v in value]
            for v in out:
                self._check_number(v, list(value))
            return out
        return list(value)

    # ------------------------------------------------------------------ ROS
    def descriptor(self) -> Any:
        """The ``rcl_interfaces/ParameterDescriptor`` (read-only: a node reads its parameters once)."""
        from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType

        types = {'float': ParameterType.PARAMETER_DOUBLE, 'int': ParameterType.PARAMETER_INTEGER,
                 'str': ParameterType.PARAMETER_STRING, 'bool': ParameterType.PARAMETER_BOOL,
                 'float_list': ParameterType.PARAMETER_DOUBLE_ARRAY,
                 'str_list': ParameterType.PARAMETER_STRING_ARRAY}
        unit = f' [{self.unit}]' if self.unit else ''
        desc = ParameterDescriptor(name=self.name, type=types[self.kind], description=f'{self.description}{unit}',
                                   additional_constraints=self.bound_text(), read_only=True)
        low = self.ge if self.ge is not None else self.gt
        high = self.le if self.le is not None else self.lt
        if (low is not None or high is not None) and self.kind == 'float':
            # ROS ranges are inclusive: an exclusive end (gt, lt) is enforced by validate()
            desc.floating_point_range = [FloatingPointRange(
                from_value=float(-math.inf if low is None else low),
                to_value=float(math.inf if high is None else high), step=0.0)]
        elif (low is not None or high is not None) and self.kind == 'int':
            lo = self.ge if self.ge is not None else (-_INT64_MAX if self.gt is None else math.floor(self.gt) + 1)
            hi = self.le if self.le is not None else (_INT64_MAX if self.lt is None else math.ceil(self.lt) - 1)
            desc.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
        return desc


def validate_values(specs: Iterable[ParamSpec], values: Mapping[str, Any], *, who: str = '') -> dict[str, Any]:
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
    out = {}
    for spec in specs:
        try:
            out[spec.name] = spec.validate(values.get(spec.name, spec.default))
        except ParameterError as err:
            raise ParameterError(f'{prefix}{err}') from err
    return out


def declare_parameters(node: Any, specs: Iterable[ParamSpec]) -> dict[str, Any]:
    """Declare ``specs`` on an rclpy ``node`` and return their validated values.

    Each parameter is first declared with dynamic typing, so an override of another type (an
    INTEGER ``10`` for a DOUBLE parameter, a string for a number) reaches :meth:`ParamSpec.validate`
    instead of raising rclpy's ``InvalidParameterTypeException``; then it is declared again, typed
    and read-only with its full descriptor, holding the converted value.

    Raises:
        ParameterError: a bad value, naming the parameter and the bound.
    """
    from rcl_interfaces.msg import ParameterDescriptor

    specs = tuple(specs)
    raw = {s.name: node.declare_parameter(s.name, s.default, ParameterDescriptor(dynamic_typing=True)).value
           for s in specs}
    values = validate_values(specs, raw)  # ros2 run names the node in its error line
    for spec in specs:
        node.undeclare_parameter(spec.name)
        node.declare_parameter(spec.name, values[spec.name], spec.descriptor(), ignore_override=True)
    return values


# ---------------------------------------------------------------------- command line
def add_option(parser: argparse.ArgumentParser, spec: ParamSpec, flag: str | None = None, **overrides: Any) -> None:
    """Add ``--<name>`` (or ``flag``) for ``spec``: its type, choices, default and help text
    (which ends with the default, unless that is None).

    ``overrides`` go to ``add_argument`` as they are (e.g. ``default=None`` for "not set").
    """
    kwargs: dict[str, Any] = {'dest': spec.name, 'default': spec.default, 'help': spec.help_text(choices=False)}
    metavar = spec.unit.upper() if spec.unit.isalpha() else 'X'
    if spec.kind in ('float', 'int'):
        kwargs.update(type=float if spec.kind == 'float' else int, metavar=metavar)
    elif spec.kind == 'bool':
        kwargs['action'] = argparse.BooleanOptionalAction
    elif spec.kind == 'float_list':
        kwargs.update(type=float, nargs=spec.length or '+', metavar=metavar)
    elif spec.kind == 'str_list':
        kwargs['nargs'] = '+'
    if spec.choices:
        kwargs['choices'] = list(spec.choices)
    kwargs.update(overrides)
    if kwargs['default'] is not None:
        shown = ' '.join(map(str, kwargs['default'])) if isinstance(kwargs['default'], list) else kwargs['default']
        kwargs['help'] = f"{kwargs['help']} (default: {shown})".replace('%', '%%')
    parser.add_argument(flag or f'--{spec.name.replace("_", "-")}', **kwargs)


# ---------------------------------------------------------------------- YAML files
def yaml_value(value: Any) -> str:
    """A value as YAML that both PyYAML and rcl read back with the same type (floats keep a '.')."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        text = repr(value)
        mantissa, _, exponent = text.partition('e')
        if '.' not in mantissa and mantissa.lstrip('-').isdigit():
            text = f'{mantissa}.0' + (f'e{exponent}' if exponent else '')
        return text
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return '"' + value.replace('\\', '\\\\').replace('"', '\\"') + '"'
    return '[' + ', '.join(yaml_value(v) for v in value) + ']'


def parameters_yaml(sections: Iterable[tuple[str, Iterable[ParamSpec]]], title: str) -> str:
    """A ``ros__parameters`` file: every parameter at its default with its help text as a comment.

    A parameter that several nodes declare (same name, same default: one meaning in a graph) goes
    once into the ``/**`` section, which applies to every node; the others go into one section
    per node (``--params-file`` of ``ros2 run``, launch files).

    Raises:
        ValueError: two nodes declare one name with different defaults.
    """
    sections = [(name, tuple(specs)) for name, specs in sections]
    seen: dict[str, list[ParamSpec]] = {}
    for _, specs in sections:
        for spec in specs:
            seen.setdefault(spec.name, []).append(spec)
    for name, specs in seen.items():
        if len({yaml_value(s.default) for s in specs}) > 1:
            msg = f'parameter {name}: nodes declare different defaults {[s.default for s in specs]}'
            raise ValueError(msg)
    shared = [specs[0] for specs in seen.values() if len(specs) > 1]
    blocks = [('**', shared)] if shared else []
    blocks += [(name, [s for s in specs if len(seen[s.name]) == 1]) for name, specs in sections]
    lines = [f'# {line}' if line else '#' for line in title.splitlines()]
    for node_name, specs in blocks:
        lines += ['', f'/{node_name}:', '  ros__parameters:' + ('' if specs else ' {}')]
        for spec in specs:
            lines += [f'    # {spec.help_text()}', f'    {spec.name}: {yaml_value(spec.default)}']
    return '\n'.join(lines) + '\n'

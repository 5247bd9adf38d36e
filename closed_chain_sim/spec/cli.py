"""The command line of a run, generated from its spec: one option per field, in one argument
group per section, with the field's type, choices, help text and default (``--help`` shows it).

:func:`add_spec_arguments` adds the options to a parser; :func:`spec_from_args` builds the spec of
the parsed options. The defaults shown are those of a base spec (``--from-bag``: the bag's own
run; else every field's default), and options given on top change only what they name.
"""

from __future__ import annotations

import argparse
from typing import Any, Protocol, TypeVar

from .param import ParamSpec, ParamValue
from .run import RunSpec, fields_of, flat, with_values

__all__ = ['add_option', 'add_spec_arguments', 'spec_from_args']

S = TypeVar('S', bound=RunSpec)


class ArgumentContainer(Protocol):
    """A parser or an argument group."""

    def add_argument(self, *name_or_flags: str, **kwargs: Any) -> argparse.Action: ...


def add_option(parser: ArgumentContainer, spec: ParamSpec[ParamValue], flag: str = '', *,
               default: ParamValue | None = None, note: str = '') -> argparse.Action:
    """Add ``flag`` (default ``--<name>``) for ``spec``: its type, choices and help text, ending
    with the default shown (``default``, else the spec's; with ``note`` and no default, what the
    default is). An option not given is absent from the namespace (``argparse.SUPPRESS``)."""
    kind = spec.kind
    shown = spec.default if default is None else default
    kwargs: dict[str, Any] = {'dest': spec.name, 'default': argparse.SUPPRESS}
    metavar = spec.unit.upper() if spec.unit.isalpha() else spec.name.upper()
    if kind in ('float', 'int'):
        kwargs.update(type=float if kind == 'float' else int, metavar=metavar)
    elif kind == 'bool':
        kwargs['action'] = argparse.BooleanOptionalAction
    elif kind == 'float_list':
        kwargs.update(type=float, nargs=spec.length or '+', metavar=metavar)
    elif kind == 'str_list':
        kwargs['nargs'] = '+'
    if spec.choices:
        kwargs['choices'] = list(spec.choices)
    value = note if note and default is None else (' '.join(map(str, shown)) if isinstance(shown, tuple) else shown)
    kwargs['help'] = f'{spec.help_text(choices=False)} (default: {value})'.replace('%', '%%')
    return parser.add_argument(flag or f'--{spec.name.replace("_", "-")}', **kwargs)


def add_spec_arguments(parser: argparse.ArgumentParser, cls: type[RunSpec], base: RunSpec | None = None) -> None:
    """One option per field of ``cls``, grouped by section; the defaults shown are ``base``'s
    values (``base`` None: the fields' own defaults)."""
    values = flat(base) if base is not None else {}
    groups: dict[str, ArgumentContainer] = {}
    for f in fields_of(cls):
        if f.section not in groups:
            groups[f.section] = parser.add_argument_group(f'{f.section} ({cls.ROBOT} run spec section)')
        add_option(groups[f.section], f.info.spec, f.info.flag, default=values.get(f.name, f.default),
                   note=f.info.note)


def spec_from_args(cls: type[S], args: argparse.Namespace, base: S | None = None) -> S:
    """The spec of parsed options: ``base`` (default: every field at its default) with the
    options given on the command line.

    Raises:
        ParameterError: a bad value or combination (the option named).
    """
    given = {f.name: vars(args)[f.name] for f in fields_of(cls) if f.name in vars(args)}
    return with_values(base if base is not None else cls(), given)

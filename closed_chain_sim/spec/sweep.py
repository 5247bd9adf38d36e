"""The grid of a sweep: a base run and values for any of its fields, expanded into every
combination, each a validated spec, before anything runs.

``grid({'plant.friction': [0.6, 1.0], 'plan.duration': [20, 40]}, base)`` gives four specs (the
product, the first key varying slowest); a key is a field's path or flat name. A bad value or
combination is named with the combination that makes it, all of them at once.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import TypeVar

from closed_chain_sim.core.errors import ParameterError

from .run import RunSpec, field_named, with_values

__all__ = ['SweepError', 'grid']

S = TypeVar('S', bound=RunSpec)


class SweepError(ParameterError):
    """Combinations of a sweep that are not runs; :attr:`problems` lists (combination, reason)."""

    def __init__(self, problems: list[tuple[dict[str, object], str]]) -> None:
        self.problems = problems
        lines = [f'{_text(combination)}: {reason}' for combination, reason in problems]
        super().__init__(f'{len(problems)} bad combination(s) of the sweep:\n  ' + '\n  '.join(lines))


def _text(combination: Mapping[str, object]) -> str:
    return '{' + ', '.join(f'{k}: {v!r}' for k, v in combination.items()) + '}' if combination else 'the base run'


def grid(values: Mapping[str, Sequence[object]], base: S) -> list[S]:
    """Every combination of ``values`` on top of ``base``, as validated specs.

    Raises:
        SweepError: an unknown key, an empty list, a bad value or combination, or two
            combinations that are one run (the same run name); every problem is named.
    """
    problems: list[tuple[dict[str, object], str]] = []
    keys = list(values)
    for key in keys:
        try:
            field_named(type(base), key)
        except ParameterError as err:
            problems.append(({key: values[key]}, str(err)))
        if isinstance(values[key], (str, bytes)) or not isinstance(values[key], Sequence) or not values[key]:
            problems.append(({key: values[key]}, 'expected a non-empty list of values'))
    if problems:
        raise SweepError(problems)
    specs: list[S] = []
    names: dict[str, dict[str, object]] = {}
    for combo in itertools.product(*(values[k] for k in keys)):
        combination = dict(zip(keys, combo, strict=True))
        try:
            spec = with_values(base, combination)
            name = spec.run_name()
        except ParameterError as err:
            problems.append((combination, str(err)))
            continue
        if name in names:
            problems.append((combination, f'the same run as {_text(names[name])} ({name})'))
            continue
        names[name] = combination
        specs.append(spec)
    if problems:
        raise SweepError(problems)
    return specs

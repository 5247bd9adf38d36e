"""A sweep spec: a YAML file naming a robot, a base run, and the runs to make from it.

::

    robot: octopod                 # a registered robot (run_graph <robot>)
    table: output/sweeps/sizing.parquet   # optional: the results table (default: beside the spec)
    base:                          # the base run: any option of `run_graph <robot>`, by flat name
      graph: dynamics              # or section path (plan.duration); default: every option's default
      gamma_f: 0.75
    runs:                          # optional: a list of partial runs (options that go together,
      - {surface: z, curve: [line]}                                # e.g. a surface and its curve)
      - {surface: z - 0.1*x, curve: [gamma, '0', 0.1*gamma]}
    grid:                          # optional: lists of values, every combination of them
      duration: [10.0, 20.0]       # (the first key varying slowest)
      force_distribution: [min_norm, contact_qp]

Each combination is ``base`` + one entry of ``runs`` + one point of ``grid`` (the product, the
runs outermost); every one is validated (:func:`closed_chain_sim.spec.sweep.grid` on the run
spec's own bounds and checks, then the robot's :attr:`SweepSupport.check`) before anything runs,
and a bad one is refused naming its combination, all of them at once.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import yaml

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.graph.registry import Robot, robot
from closed_chain_sim.spec.files import spec_data
from closed_chain_sim.spec.run import RunSpec, field_named, with_values
from closed_chain_sim.spec.sweep import SweepError, grid

__all__ = ['KEYS', 'Combination', 'SweepSpec', 'load_sweep', 'sweep_from_data']

#: the keys of a sweep spec file
KEYS = ('robot', 'table', 'base', 'runs', 'grid')


@dataclass(frozen=True)
class Combination:
    """One run of a sweep: its place in the sweep, the values it was given, and its validated spec.

    Attributes:
        index: 0-based position in the sweep (runs outermost, then the grid's product).
        values: the options this combination sets on top of the base (from ``runs`` and ``grid``).
        spec: the run's validated spec.
        run_name: the run's name (unique in a sweep): the key of its row.
    """

    index: int
    values: Mapping[str, object]
    spec: RunSpec
    run_name: str = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'run_name', self.spec.run_name())  # the key of its row: unique in a sweep


@dataclass(frozen=True)
class SweepSpec:
    """A loaded, validated sweep.

    Attributes:
        robot: the registry entry of the swept robot.
        base: the base run.
        combinations: every run of the sweep, validated.
        swept: the options the combinations vary (flat names, in the order given).
        table: the results table named by the file ('' if none).
        text: the spec's YAML text (recorded in the table).
    """

    robot: Robot[Any]
    base: RunSpec
    combinations: tuple[Combination, ...]
    swept: tuple[str, ...]
    table: str
    text: str

    def digest(self) -> str:
        """A digest of what the sweep runs (every combination's whole spec, in order): a table made
        by a sweep with another digest is not resumed by this one."""
        h = hashlib.sha256()
        for c in self.combinations:
            h.update(json.dumps(spec_data(c.spec), sort_keys=True).encode())
        return h.hexdigest()[:16]


def _mapping(value: object, where: str) -> Mapping[str, object]:
    if value is None:
        return {}
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        msg = f'{where}: expected a mapping of option names to values'
        raise ParameterError(msg)
    return value


def _flat_name(spec: RunSpec, key: str, where: str) -> str:
    try:
        return field_named(type(spec), key).name
    except ParameterError as err:
        msg = f'{where}: {err}'
        raise ParameterError(msg) from err


def sweep_from_data(data: object, *, where: str = 'sweep spec', text: str = '') -> SweepSpec:
    """The sweep of a parsed sweep spec (module docstring).

    Raises:
        ParameterError: not a sweep spec (unknown or missing keys, wrong types), an unknown robot
            or option, a bad base run.
        SweepError: bad combinations (each named with its reason), or an empty ``runs`` list or
            grid list.
    """
    if not isinstance(data, Mapping):
        msg = f'{where}: expected a mapping with keys {list(KEYS)}'
        raise ParameterError(msg)
    unknown = sorted(set(map(str, data)) - set(KEYS))
    if unknown:
        msg = f'{where}: unknown key(s) {unknown}; valid: {list(KEYS)}'
        raise ParameterError(msg)
    if not isinstance(data.get('robot'), str):
        msg = f'{where}: robot: expected the name of a robot'
        raise ParameterError(msg)
    entry = robot(str(data['robot']))
    if entry.sweep is None:
        msg = f'{where}: robot {entry.name!r} registers no sweep support (figures, library path)'
        raise ParameterError(msg)
    try:
        base = with_values(entry.spec(), _mapping(data.get('base'), f'{where}: base'))
    except ParameterError as err:
        msg = f'{where}: base: {err}'
        raise ParameterError(msg) from err
    runs = data.get('runs', [{}])
    if isinstance(runs, (str, bytes)) or not isinstance(runs, Sequence):
        msg = f'{where}: runs: expected a list of mappings of options'
        raise ParameterError(msg)
    if not runs:
        raise SweepError([({'runs': []}, 'expected a non-empty list of runs')])
    points = _mapping(data.get('grid'), f'{where}: grid')
    grid_keys = {_flat_name(base, k, f'{where}: grid') for k in points}
    combos: list[Combination] = []
    problems: list[tuple[dict[str, object], str]] = []
    swept: dict[str, None] = {}
    for i, entry_values in enumerate(runs):
        run = _mapping(entry_values, f'{where}: runs[{i}]')
        clash = sorted({_flat_name(base, k, f'{where}: runs[{i}]') for k in run} & grid_keys)
        if clash:
            problems.append((dict(run), f'runs[{i}] sets {clash}, which the grid sweeps'))
            continue
        swept.update(dict.fromkeys(_flat_name(base, k, where) for k in run))
        try:
            start = with_values(base, run)
            specs = grid(cast('Mapping[str, Sequence[object]]', points), start)  # its lists checked by grid
        except SweepError as err:
            problems += [({**run, **c}, reason) for c, reason in err.problems]
            continue
        except ParameterError as err:
            problems.append((dict(run), str(err)))
            continue
        for spec, point in zip(specs, _points(points), strict=True):
            combos.append(Combination(len(combos), {**run, **point}, spec))
    swept.update(dict.fromkeys(_flat_name(base, k, where) for k in points))
    problems += _check(entry, combos)
    if problems:
        raise SweepError(problems)
    return SweepSpec(entry, base, tuple(combos), tuple(swept), str(data.get('table') or ''), text)


def _points(points: Mapping[str, object]) -> list[dict[str, object]]:
    """The grid's combinations in :func:`closed_chain_sim.spec.sweep.grid`'s order (its lists
    checked by it)."""
    keys = list(points)
    lists = [list(cast('Sequence[object]', points[k])) for k in keys]
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*lists)]


def _check(entry: Robot[Any], combos: list[Combination]) -> list[tuple[dict[str, object], str]]:
    """The combinations the robot's own check refuses, and two combinations that are one run."""
    problems: list[tuple[dict[str, object], str]] = []
    seen: dict[str, Combination] = {}
    check = entry.sweep.check if entry.sweep is not None else None
    for c in combos:
        name = c.run_name
        if name in seen:
            problems.append((dict(c.values), f'the same run as {dict(seen[name].values)} ({name})'))
            continue
        seen[name] = c
        if check is not None:
            try:
                check(c.spec)
            except ParameterError as err:
                problems.append((dict(c.values), str(err)))
    return problems


def load_sweep(path: Path | str) -> SweepSpec:
    """The sweep of a sweep spec file.

    Raises:
        FileNotFoundError: no such file.
        ParameterError: not valid YAML, or as :func:`sweep_from_data` (the file named).
    """
    path = Path(path)
    text = path.read_text()
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        msg = f'{path}: not valid YAML: {err}'
        raise ParameterError(msg) from err
    return sweep_from_data(data, where=str(path), text=text)

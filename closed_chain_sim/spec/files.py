"""A run spec as YAML: written beside every bag (``run_spec.yaml``, next to ``metadata.yaml``), so
a bag says exactly how it was made, and read back to re-run it (``run_graph --from-bag``).

The file holds every field, defaults included (a later change of a default does not change what
an old bag's spec means)::

    format: closed_chain_sim/run_spec/1
    robot: octopod
    run_name: line_plane_40s_dynamic
    spec:
      robot: {L_s: 0.22, robot_description: ''}
      plan: {surface: z, curve: [line], gamma_f: 3.0, duration: 40.0, ...}
      ...
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TypeVar

import yaml

from closed_chain_sim.core.errors import ParameterError

from .run import RunSpec, fields_of, items, with_values

__all__ = ['FORMAT', 'SPEC_FILE', 'read_spec_file', 'spec_data', 'spec_from_data', 'spec_text']

S = TypeVar('S', bound=RunSpec)
FORMAT = 'closed_chain_sim/run_spec/1'
#: the spec's file in a bag directory
SPEC_FILE = 'run_spec.yaml'


def spec_data(spec: RunSpec) -> dict[str, object]:
    """The YAML document of ``spec``: format, robot, run name and every field by section."""
    sections: dict[str, dict[str, object]] = {}
    for f, value in items(spec):
        sections.setdefault(f.section, {})[f.name] = list(value) if isinstance(value, tuple) else value
    return {'format': FORMAT, 'robot': spec.ROBOT, 'run_name': spec.run_name(), 'spec': sections}


def spec_text(spec: RunSpec) -> str:
    """``spec`` as the text of a ``run_spec.yaml``."""
    head = ('# How this run was made (closed_chain_sim run spec). Re-run it with\n'
            '#   run_graph --from-bag <this bag> [--output-dir DIR] [other options]\n')
    body: str = yaml.safe_dump(spec_data(spec), sort_keys=False, default_flow_style=None, width=100)
    return head + body


def read_spec_file(path: Path | str) -> dict[str, object]:
    """The YAML document of a ``run_spec.yaml`` (or of a bag directory holding one).

    Raises:
        FileNotFoundError: no such file (a bag recorded without a spec).
        ParameterError: not a run spec of this format.
    """
    path = Path(path)
    if path.is_dir():
        path = path / SPEC_FILE
    data = yaml.safe_load(path.read_text())
    if not isinstance(data, dict) or data.get('format') != FORMAT or not isinstance(data.get('spec'), dict):
        msg = f'{path}: not a run spec (expected format {FORMAT!r} with a spec mapping)'
        raise ParameterError(msg)
    return data


def spec_from_data(cls: type[S], data: Mapping[str, object], *, where: str = 'run spec') -> S:
    """The spec of ``cls`` from a document of :func:`spec_data` (or just its ``spec`` mapping):
    every field validated, fields not given at their default.

    Raises:
        ParameterError: another robot's spec, an unknown section or field (the valid ones
            listed), or a bad value (the option named).
    """
    robot = data.get('robot')
    if 'spec' in data and robot != cls.ROBOT:
        msg = f'{where}: a {robot!r} run, not a {cls.ROBOT!r} one'
        raise ParameterError(msg)
    body = data.get('spec', data)
    if not isinstance(body, Mapping):
        msg = f'{where}: spec: expected a mapping of sections'
        raise ParameterError(msg)
    known: dict[str, set[str]] = {f.section: set() for f in fields_of(cls)}
    for f in fields_of(cls):
        known[f.section].add(f.name)
    values: dict[str, object] = {}
    for section, fields in body.items():
        if section not in known:
            msg = f'{where}: unknown section {section!r}; valid: {list(known)}'
            raise ParameterError(msg)
        if not isinstance(fields, Mapping):
            msg = f'{where}: {section}: expected a mapping of fields'
            raise ParameterError(msg)
        for name, value in fields.items():
            if name not in known[section]:
                msg = f'{where}: unknown field {section}.{name}; valid: {sorted(known[section])}'
                raise ParameterError(msg)
            values[f'{section}.{name}'] = value
    return with_values(cls(), values)

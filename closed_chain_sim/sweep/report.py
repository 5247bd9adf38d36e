"""The report of a sweep's results table: the design table and the standard plots.

The design table gives, for each actuator and each body (the figures of groups
:data:`~closed_chain_sim.sweep.figures.DESIGN_GROUPS`), the worst case over the sweep's ``ok``
runs (or ``ok`` and ``failed``) of every quantity (peak torque, peak rate, peak force, ...) and the run that causes it,
named by its swept options. The plots show a metric over one swept option (a line), or over two
(lines of the first, one per value of the second, and a heat map), the others reduced to their
worst case (the largest value), since sizing asks for the worst. The metrics are the figures that
are not per actuator or body, and for each design quantity its worst case over the subjects
(``worst_actuator_peak_tau``: the largest peak torque of any actuator).

Everything is read from the table (its rows and its metadata): the report needs no robot package.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from closed_chain_sim.core.errors import ParameterError

from .figures import DESIGN_GROUPS
from .table import read_meta, read_rows

__all__ = ['DesignEntry', 'Metric', 'design_table', 'format_design_table', 'metrics', 'plot_metric', 'used',
           'varying', 'write_report']


@dataclass(frozen=True)
class Metric:
    """A plotted quantity: a figure column, or the worst case of a design quantity over its
    subjects (``columns`` holds several)."""

    name: str
    label: str
    unit: str
    columns: tuple[str, ...]

    def value(self, row: Mapping[str, object]) -> float:
        """The metric of one row (NaN if none of its columns has a value)."""
        values = [float(v) for c in self.columns if isinstance(v := row.get(c), (int, float)) and math.isfinite(v)]
        return max(values) if values else math.nan


@dataclass(frozen=True)
class DesignEntry:
    """One line of the design table: the worst case of a quantity of a subject."""

    group: str
    subject: str
    quantity: str
    unit: str
    worst: float
    run: Mapping[str, object] | None


def _figures(meta: Mapping[str, object]) -> list[dict[str, str]]:
    figures = meta.get('figures')
    return [dict(f) for f in figures] if isinstance(figures, list) else []


def _slug(text: str) -> str:
    return re.sub(r'[^a-z0-9]+', '_', text.lower()).strip('_')


def metrics(meta: Mapping[str, object]) -> list[Metric]:
    """The plotted metrics of a table: each design quantity's worst case over its subjects, then
    each figure outside the design groups."""
    figures = _figures(meta)
    out: dict[str, Metric] = {}
    for f in figures:
        if f['group'] in DESIGN_GROUPS:
            name = f'worst_{f["group"]}_{_slug(f["quantity"])}'
            before = out.get(name)
            columns = (*before.columns, f['name']) if before else (f['name'],)
            out[name] = Metric(name, f'{f["quantity"]}, worst {f["group"]}', f['unit'], columns)
    for f in figures:
        if f['group'] not in DESIGN_GROUPS:
            out[f['name']] = Metric(f['name'], f['description'], f['unit'], (f['name'],))
    return list(out.values())


def used(rows: Sequence[Mapping[str, object]], *, include_failed: bool = False) -> list[Mapping[str, object]]:
    """The rows a report reads: the ``ok`` ones, and with ``include_failed`` the ``failed`` ones
    too (their figures are those of the part that ran, or of a fallback: docs/sweeps.md)."""
    statuses = ('ok', 'failed') if include_failed else ('ok',)
    return [r for r in rows if r.get('status') in statuses]


def _key(value: object) -> object:
    """A hashable, printable form of an option's value (lists as tuples)."""
    return tuple(value) if isinstance(value, list) else value


def varying(rows: Sequence[Mapping[str, object]], options: Sequence[str]) -> list[str]:
    """The options among ``options`` that take more than one value in ``rows``, less those that
    vary together with an earlier one (one value of it for each of the other's, e.g. a surface
    and the curve on it): one axis each."""
    out: list[str] = []
    for o in options:
        values = [_key(r.get(o)) for r in rows]
        n = len(set(values))
        if n < 2:
            continue
        if any(len(set(zip((_key(r.get(k)) for r in rows), values, strict=True))) == n
               == len({_key(r.get(k)) for r in rows}) for k in out):
            continue  # one value for each of k's: k's axis shows it
        out.append(o)
    return out


def design_table(rows: Sequence[Mapping[str, object]], meta: Mapping[str, object]) -> list[DesignEntry]:
    """The worst case (largest value) of each design figure over ``rows``, with its row."""
    out = []
    for f in _figures(meta):
        if f['group'] not in DESIGN_GROUPS:
            continue
        best: tuple[float, Mapping[str, object] | None] = (math.nan, None)
        for r in rows:
            v = r.get(f['name'])
            if isinstance(v, (int, float)) and math.isfinite(v) and not v <= best[0]:
                best = (float(v), r)
        if best[1] is not None:
            out.append(DesignEntry(f['group'], f['subject'], f['quantity'], f['unit'], best[0], best[1]))
    return out


def _run_text(row: Mapping[str, object], swept: Sequence[str]) -> str:
    values = ', '.join(f'{o}={_key(row.get(o))!s}' for o in swept)
    return f'#{row["index"]} {values or row["run_name"]}'


def format_design_table(entries: Sequence[DesignEntry], swept: Sequence[str]) -> str:
    """The design table as text: per group, a line per subject, a column per quantity (its worst
    value and the run causing it, ``#<index>``); then those runs by their swept options."""
    if not entries:
        return 'design table: no run has a design figure'
    lines: list[str] = []
    runs: dict[int, Mapping[str, object]] = {}
    for group in dict.fromkeys(e.group for e in entries):
        mine = [e for e in entries if e.group == group]
        quantities = list(dict.fromkeys((e.quantity, e.unit) for e in mine))
        subjects = list(dict.fromkeys(e.subject for e in mine))
        cells = {(e.subject, e.quantity): f'{e.worst:.4g} (#{e.run["index"]})' for e in mine if e.run is not None}
        runs.update({int(str(e.run['index'])): e.run for e in mine if e.run is not None})
        head = [group, *(f'{q} [{u}]' if u else q for q, u in quantities)]
        table = [head, *([s, *(cells.get((s, q), '-') for q, _ in quantities)] for s in subjects)]
        widths = [max(len(row[i]) for row in table) for i in range(len(head))]
        lines += ['  '.join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip() for row in table]
        lines.append('')
    lines.append('runs:')
    lines += [f'  {_run_text(runs[k], swept)}' for k in sorted(runs)]
    return '\n'.join(lines)


def _axis(values: Sequence[object]) -> tuple[list[object], bool]:
    """The distinct values of an option in order (sorted if numbers), and whether they are numbers."""
    distinct = list(dict.fromkeys(_key(v) for v in values))
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in distinct)
    return (sorted(distinct) if numeric else distinct), numeric  # type: ignore[type-var]


def _reduce(rows: Sequence[Mapping[str, object]], metric: Metric, keys: Sequence[str]
            ) -> dict[tuple[object, ...], float]:
    """The worst (largest) value of ``metric`` for each combination of ``keys``, over the others."""
    out: dict[tuple[object, ...], float] = {}
    for r in rows:
        k = tuple(_key(r.get(o)) for o in keys)
        v = metric.value(r)
        if math.isfinite(v):
            out[k] = v if k not in out else max(out[k], v)
    return out


def plot_metric(rows: Sequence[Mapping[str, object]], metric: Metric, options: Sequence[str], out: Path,
                title: str = '') -> list[Path]:
    """The plots of ``metric`` over ``options`` (one: a line; two or more: lines of the first per
    value of the second, and a heat map of the two, the others at their worst) of ``rows`` into
    ``out``."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    ok = list(rows)
    if not options or not ok or not any(math.isfinite(metric.value(r)) for r in ok):
        return []
    out.mkdir(parents=True, exist_ok=True)
    x, rest = options[0], list(options[1:])
    others = f' (worst over {", ".join(rest[1:])})' if len(rest) > 1 else ''
    unit = f' [{metric.unit}]' if metric.unit else ''
    xs, numeric = _axis([r.get(x) for r in ok])
    paths = []
    fig, ax = plt.subplots(figsize=(7, 4.5), layout='constrained')
    series = _axis([r.get(rest[0]) for r in ok])[0] if rest else [None]
    table = _reduce(ok, metric, [x, *rest[:1]])
    for s in series:
        ys = [table.get((v, s) if rest else (v,), math.nan) for v in xs]
        pos = xs if numeric else list(range(len(xs)))
        ax.plot(pos, ys, 'o-', label=f'{rest[0]} = {s!s}' if rest else None)  # type: ignore[arg-type]
    if not numeric:
        ax.set_xticks(range(len(xs)), [str(v) for v in xs], rotation=20, ha='right')
    ax.set_xlabel(x)
    ax.set_ylabel(f'{metric.label}{unit}')
    ax.grid(True, alpha=0.3)
    if rest:
        ax.legend(fontsize='small')
    ax.set_title(f'{title}{metric.name}{others}', fontsize=9)
    paths.append(out / f'lines_{metric.name}.png')
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    if rest:
        grid = np.array([[table.get((v, s), math.nan) for v in xs] for s in series], dtype=np.float64)
        fig, ax = plt.subplots(figsize=(7, 4.5), layout='constrained')
        image = ax.imshow(grid, aspect='auto', origin='lower', cmap='viridis')
        ax.set_xticks(range(len(xs)), [str(v) for v in xs], rotation=20, ha='right')
        ax.set_yticks(range(len(series)), [str(v) for v in series])
        for (i, j), v in np.ndenumerate(grid):
            if math.isfinite(v):
                ax.text(j, i, f'{v:.3g}', ha='center', va='center', fontsize=7, color='w')
        ax.set_xlabel(x)
        ax.set_ylabel(rest[0])
        fig.colorbar(image, ax=ax, label=f'{metric.label}{unit}')
        ax.set_title(f'{title}{metric.name}{others}', fontsize=9)
        paths.append(out / f'heatmap_{metric.name}.png')
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths


def write_report(table: Path | str, out: Path | str | None = None, *, names: Sequence[str] = (),
                 options: Sequence[str] = (), include_failed: bool = False) -> tuple[str, list[Path]]:
    """The design table (text) and the plots of a results table.

    Args:
        table: the ``.parquet`` table.
        out: the folder of the plots (default ``<table stem>_report`` beside the table).
        names: the metrics to plot (default: :func:`metrics`).
        options: the options on the axes (default: the swept options that vary among the rows).
        include_failed: read the ``failed`` rows too (default: the ``ok`` rows alone).

    Raises:
        FileNotFoundError: no such table.
        ParameterError: not a results table, an unknown metric or option.
    """
    table = Path(table)
    meta = read_meta(table)
    rows = read_rows(table)
    swept = [str(s) for s in meta.get('swept', [])]  # type: ignore[attr-defined]
    known = {m.name: m for m in metrics(meta)}
    figure_names = {f['name']: f for f in _figures(meta)}
    chosen: list[Metric] = []
    for name in names:
        if name in known:
            chosen.append(known[name])
        elif name in figure_names:
            f = figure_names[name]
            chosen.append(Metric(name, f['description'], f['unit'], (name,)))
        else:
            msg = f'--metric {name!r}: not a metric of {table}; valid: {sorted(known)} or a figure column'
            raise ParameterError(msg)
    columns = set(rows[0]) if rows else set()
    unknown = [o for o in options if o not in columns]
    if unknown:
        msg = f'--x/--y {unknown}: not options of {table}; swept: {swept}'
        raise ParameterError(msg)
    read = used(rows, include_failed=include_failed)
    axes = list(options) or varying(read, swept)
    counts = {s: sum(r.get('status') == s for r in rows) for s in ('ok', 'failed', 'refused')}
    head = (f'{table}: {len(rows)} of {meta.get("combinations")} runs of a {meta.get("robot")} sweep '
            f'({", ".join(f"{k} {v}" for k, v in counts.items())}); swept: {", ".join(swept) or "nothing"}')
    which = 'ok and failed runs' if include_failed else 'ok runs'
    text = '\n'.join([head, f'design table: the worst case over the {which}', '',
                      format_design_table(design_table(read, meta), swept)])
    folder = Path(out) if out is not None else table.with_name(f'{table.stem}_report')
    paths: list[Path] = []
    for m in chosen or known.values():
        paths += plot_metric(read, m, axes, folder)
    return text, paths

"""The results table of a sweep: one Parquet file, a row per run, that survives being killed.

Columns: ``index`` (the combination's place in the sweep), ``run_name`` (the row's key),
``status`` (``ok`` / ``refused`` / ``failed``), ``message``, ``wall_time`` [s], ``bag`` ('' without
``--keep-bags``), then every named option of the robot's run spec (the run's parameters, typed
as declared: floats, integers, strings, booleans, lists), then the robot's figures of merit
(float64, NaN where a run has none). The file's metadata (key :data:`META_KEY`) holds the robot,
the sweep's digest and YAML text, the swept options and each figure's unit, group and subject,
so a report needs the table alone.

Finished rows go first to a journal beside the table (``<table>.journal``: one JSON line per row,
written and fsync'ed as each run ends); the table is rewritten from the table and the journal
every :data:`COMPACT_ROWS` rows or :data:`COMPACT_SECONDS` seconds and at the end, to a temporary
file that replaces it atomically, and the journal then restarts empty. Killed at any moment
(SIGKILL), what is on disk is a complete table and a journal whose last line may be torn: the
next start keeps every complete row (the last of one run name wins) and runs the others, so the
table ends with exactly one row per combination.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.spec.run import RunSpec, fields_of, flat

from .figures import Figure

__all__ = ['COMPACT_ROWS', 'COMPACT_SECONDS', 'FIXED_COLUMNS', 'META_KEY', 'ResultTable', 'read_meta', 'read_rows']

META_KEY = b'closed_chain_sim.sweep'
FORMAT = 'closed_chain_sim/sweep_table/1'
#: the columns every table has, before the parameters and the figures
FIXED_COLUMNS = ('index', 'run_name', 'status', 'message', 'wall_time', 'bag')
COMPACT_ROWS = 25
COMPACT_SECONDS = 60.0
_KIND_TYPES = {'float': pa.float64(), 'int': pa.int64(), 'str': pa.string(), 'bool': pa.bool_(),
               'float_list': pa.list_(pa.float64()), 'str_list': pa.list_(pa.string())}


def parameter_columns(cls: type[RunSpec]) -> list[tuple[str, pa.DataType]]:
    """(name, Arrow type) of the named options of ``cls`` (what a run computes depends on)."""
    return [(f.name, _KIND_TYPES[f.info.spec.kind]) for f in fields_of(cls) if f.info.named]


def parameter_values(spec: RunSpec) -> dict[str, object]:
    """The named options of ``spec`` by name (tuples as lists, as the table holds them)."""
    names = {f.name for f in fields_of(type(spec)) if f.info.named}
    return {k: list(v) if isinstance(v, tuple) else v for k, v in flat(spec).items() if k in names}


def _schema(cls: type[RunSpec], figures: Sequence[Figure], meta: Mapping[str, object]) -> pa.Schema:
    fixed = [('index', pa.int64()), ('run_name', pa.string()), ('status', pa.string()), ('message', pa.string()),
             ('wall_time', pa.float64()), ('bag', pa.string())]
    columns = [*fixed, *parameter_columns(cls), *((f.name, pa.float64()) for f in figures)]
    names = [c for c, _ in columns]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        msg = f'{cls.ROBOT}: column(s) {twice} are both an option and a figure (or a fixed column)'
        raise TypeError(msg)
    return pa.schema(columns, metadata={META_KEY: json.dumps(meta).encode()})


def read_meta(path: Path | str) -> dict[str, object]:
    """The sweep metadata of a results table (module docstring).

    Raises:
        FileNotFoundError: no such file.
        ParameterError: not a results table of a sweep.
    """
    try:
        schema = pq.read_schema(path)
    except pa.ArrowInvalid as err:
        msg = f'{path}: not a Parquet file: {err}'
        raise ParameterError(msg) from err
    raw = (schema.metadata or {}).get(META_KEY)
    meta = json.loads(raw) if raw else None
    if not isinstance(meta, dict) or meta.get('format') != FORMAT:
        msg = f'{path}: not a results table of a sweep (no {META_KEY.decode()} metadata of format {FORMAT})'
        raise ParameterError(msg)
    return meta


def read_rows(path: Path | str) -> list[dict[str, object]]:
    """Every row of a results table, in index order."""
    rows: list[dict[str, object]] = pq.read_table(path).to_pylist()
    return sorted(rows, key=lambda r: int(str(r['index'])))


class ResultTable:
    """The results table of one sweep, opened to add rows (module docstring).

    Args:
        path: the ``.parquet`` file.
        cls: the robot's run spec class (the parameter columns).
        figures: the robot's figures (the figure columns).
        meta: the sweep's metadata (``robot``, ``digest``, ``swept``, ``spec``); ``figures`` and
            ``format`` are added.
        overwrite: start afresh (drop an existing table and journal of any sweep).

    Raises:
        ParameterError: ``path`` holds the table of another sweep (another digest), or is not a
            results table, and not ``overwrite``.
    """

    def __init__(self, path: Path | str, cls: type[RunSpec], figures: Sequence[Figure], meta: Mapping[str, object],
                 *, overwrite: bool = False) -> None:
        self.path = Path(path)
        self.journal = self.path.with_name(self.path.name + '.journal')
        self.meta = {**meta, 'format': FORMAT, 'figures': [asdict(f) for f in figures]}
        self.schema = _schema(cls, figures, self.meta)
        self.rows: dict[str, dict[str, object]] = {}
        self._since = 0
        self._last = time.monotonic()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if overwrite:
            for p in (self.path, self.journal):
                p.unlink(missing_ok=True)
        self._load()
        self._fd = os.open(self.journal, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        if os.fstat(self._fd).st_size == 0:
            self._write_line({'journal': FORMAT, 'digest': self.meta['digest']})

    # ------------------------------------------------------------------ resume
    def _load(self) -> None:
        digest = self.meta['digest']
        if self.path.exists():
            theirs = read_meta(self.path).get('digest')
            if theirs != digest:
                msg = (f'{self.path} holds the results of another sweep (digest {theirs}, this one {digest}): '
                       'give another table (--table) or --overwrite')
                raise ParameterError(msg)
            for row in read_rows(self.path):
                self.rows[str(row['run_name'])] = row
        if not self.journal.exists():
            return
        lines = self.journal.read_bytes().split(b'\n')
        kept: list[dict[str, object]] = []
        for k, line in enumerate(lines[:-1]):  # the last piece has no newline: empty, or a torn write
            try:
                record = json.loads(line)
            except ValueError:
                continue  # not a whole line (a torn write): not a row
            if k == 0:
                if record.get('digest') != digest:
                    msg = (f'{self.journal} holds rows of another sweep (digest {record.get("digest")}): give '
                           'another table (--table) or --overwrite')
                    raise ParameterError(msg)
                continue
            kept.append(record)
            self.rows[str(record['run_name'])] = record
        if lines[-1]:  # a write torn by a kill: the journal without it, so that appends start on a line
            self._rewrite_journal(kept)

    def _rewrite_journal(self, rows: Iterable[Mapping[str, object]]) -> None:
        tmp = self.journal.with_name(self.journal.name + '.tmp')
        lines = [json.dumps({'journal': FORMAT, 'digest': self.meta['digest']})] + [json.dumps(dict(r)) for r in rows]
        tmp.write_text('\n'.join(lines) + '\n')
        with tmp.open('rb') as f:
            os.fsync(f.fileno())
        os.replace(tmp, self.journal)

    def done(self) -> dict[str, dict[str, object]]:
        """The rows already in the table or the journal, by run name."""
        return dict(self.rows)

    # ------------------------------------------------------------------ adding rows
    def _write_line(self, record: Mapping[str, object]) -> None:
        os.write(self._fd, (json.dumps(dict(record)) + '\n').encode())
        os.fsync(self._fd)

    def add(self, row: Mapping[str, object]) -> None:
        """Add (or replace, for a run re-run) one finished row: in the journal at once, in the
        table at the next compaction."""
        record = dict(row)
        self._write_line(record)
        self.rows[str(record['run_name'])] = record
        self._since += 1
        if self._since >= COMPACT_ROWS or time.monotonic() - self._last > COMPACT_SECONDS:
            self.compact()

    def compact(self) -> None:
        """Rewrite the table with every row so far (atomically), then restart the journal."""
        rows = sorted(self.rows.values(), key=lambda r: int(str(r['index'])))
        table = pa.Table.from_pylist([{name: r.get(name) for name in self.schema.names} for r in rows],
                                     schema=self.schema)
        tmp = self.path.with_name(self.path.name + '.tmp')
        pq.write_table(table, tmp, compression='zstd')
        with tmp.open('rb') as f:
            os.fsync(f.fileno())
        os.replace(tmp, self.path)
        os.close(self._fd)
        self._rewrite_journal(())
        self._fd = os.open(self.journal, os.O_WRONLY | os.O_APPEND)
        self._since, self._last = 0, time.monotonic()

    def close(self, *, keep_journal: bool = False) -> None:
        """Compact and close; the journal is removed (its rows are in the table) unless asked."""
        self.compact()
        os.close(self._fd)
        if not keep_journal:
            self.journal.unlink(missing_ok=True)

"""The results table: typed columns, a journal that survives a kill, resume by run name, size."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.sweep.spec import sweep_from_data
from closed_chain_sim.sweep.table import FIXED_COLUMNS, META_KEY, ResultTable, parameter_values, read_meta, read_rows
from octopod_ros.runspec import OctopodRun
from octopod_ros.sweep import FIGURES

META = {'robot': 'octopod', 'digest': 'abc', 'swept': ['duration'], 'spec': 'robot: octopod', 'combinations': 3}


def _row(k: int, spec: OctopodRun, rng: np.random.Generator) -> dict[str, object]:
    """A finished row as a worker returns it, with the parameters the sweep adds."""
    row: dict[str, object] = {'index': k, 'run_name': spec.run_name(), 'status': 'ok', 'message': '',
                              'wall_time': float(rng.uniform(1, 5)), 'bag': ''}
    row.update({f.name: float(rng.normal(10.0, 3.0)) for f in FIGURES})
    row.update(parameter_values(spec))
    return row


def _specs(n: int) -> list[OctopodRun]:
    return [OctopodRun.of(duration=10.0 + k, curve=('gamma', '0', f'{k}*gamma'), kp=(1.0 + k, 2.0, 3.0),
                          graph='plant', controller='closed_loop') for k in range(n)]


def test_columns_and_types_round_trip(tmp_path: Path) -> None:
    """Fixed columns, then every named option typed as declared (lists as lists), then the figures
    as float64 (NaN kept); the metadata says what the figures are."""
    rng = np.random.default_rng(7)
    path = tmp_path / 't.parquet'
    specs = _specs(2)
    table = ResultTable(path, OctopodRun, FIGURES, META)
    rows = [_row(k, s, rng) for k, s in enumerate(specs)]
    rows[1]['F12_peak'] = math.nan
    for row in rows:
        table.add(row)
    table.close()
    schema = pq.read_schema(path)
    assert tuple(schema.names[:6]) == FIXED_COLUMNS
    assert schema.field('kp').type == pa.list_(pa.float64())
    assert schema.field('curve').type == pa.list_(pa.string())
    assert schema.field('noslip_iterations').type == pa.int64()
    assert schema.field('F12_peak').type == pa.float64()
    assert 'window' not in schema.names  # how a graph is executed is not a parameter of the run
    back = read_rows(path)
    assert back[0]['kp'] == [1.0, 2.0, 3.0] and back[1]['curve'] == ['gamma', '0', '1*gamma']
    assert back[0]['tau_peak_leg3_theta6'] == rows[0]['tau_peak_leg3_theta6']
    assert math.isnan(back[1]['F12_peak'])
    meta = read_meta(path)
    assert meta['digest'] == 'abc' and meta['figures'][0]['name'] == FIGURES[0].name
    assert not table.journal.exists()


def test_killed_mid_write_keeps_whole_rows(tmp_path: Path) -> None:
    """A kill leaves the last compacted table and a journal whose last line may be torn: reopening
    keeps the table's rows and every whole journal line (no partial row), and appends go on."""
    rng = np.random.default_rng(1)
    path = tmp_path / 't.parquet'
    specs = _specs(3)
    table = ResultTable(path, OctopodRun, FIGURES, META)
    table.add(_row(0, specs[0], rng))
    table.compact()  # row 0 in the table
    table.add(_row(1, specs[1], rng))  # row 1 in the journal only
    os.close(table._fd)  # what a kill leaves: no close(), and a torn third row
    with table.journal.open('ab') as f:
        f.write(b'{"index": 2, "run_name": "' + specs[2].run_name().encode() + b'", "stat')
    again = ResultTable(path, OctopodRun, FIGURES, META)
    assert sorted(again.done()) == sorted(s.run_name() for s in specs[:2])
    again.add(_row(2, specs[2], rng))
    again.close()
    rows = read_rows(path)
    assert [r['index'] for r in rows] == [0, 1, 2]
    assert [r['run_name'] for r in rows] == [s.run_name() for s in specs]


def test_rows_in_table_and_journal_counted_once(tmp_path: Path) -> None:
    """Killed between the table's replacement and the journal's restart: a row in both is one row."""
    rng = np.random.default_rng(2)
    path = tmp_path / 't.parquet'
    spec = _specs(1)[0]
    table = ResultTable(path, OctopodRun, FIGURES, META)
    row = _row(0, spec, rng)
    table.add(row)
    table.compact()
    table._write_line(row)  # the journal again holds the row the table has
    os.close(table._fd)
    again = ResultTable(path, OctopodRun, FIGURES, META)
    again.close()
    assert len(read_rows(path)) == 1


def test_another_sweep_is_not_resumed(tmp_path: Path) -> None:
    path = tmp_path / 't.parquet'
    ResultTable(path, OctopodRun, FIGURES, META).close()
    with pytest.raises(ParameterError, match=r'holds the results of another sweep \(digest abc, this one xyz\)'):
        ResultTable(path, OctopodRun, FIGURES, {**META, 'digest': 'xyz'})
    ResultTable(path, OctopodRun, FIGURES, {**META, 'digest': 'xyz'}, overwrite=True).close()
    assert read_meta(path)['digest'] == 'xyz'
    other = tmp_path / 'other.parquet'
    pq.write_table(pq.read_table(path).replace_schema_metadata({}), other)
    with pytest.raises(ParameterError, match=rf'not a results table of a sweep \(no {META_KEY.decode()}'):
        read_meta(other)


def test_thousand_rows_fit_in_a_megabyte(tmp_path: Path) -> None:
    """1000 octopod rows (every option, 96 figures of random values: the worst case for the
    compression) without bags stay within 1 MB."""
    sweep = sweep_from_data({'robot': 'octopod', 'base': {'graph': 'plant', 'controller': 'closed_loop'},
                             'grid': {'duration': [10.0 + k for k in range(100)], 'friction': [0.5 + 0.1 * k
                                                                                                for k in range(10)]}})
    rng = np.random.default_rng(3)
    path = tmp_path / 't.parquet'
    table = ResultTable(path, OctopodRun, FIGURES, {**META, 'combinations': 1000})
    for c in sweep.combinations:
        row = _row(c.index, c.spec, rng)
        table.rows[c.run_name] = row  # straight in: the journal's fsync per row is not what is measured
    table.close()
    assert len(read_rows(path)) == 1000
    size = path.stat().st_size
    assert size <= 1_000_000, size

"""A sweep killed with SIGKILL halfway resumes and ends with exactly one row per combination."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from closed_chain_sim.sweep.spec import load_sweep

REPO = Path(__file__).resolve().parents[3]
SPEC = """robot: diamond
base: {duration: 0.5}
grid:
  payload_mass: [0.0, 0.1, 0.2, 0.3]
  controller: [none, pd]
"""


def _rows_on_disk(table: Path) -> set[str]:
    """Run names of the whole rows a kill left: the table's and the journal's complete lines."""
    names = {str(n) for n in pq.read_table(table, columns=['run_name']).column('run_name').to_pylist()} \
        if table.exists() else set()
    journal = table.with_name(table.name + '.journal')
    if journal.exists():
        for line in journal.read_bytes().split(b'\n')[1:-1]:
            names.add(json.loads(line)['run_name'])
    return names


def _children(pid: int) -> list[int]:
    out = subprocess.run(['ps', '-o', 'pid=', '--ppid', str(pid)], capture_output=True, text=True, check=False)
    return [int(p) for p in out.stdout.split()]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return Path(f'/proc/{pid}').exists() and 'Z' not in Path(f'/proc/{pid}/stat').read_text().split()[2]


@pytest.mark.slow
def test_sigkill_halfway_then_resume(tmp_path: Path) -> None:
    spec, table = tmp_path / 'sweep.yaml', tmp_path / 'table.parquet'
    spec.write_text(SPEC)
    names = {c.run_name for c in load_sweep(spec).combinations}
    cmd = [sys.executable, '-m', 'closed_chain_sim.sweep', str(spec), '--table', str(table), '-j', '1']
    proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240.0
    journal = table.with_name(table.name + '.journal')
    while not (journal.exists() and journal.read_bytes().count(b'\n') >= 4):  # the header and 3 rows
        assert proc.poll() is None, proc.stderr.read() if proc.stderr else ''
        assert time.monotonic() < deadline, 'the sweep made no 3 rows in time'
        time.sleep(0.05)
    workers = _children(proc.pid)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert workers, 'the pool had no worker process'
    t0 = time.monotonic()
    while any(_alive(w) for w in workers) and time.monotonic() - t0 < 10.0:
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers), 'a worker outlived the killed sweep'
    before = _rows_on_disk(table)
    assert 3 <= len(before) < len(names)
    again = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, check=False, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f'{len(names) - len(before)} run now' in again.stderr
    rows = pq.read_table(table).to_pylist()
    assert sorted(r['run_name'] for r in rows) == sorted(names)  # one row per combination, none twice
    assert sorted(r['index'] for r in rows) == list(range(len(names)))
    assert all(r['status'] == 'ok' for r in rows)
    assert not journal.exists()

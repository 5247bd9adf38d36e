"""A full disk ends the run cleanly (docs/decisions/reliability-disk-full.md).

Before: the recorder died with ``OSError: [Errno 28] No space left on device`` in a FATAL
traceback, the runner exited 1 and the bag folder kept a truncated ``.mcap`` without
``metadata.yaml``. Now the first failed write stops the recording and the graph within seconds,
the run exits 4 with one line ("no space left on <bag> at t = … s; the bag holds 0 … t s") and the
bag is readable: every topic holds the first messages of the same run done in full.

The file system is simulated below the recorder's stream (a file that refuses writes past a byte
budget until the recorder gives back its space reserve), at several moments of a run; a write that
keeps failing (an I/O error) leaves an unfinished bag that ``bag_recover`` restores as a prefix.
"""

from __future__ import annotations

import errno
import re
import shlex
import shutil
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest
from helpers.bagcompare import payloads, unpadded
from helpers.rosutil import RUNNER, subprocess_env

from closed_chain_sim.runtime.bags import bag_writer
from closed_chain_sim.runtime.bags.bag_recover import recover
from closed_chain_sim.runtime.bags.bag_stream import GuardedStream
from closed_chain_sim.runtime.runner import EXIT_BAG_WRITE, main, run_spec
from diamond_ros.runspec import DiamondRun

pytestmark = pytest.mark.ros

RUN = ['diamond', '--duration', '1.0']


class FullDisk:
    """A file that takes ``budget`` bytes, then fails with ``errno_`` (once for ENOSPC: the
    reserve the recorder gives back is room; for good otherwise)."""

    def __init__(self, raw: Any, budget: int, errno_: int) -> None:
        self.raw, self.budget, self.errno = raw, budget, errno_
        self.failed_at: float | None = None

    def write(self, data: Any) -> int:
        if self.budget is not None and len(data) > self.budget:
            self.failed_at = self.failed_at or time.monotonic()
            if self.errno == errno.ENOSPC:
                self.budget = None  # type: ignore[assignment]  # the reserve freed: room from now on
            raise OSError(self.errno, 'No space left on device' if self.errno == errno.ENOSPC else 'I/O error')
        if self.budget is not None:
            self.budget -= len(data)
        return self.raw.write(data)

    def tell(self) -> int:
        return self.raw.tell()

    def close(self) -> None:
        self.raw.close()


@pytest.fixture(scope='module')
def full_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[tuple[int, bytes]]]:
    """The payloads of the run recorded in full."""
    out = tmp_path_factory.mktemp('full')
    return payloads(run_spec(DiamondRun.of(duration=1.0, output_dir=str(out))).bag)


def _inject(monkeypatch: pytest.MonkeyPatch, budget: int, errno_: int) -> list[FullDisk]:
    disks: list[FullDisk] = []

    class Stream(GuardedStream):
        def __init__(self, raw: Any, on_no_space: Any) -> None:
            disks.append(FullDisk(raw, budget, errno_))
            super().__init__(disks[-1], on_no_space)  # type: ignore[arg-type]

    monkeypatch.setattr(bag_writer, 'GuardedStream', Stream)
    return disks


def _is_prefix(bag: Path, full: dict[str, list[tuple[int, bytes]]]) -> int:
    got = payloads(bag)
    for topic, samples in got.items():
        assert unpadded(samples, full[topic]) == full[topic][:len(samples)], topic
    return sum(len(v) for v in got.values())


@pytest.mark.parametrize('budget', [40, pytest.param(20_000, marks=pytest.mark.slow), 120_000],
                         ids=['at_the_header', 'early', 'late'])
def test_no_space_stops_the_run_with_exit_4_and_a_readable_prefix(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str], budget: int,
        full_run: dict[str, list[tuple[int, bytes]]]) -> None:
    disks = _inject(monkeypatch, budget, errno.ENOSPC)
    code = main([*RUN, '--output-dir', str(tmp_path)])
    ended = time.monotonic()
    err = capfd.readouterr().err.strip().splitlines()
    assert code == EXIT_BAG_WRITE, err
    (bag,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    assert disks[0].failed_at is not None and ended - disks[0].failed_at < 5.0
    line = [x for x in err if x.startswith('run_graph:')]
    assert len(line) == 1, err
    m = re.fullmatch(rf'run_graph: no space left on {re.escape(str(bag))} at t = (\d+\.\d+) s; '
                     rf'the bag holds (\d+\.\d+) … (\d+\.\d+) s: exit 4', line[0])
    assert m, line
    t, t0, t1 = map(float, m.groups())
    assert t0 == 0.0 and t1 <= t <= 1.0, line
    assert (bag / 'metadata.yaml').exists() and not (bag / '.space-reserve').exists()
    n = _is_prefix(bag, full_run)
    assert 0 < n < sum(len(v) for v in full_run.values())
    last = max(ts for samples in payloads(bag).values() for ts, _ in samples)
    assert abs(last * 1e-9 - t1) < 1e-9


def test_a_write_that_keeps_failing_leaves_a_bag_the_recover_command_restores(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str],
        full_run: dict[str, list[tuple[int, bytes]]]) -> None:
    _inject(monkeypatch, 300_000, errno.EIO)
    code = main([*RUN, '--output-dir', str(tmp_path)])
    err = capfd.readouterr().err
    (bag,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    assert code == EXIT_BAG_WRITE
    assert f'cannot write {bag}: I/O error at t = ' in err and 'bag_recover' in err, err
    assert not (bag / 'metadata.yaml').exists()
    monkeypatch.undo()
    recover(bag)
    assert 0 < _is_prefix(bag, full_run) < sum(len(v) for v in full_run.values())


def test_a_disk_too_full_for_the_reserve_is_refused_before_the_run(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]) -> None:
    def no_room(fd: int, offset: int, length: int) -> None:
        raise OSError(errno.ENOSPC, 'No space left on device')

    monkeypatch.setattr('os.posix_fallocate', no_room)
    code = main([*RUN, '--output-dir', str(tmp_path)])
    err = capfd.readouterr().err.strip().splitlines()
    assert code == 2
    assert err[-1].startswith('run_graph: error: ') and 'No space left on device' in err[-1], err
    assert not any(p.is_dir() for p in tmp_path.iterdir())


def _tmpfs_works(path: Path) -> bool:
    probe = subprocess.run(['unshare', '-m', 'sh', '-c', f'mount -t tmpfs -o size=64k tmpfs {path}'],
                           capture_output=True, check=False)
    return probe.returncode == 0


@pytest.mark.slow
def test_a_real_full_tmpfs_ends_the_run_with_exit_4_and_a_readable_prefix(
        tmp_path: Path, domain_id: int, full_run: dict[str, list[tuple[int, bytes]]]) -> None:
    mnt = tmp_path / 'small'
    mnt.mkdir()
    if shutil.which('unshare') is None or not _tmpfs_works(mnt):
        pytest.skip('cannot mount a tmpfs in a private mount namespace here (unshare -m)')
    keep = tmp_path / 'kept'
    # a file system of 4.4 MiB: the 4 MiB reserve, then room for about half of the 1 s run
    script = (f'mount -t tmpfs -o size=4400k tmpfs {mnt} && {shlex.join(RUNNER)} {shlex.join(RUN)} '
              f'--output-dir {mnt}; code=$?; cp -r {mnt} {keep}; exit $code')
    start = time.monotonic()
    proc = subprocess.run(['unshare', '-m', 'sh', '-c', script], env=subprocess_env(domain_id), capture_output=True,
                          text=True, timeout=180, check=False)
    assert proc.returncode == EXIT_BAG_WRITE, proc.stdout + proc.stderr
    lines = [x for x in proc.stderr.splitlines() if x.startswith('run_graph:')]
    assert len(lines) == 1 and lines[0].startswith(f'run_graph: no space left on {mnt}/'), proc.stderr
    assert 'Traceback' not in proc.stderr and time.monotonic() - start < 120
    (bag,) = [p for p in keep.iterdir() if p.is_dir()]
    assert 0 < _is_prefix(bag, full_run) < sum(len(v) for v in full_run.values())

"""Timing helpers shared by the benches: best/median wall time, pinning to the idlest core."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np


def timed(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """(best, median) wall time of ``fn()`` over ``repeat`` runs [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), float(np.median(times))


def _idle_ticks() -> dict[int, int]:
    """Idle + iowait ticks per CPU from /proc/stat (empty where unavailable)."""
    try:
        lines = Path('/proc/stat').read_text(encoding='ascii').splitlines()
    except OSError:
        return {}
    out = {}
    for line in lines:
        name, *fields = line.split()
        if name.startswith('cpu') and name != 'cpu':
            out[int(name[3:])] = int(fields[3]) + int(fields[4])
    return out


def pin_one_core() -> str:
    """Restrict this process to the idlest allowed core (over 0.2 s); returns a note for the report."""
    if not hasattr(os, 'sched_setaffinity'):
        return 'not pinned (no os.sched_setaffinity)'
    cores = sorted(os.sched_getaffinity(0))
    before = _idle_ticks()
    time.sleep(0.2)
    after = _idle_ticks()
    core = max(cores, key=lambda c: (after.get(c, 0) - before.get(c, 0), c))
    os.sched_setaffinity(0, {core})
    load = ', load average {:.2f} {:.2f} {:.2f}'.format(*os.getloadavg()) if hasattr(os, 'getloadavg') else ''
    return f'pinned to core {core} of {cores}{load}'


def stats_line(times: list[float]) -> str:
    """'median …, mean …, p95 … ms' of wall times given in seconds."""
    ms = np.asarray(times) * 1e3
    return f'median {np.median(ms):.3f} ms, mean {ms.mean():.3f} ms, p95 {np.percentile(ms, 95):.3f} ms'

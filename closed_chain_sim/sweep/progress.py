"""Progress of a sweep: a bar with the rate and the time left on a terminal (tqdm), one plain line
per finished run otherwise (a log, a pipe, CI)."""

from __future__ import annotations

import sys
import time
from collections import Counter
from collections.abc import Mapping
from typing import TextIO

from tqdm import tqdm

__all__ = ['Progress']


def _duration(seconds: float) -> str:
    m, s = divmod(round(seconds), 60)
    h, m = divmod(m, 60)
    return f'{h}h{m:02d}m{s:02d}s' if h else f'{m}m{s:02d}s' if m else f'{s}s'


class Progress:
    """Counts finished runs of ``total`` (``done`` of them before this start: a resumed sweep)."""

    def __init__(self, total: int, done: int = 0, *, stream: TextIO | None = None, quiet: bool = False) -> None:
        self.stream = stream or sys.stderr
        self.total, self.start_done, self.done = total, done, done
        self.counts: Counter[str] = Counter()
        self.quiet = quiet
        self.t0 = time.monotonic()
        self.bar = None
        if not quiet and self.stream.isatty():
            self.bar = tqdm(total=total, initial=done, unit='run', file=self.stream, dynamic_ncols=True,
                            smoothing=0.1)

    def update(self, row: Mapping[str, object]) -> None:
        """One finished run."""
        self.done += 1
        status = str(row['status'])
        self.counts[status] += 1
        if self.bar is not None:
            self.bar.set_postfix({k: self.counts[k] for k in ('ok', 'failed', 'refused') if self.counts[k]},
                                 refresh=False)
            self.bar.update(1)
            return
        if self.quiet:
            return
        ran = self.done - self.start_done
        left = (time.monotonic() - self.t0) / ran * (self.total - self.done)
        wall = row.get('wall_time')
        took = f', {float(wall):.1f} s' if isinstance(wall, (int, float)) else ''
        note = f': {row["message"]}' if status != 'ok' and row.get('message') else ''
        print(f'[sweep] {self.done}/{self.total} {status} {row["run_name"]}{took}{note}; ETA {_duration(left)}',
              file=self.stream, flush=True)

    def close(self) -> None:
        """End the bar (if any)."""
        if self.bar is not None:
            self.bar.close()

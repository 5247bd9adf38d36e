"""Soak: one long run stays flat (memory, per-tick time, bag writing), and many runs in one process
keep their memory bounded.

``long`` (default): one ``run_graph`` command (a child process, as a user runs it) for
``--duration`` sim seconds: diamond (default 3600 s, the demo's T2 closed loop, every topic and
the markers recorded) or the octopod plant graph (``--robot octopod``, default 600 s of the thesis
line at thesis speed). Every ``--sample`` wall seconds: the runner's resident set size (with its
node processes under ``--processes``), the last tick it reported, and the bag's size on disk.
Printed, beside the goals of docs/reliability.md ("Long runs"):

* RSS growth after warm-up: RSS at the end against RSS once ``--warmup`` of the sim time has run
  (goal <= 5 %);
* per-tick wall time over the last ``--window`` s of sim time against the first ``--window`` s
  after warm-up (goal within 10 %);
* bag size linear in duration: the largest deviation of the sampled sizes from the straight line
  through them, as a fraction of the final size (and bytes per sim second in the first and the
  second half).

``repeat``: back-to-back diamond runs (3 s, the demo's closed loop) in ONE process through
:func:`~closed_chain_sim.runtime.runner.run_graph`: RSS after the first run and the growth per run
over the second half (a leak grows linearly with the runs).

Run: ``. scripts/env.sh; bash scripts/netns.sh python bench/bench_soak.py [long|repeat] [options]``
(``--duration 60 --warmup 10 --window 20`` is the short variant the fault suite runs).
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

TICK = re.compile(r'\[run\] \S+: tick (\d+)/(\d+)')
GOAL_RSS, GOAL_TICK = 0.05, 0.10


def rss_mb(pid: int) -> float:
    """Resident set size [MB] of ``pid`` and its children (0 once gone)."""
    total = 0.0
    pids = [pid]
    try:
        children = Path(f'/proc/{pid}/task/{pid}/children').read_text().split()
        pids += [int(c) for c in children]
    except OSError:
        return 0.0
    for p in pids:
        try:
            pages = int(Path(f'/proc/{p}/statm').read_text().split()[1])
        except OSError:
            continue
        total += pages * os.sysconf('SC_PAGE_SIZE') / 1e6
    return total


@dataclass
class Samples:
    """What was sampled during the run: wall [s], tick, RSS [MB], bag bytes."""

    wall: list[float] = field(default_factory=list)
    tick: list[int] = field(default_factory=list)
    rss: list[float] = field(default_factory=list)
    size: list[int] = field(default_factory=list)


@dataclass
class SoakFigures:
    """The figures of one long run (module docstring)."""

    duration: float
    wall: float
    rss_warm: float
    rss_end: float
    tick_first: float      # [ms] wall per tick, first window after warm-up
    tick_last: float       # [ms] wall per tick, last window
    size_deviation: float  # max |size - line| / final size
    rate_first: float      # [bytes per sim s] first half
    rate_second: float     # [bytes per sim s] second half
    bag_bytes: int
    exit_code: int
    reached: float = 0.0   # [s] sim time of the last tick reported
    end_line: str = ''     # the runner's last 'run_graph:' line on stderr (why it ended early)

    @property
    def rss_growth(self) -> float:
        """RSS growth after warm-up (fraction)."""
        return self.rss_end / self.rss_warm - 1.0

    @property
    def tick_ratio(self) -> float:
        """Last-window per-tick time over the first window's."""
        return self.tick_last / self.tick_first

    def lines(self) -> list[str]:
        """The printed report, each figure beside its goal."""
        ok = {True: 'met', False: 'NOT met'}
        why = f'; {self.end_line}' if self.end_line else ''
        return [f'sim {self.reached:.0f} of {self.duration:g} s in {self.wall:.0f} s of wall time (exit '
                f'{self.exit_code}), bag {self.bag_bytes / 1e6:.1f} MB{why}',
                f'RSS after warm-up {self.rss_warm:.1f} MB, at the end {self.rss_end:.1f} MB: growth '
                f'{100 * self.rss_growth:+.2f} % (goal <= {100 * GOAL_RSS:g} %: {ok[self.rss_growth <= GOAL_RSS]})',
                f'wall per tick: first window {self.tick_first:.3f} ms, last window {self.tick_last:.3f} ms: '
                f'{100 * (self.tick_ratio - 1):+.1f} % (goal within {100 * GOAL_TICK:g} %: '
                f'{ok[abs(self.tick_ratio - 1) <= GOAL_TICK]}; load {os.getloadavg()[0]:.1f})',
                f'bag size: max deviation from a straight line {100 * self.size_deviation:.2f} % of the final size; '
                f'{self.rate_first / 1e3:.1f} kB per sim s in the first half, {self.rate_second / 1e3:.1f} in the '
                f'second']


def command(robot: str, duration: float, out: Path, extra: list[str]) -> list[str]:
    """The run's command line (the demo's diamond closed loop, or the octopod thesis line at
    thesis speed through the plant)."""
    run = [sys.executable, '-m', 'closed_chain_sim.runtime.runner']
    if robot == 'diamond':
        args = ['diamond', '--controller', 'pd', '--duration', f'{duration:g}']
    else:
        args = ['octopod', '--graph', 'plant', '--duration', f'{duration:g}', '--gamma-f', f'{3.0 * duration / 40.0:g}']
    return [*run, *args, '--output-dir', str(out), '--timeout', f'{max(600.0, 40 * duration):g}', *extra]


def soak(robot: str, duration: float, *, warmup: float, window: float, sample: float = 1.0,
         extra: list[str] | None = None, out: Path | None = None) -> SoakFigures:
    """Run one long run and compute its figures (module docstring)."""
    with tempfile.TemporaryDirectory(prefix='soak-') as tmp:
        folder = out or Path(tmp)
        errors = Path(tmp) / 'stderr.txt'
        with errors.open('w') as err:
            proc = subprocess.Popen(command(robot, duration, folder, extra or []), stdout=subprocess.PIPE,
                                    stderr=err, text=True, env={**os.environ, 'PYTHONUNBUFFERED': '1'})
        last = [-1, 1]

        def read() -> None:
            assert proc.stdout is not None
            for line in proc.stdout:
                m = TICK.search(line)
                if m:
                    last[:] = [int(m.group(1)), int(m.group(2))]

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        s, t0 = Samples(), time.monotonic()
        while proc.poll() is None:
            time.sleep(sample)
            files = list(folder.rglob('*.mcap'))
            s.wall.append(time.monotonic() - t0)
            s.tick.append(last[0])
            s.rss.append(rss_mb(proc.pid))
            s.size.append(sum(f.stat().st_size for f in files if f.exists()))
        reader.join(timeout=10)
        bag_bytes = sum(f.stat().st_size for f in folder.rglob('*.mcap'))
        ends = [line for line in errors.read_text().splitlines() if line.startswith('run_graph:')]
        result = figures(s, last[1], duration, warmup, window, bag_bytes, proc.returncode, time.monotonic() - t0)
        result.end_line = ends[-1] if ends else ''
        return result


def figures(s: Samples, n_last: int, duration: float, warmup: float, window: float, bag_bytes: int, code: int,
            wall: float) -> SoakFigures:
    """The figures from the samples (ticks of 10 ms: 100 Hz)."""
    tick = np.asarray(s.tick, float)
    wall_t, rss, size = (np.asarray(a, float) for a in (s.wall, s.rss, s.size))
    running = tick >= 0
    rate = n_last / duration  # ticks per sim second
    t_sim = tick / rate
    warm = running & (t_sim >= warmup) & (rss > 0)
    rss_warm = float(rss[warm][0]) if warm.any() else float('nan')
    rss_end = float(rss[warm][-1]) if warm.any() else float('nan')

    def per_tick(a: float, b: float) -> float:
        """Wall ms per tick between sim times a and b (interpolated on the reported ticks)."""
        wa, wb = np.interp([a * rate, b * rate], tick[running], wall_t[running])
        return 1e3 * (wb - wa) / ((b - a) * rate)

    end = float(t_sim[running].max()) if running.any() else 0.0
    first, last = per_tick(warmup, warmup + window), per_tick(end - window, end)
    fit = running & (t_sim >= warmup)
    x, y = t_sim[fit], size[fit]
    line = np.polyval(np.polyfit(x, y, 1), x) if len(x) > 2 else y
    dev = float(np.max(np.abs(y - line)) / max(y.max(), 1.0)) if len(x) else float('nan')
    half = (x[0] + x[-1]) / 2 if len(x) else 0.0
    a, b = x <= half, x >= half
    rate1 = float(np.polyfit(x[a], y[a], 1)[0]) if a.sum() > 2 else float('nan')
    rate2 = float(np.polyfit(x[b], y[b], 1)[0]) if b.sum() > 2 else float('nan')
    return SoakFigures(duration, wall, rss_warm, rss_end, first, last, dev, rate1, rate2, bag_bytes, code, end)


def repeat(runs: int, every: int) -> None:
    """Back-to-back runs in this process: RSS after each (module docstring)."""
    os.environ.setdefault('ROS_DOMAIN_ID', '96')
    from closed_chain_sim.runtime.nodes.env import force_local_dds
    from closed_chain_sim.runtime.runner import run_graph
    from diamond_ros.graph import diamond_graph
    from diamond_ros.runspec import DiamondRun

    force_local_dds()  # before any node: discovery on loopback only
    graph = diamond_graph(DiamondRun.of(controller='pd'))
    rss: list[float] = []
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(runs):
            result = run_graph(graph, tmp, overwrite=True)
            rss.append(rss_mb(os.getpid()))
            if k == 0 or (k + 1) % every == 0:
                print(f'run {k + 1:4d}: {sum(result.counts.values())} messages, RSS {rss[-1]:7.1f} MB '
                      f'(load {os.getloadavg()[0]:.1f})', flush=True)
    half = len(rss) // 2
    slope = (rss[-1] - rss[half]) / max(len(rss) - 1 - half, 1)
    print(f'{runs} runs in {time.monotonic() - t0:.0f} s: RSS after run 1 {rss[0]:.1f} MB (baseline), '
          f'after run {runs} {rss[-1]:.1f} MB; growth over the second half {slope * 1e3:.0f} kB per run')


def main() -> None:
    from closed_chain_sim.runtime.nodes.env import force_local_dds

    force_local_dds()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('mode', nargs='?', choices=('long', 'repeat'), default='long')
    parser.add_argument('--robot', choices=('diamond', 'octopod'), default='diamond')
    parser.add_argument('--duration', type=float, help='sim seconds (diamond 3600, octopod 600)')
    parser.add_argument('--warmup', type=float, default=60.0, help='sim seconds before RSS and tick time count')
    parser.add_argument('--window', type=float, default=60.0, help='sim seconds of the first and last window')
    parser.add_argument('--sample', type=float, default=2.0, help='wall seconds between samples')
    parser.add_argument('--runs', type=int, default=100, help='repeat: runs')
    parser.add_argument('--every', type=int, default=10, help='repeat: print every N runs')
    parser.add_argument('--run-args', default='', help="more run_graph options, e.g. '--max-bag-duration 600'")
    args = parser.parse_args()
    if args.mode == 'repeat':
        repeat(args.runs, args.every)
        return
    duration = args.duration or (3600.0 if args.robot == 'diamond' else 600.0)
    print(f'soak: {args.robot}, {duration:g} s of sim time (warm-up {args.warmup:g} s, windows {args.window:g} s)',
          flush=True)
    for line in soak(args.robot, duration, warmup=args.warmup, window=args.window, sample=args.sample,
                     extra=shlex.split(args.run_args)).lines():
        print(line, flush=True)


if __name__ == '__main__':
    main()

"""Soak: one long run stays flat (memory, per-tick time, bag writing), and many runs in one process
keep their memory bounded.

``long`` (default): one ``run_graph`` command (a child process, as a user runs it) for
``--duration`` sim seconds: diamond (default 3600 s, the demo's T2 closed loop, every topic and
the markers recorded) or the octopod plant graph (``--robot octopod``, default 600 s of the thesis
line at thesis speed). Every progress line of the runner (one per 2 s of wall time) gives a tick,
read with the wall time and the CPU time (user + system, ``/proc/<pid>/stat``) of the runner and its
node processes (``--processes``) at that moment; every ``--sample`` wall seconds the resident set
size of the same processes, the bag's size on disk and the load average are sampled. Printed,
beside the goals of docs/reliability.md ("Long runs"):

* RSS growth after warm-up: RSS at the end against RSS once ``--warmup`` of the sim time has run
  (goal <= 5 %);
* per-tick time over the last ``--window`` s of sim time against the first ``--window`` s after
  warm-up (goal within 10 %), judged on the CPU time per tick: the machine is shared, so the wall
  time per tick follows the other jobs' load; it is printed beside, with the load average;
* bag size linear in duration: the largest deviation of the sampled sizes from the straight line
  through them, as a fraction of the final size; bytes per sim second in the first and the second
  half, and in each tenth of the run after warm-up.

``--samples FILE`` keeps every tick line and sample as JSON; ``figures FILE`` recomputes the
figures from such a file.

``repeat``: back-to-back diamond runs (3 s, the demo's closed loop) in ONE process through
:func:`~closed_chain_sim.runtime.runner.run_graph`: RSS after the first run and the growth per run
over the second half (a leak grows linearly with the runs).

Run: ``. scripts/env.sh; bash scripts/netns.sh python bench/bench_soak.py [long|repeat] [options]``
(``--robot octopod --duration 10 --warmup 3 --window 3`` is the short variant the fault suite runs).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

TICK = re.compile(r'\[run\] \S+: tick (\d+)/(\d+)')
GOAL_RSS, GOAL_TICK = 0.05, 0.10
PAGE = os.sysconf('SC_PAGE_SIZE')
CLK_TCK = os.sysconf('SC_CLK_TCK')


def process_tree(pid: int) -> list[int]:
    """``pid`` and all its descendants alive now (empty once ``pid`` is gone)."""
    tree, todo = [], [pid]
    while todo:
        p = todo.pop()
        try:
            tasks = list(Path(f'/proc/{p}/task').iterdir())
        except OSError:
            continue
        tree.append(p)
        for task in tasks:
            try:
                todo += [int(c) for c in (task / 'children').read_text().split()]
            except OSError:
                continue
    return tree


def rss_mb(pid: int) -> float:
    """Resident set size [MB] of ``pid`` and its descendants (0 once gone)."""
    total = 0
    for p in process_tree(pid):
        try:
            total += int(Path(f'/proc/{p}/statm').read_text().split()[1])
        except OSError:
            continue
    return total * PAGE / 1e6


def cpu_s(pid: int) -> float:
    """CPU time [s] (user + system) used so far by ``pid`` and its live descendants."""
    total = 0
    for p in process_tree(pid):
        try:
            stat = Path(f'/proc/{p}/stat').read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(')') + 2:].split()  # after "pid (comm) ": state is field 3
        total += int(fields[11]) + int(fields[12])  # utime, stime: fields 14 and 15 of proc(5)
    return total / CLK_TCK


@dataclass
class Samples:
    """What was read during the run: tick lines (wall [s], tick, CPU [s]) and samples (wall [s],
    RSS [MB], bag bytes, load average)."""

    n_last: int = 1
    ev_wall: list[float] = field(default_factory=list)
    ev_tick: list[int] = field(default_factory=list)
    ev_cpu: list[float] = field(default_factory=list)
    wall: list[float] = field(default_factory=list)
    rss: list[float] = field(default_factory=list)
    size: list[int] = field(default_factory=list)
    load: list[float] = field(default_factory=list)


@dataclass
class SoakFigures:
    """The figures of one long run (module docstring)."""

    duration: float
    wall: float
    rss_warm: float
    rss_end: float
    tick_first: float      # [ms] wall per tick, first window after warm-up
    tick_last: float       # [ms] wall per tick, last window
    cpu_first: float       # [ms] CPU per tick, first window after warm-up
    cpu_last: float        # [ms] CPU per tick, last window
    load_first: float      # mean load average over the first window
    load_last: float       # ... and the last
    size_deviation: float  # max |size - line| / final size
    rate_first: float      # [bytes per sim s] first half
    rate_second: float     # [bytes per sim s] second half
    rate_tenths: list[float]  # [bytes per sim s] each tenth of the run after warm-up
    bag_bytes: int
    exit_code: int
    reached: float = 0.0   # [s] sim time of the last tick reported
    end_line: str = ''     # the runner's last 'run_graph:' line on stderr (why it ended early)

    @property
    def rss_growth(self) -> float:
        """RSS growth after warm-up (fraction)."""
        return self.rss_end / self.rss_warm - 1.0

    @property
    def cpu_ratio(self) -> float:
        """Last-window CPU time per tick over the first window's (the judged figure)."""
        return self.cpu_last / self.cpu_first

    @property
    def tick_ratio(self) -> float:
        """Last-window wall time per tick over the first window's (printed, follows the load)."""
        return self.tick_last / self.tick_first

    def lines(self) -> list[str]:
        """The printed report, each figure beside its goal."""
        ok = {True: 'met', False: 'NOT met'}
        why = f'; {self.end_line}' if self.end_line else ''
        tenths = ' '.join(f'{r / 1e3:.1f}' for r in self.rate_tenths)
        return [f'sim {self.reached:.0f} of {self.duration:g} s in {self.wall:.0f} s of wall time (exit '
                f'{self.exit_code}), bag {self.bag_bytes / 1e6:.1f} MB{why}',
                f'RSS after warm-up {self.rss_warm:.1f} MB, at the end {self.rss_end:.1f} MB: growth '
                f'{100 * self.rss_growth:+.2f} % (goal <= {100 * GOAL_RSS:g} %: {ok[self.rss_growth <= GOAL_RSS]})',
                f'CPU per tick: first window {self.cpu_first:.3f} ms, last window {self.cpu_last:.3f} ms: '
                f'{100 * (self.cpu_ratio - 1):+.1f} % (goal within {100 * GOAL_TICK:g} %: '
                f'{ok[abs(self.cpu_ratio - 1) <= GOAL_TICK]})',
                f'wall per tick: first window {self.tick_first:.3f} ms, last window {self.tick_last:.3f} ms: '
                f'{100 * (self.tick_ratio - 1):+.1f} % (not judged: load average {self.load_first:.1f} in the '
                f'first window, {self.load_last:.1f} in the last)',
                f'bag size: max deviation from a straight line {100 * self.size_deviation:.2f} % of the final size; '
                f'{self.rate_first / 1e3:.1f} kB per sim s in the first half, {self.rate_second / 1e3:.1f} in the '
                f'second',
                f'bag kB per sim s in each tenth after warm-up: {tenths}']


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
         extra: list[str] | None = None, out: Path | None = None,
         keep: Path | None = None) -> SoakFigures:
    """Run one long run and compute its figures (module docstring); ``keep``: write the samples."""
    with tempfile.TemporaryDirectory(prefix='soak-') as tmp:
        folder = out or Path(tmp)
        errors = Path(tmp) / 'stderr.txt'
        with errors.open('w') as err:
            proc = subprocess.Popen(command(robot, duration, folder, extra or []), stdout=subprocess.PIPE,
                                    stderr=err, text=True, env={**os.environ, 'PYTHONUNBUFFERED': '1'})
        s, t0 = Samples(), time.monotonic()

        def read() -> None:
            assert proc.stdout is not None
            for line in proc.stdout:
                m = TICK.search(line)
                if m:  # the line is read within milliseconds of its writing: its tick is "now"
                    s.ev_cpu.append(cpu_s(proc.pid))
                    s.ev_wall.append(time.monotonic() - t0)
                    s.ev_tick.append(int(m.group(1)))
                    s.n_last = int(m.group(2))

        def write(code: int | None, end_line: str, bag_bytes: int) -> None:
            """Keep the samples so far (every minute of wall time, and at the end)."""
            if keep is not None:
                meta = {'robot': robot, 'duration': duration, 'warmup': warmup, 'window': window,
                        'wall': time.monotonic() - t0, 'bag_bytes': bag_bytes,
                        'exit_code': code, 'end_line': end_line}
                keep.write_text(json.dumps({**meta, 'samples': asdict(s)}))

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        next_write = time.monotonic() + 60.0
        while proc.poll() is None:
            time.sleep(sample)
            files = list(folder.rglob('*.mcap'))
            s.wall.append(time.monotonic() - t0)
            s.rss.append(rss_mb(proc.pid))
            s.size.append(sum(f.stat().st_size for f in files if f.exists()))
            s.load.append(os.getloadavg()[0])
            if time.monotonic() > next_write:
                next_write += 60.0
                write(None, 'still running', s.size[-1])
        reader.join(timeout=10)
        bag_bytes = sum(f.stat().st_size for f in folder.rglob('*.mcap'))
        ends = [line for line in errors.read_text().splitlines() if line.startswith('run_graph:')]
        write(proc.returncode, ends[-1] if ends else '', bag_bytes)
        result = figures(s, duration, warmup, window, bag_bytes, proc.returncode, time.monotonic() - t0)
        result.end_line = ends[-1] if ends else ''
        return result


def figures(s: Samples, duration: float, warmup: float, window: float, bag_bytes: int, code: int,
            wall: float) -> SoakFigures:
    """The figures from the samples (module docstring)."""
    tick, ev_wall, ev_cpu = (np.asarray(a, float) for a in (s.ev_tick, s.ev_wall, s.ev_cpu))
    wall_s, rss, size, load = (np.asarray(a, float) for a in (s.wall, s.rss, s.size, s.load))
    rate = s.n_last / duration  # ticks per sim second
    nan = float('nan')
    if len(tick) < 2:
        return SoakFigures(duration, wall, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, [], bag_bytes,
                           code)
    # sim time of each sample: interpolated between the tick lines around it (-1 before the first)
    t_sim = np.where(wall_s >= ev_wall[0], np.interp(wall_s, ev_wall, tick) / rate, -1.0)
    warm = (t_sim >= warmup) & (rss > 0)
    rss_warm = float(rss[warm][0]) if warm.any() else nan
    rss_end = float(rss[warm][-1]) if warm.any() else nan

    def per_tick(y: np.ndarray, a: float, b: float) -> float:
        """ms of ``y`` (wall or CPU seconds at each tick line) per tick between sim times a and b."""
        ya, yb = np.interp([a * rate, b * rate], tick, y)
        return 1e3 * (yb - ya) / ((b - a) * rate)

    def mean_load(a: float, b: float) -> float:
        inside = (t_sim >= a) & (t_sim <= b)
        return float(load[inside].mean()) if inside.any() else nan

    end = float(tick.max() / rate)
    first, last = (warmup, warmup + window), (end - window, end)
    fit = t_sim >= warmup
    x, y = t_sim[fit], size[fit]
    line = np.polyval(np.polyfit(x, y, 1), x) if len(x) > 2 else y
    dev = float(np.max(np.abs(y - line)) / max(y.max(), 1.0)) if len(x) else nan
    half = (x[0] + x[-1]) / 2 if len(x) else 0.0
    a, b = x <= half, x >= half
    rate1 = float(np.polyfit(x[a], y[a], 1)[0]) if a.sum() > 2 else nan
    rate2 = float(np.polyfit(x[b], y[b], 1)[0]) if b.sum() > 2 else nan
    edges = np.linspace(warmup, end, 11)
    at = np.interp(edges, x, y) if len(x) > 1 else np.full(11, nan)
    tenths = [float(v) for v in np.diff(at) / np.diff(edges)]
    return SoakFigures(duration, wall, rss_warm, rss_end, per_tick(ev_wall, *first), per_tick(ev_wall, *last),
                       per_tick(ev_cpu, *first), per_tick(ev_cpu, *last), mean_load(*first), mean_load(*last),
                       dev, rate1, rate2, tenths, bag_bytes, code, end)


def from_file(path: Path) -> SoakFigures:
    """The figures of a run kept with ``--samples``."""
    data = json.loads(path.read_text())
    result = figures(Samples(**data['samples']), data['duration'], data['warmup'], data['window'],
                     data['bag_bytes'], -1 if data['exit_code'] is None else data['exit_code'], data['wall'])
    result.end_line = data['end_line']
    return result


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
    parser.add_argument('mode', nargs='?', choices=('long', 'repeat', 'figures'), default='long')
    parser.add_argument('file', nargs='?', type=Path, help='figures: a file written by --samples')
    parser.add_argument('--robot', choices=('diamond', 'octopod'), default='diamond')
    parser.add_argument('--duration', type=float, help='sim seconds (diamond 3600, octopod 600)')
    parser.add_argument('--warmup', type=float, default=60.0, help='sim seconds before RSS and tick time count')
    parser.add_argument('--window', type=float, default=60.0, help='sim seconds of the first and last window')
    parser.add_argument('--sample', type=float, default=2.0, help='wall seconds between samples')
    parser.add_argument('--samples', type=Path, help='long: write the tick lines and samples to this JSON file')
    parser.add_argument('--runs', type=int, default=100, help='repeat: runs')
    parser.add_argument('--every', type=int, default=10, help='repeat: print every N runs')
    parser.add_argument('--run-args', default='', help="more run_graph options, e.g. '--max-bag-duration 600'")
    args = parser.parse_args()
    if args.mode == 'repeat':
        repeat(args.runs, args.every)
        return
    if args.mode == 'figures':
        if args.file is None or not args.file.is_file():
            parser.error(f'figures: FILE must be a file written by --samples (got {args.file})')
        for line in from_file(args.file).lines():
            print(line)
        return
    duration = args.duration or (3600.0 if args.robot == 'diamond' else 600.0)
    print(f'soak: {args.robot}, {duration:g} s of sim time (warm-up {args.warmup:g} s, windows {args.window:g} s; '
          f'load {os.getloadavg()[0]:.1f})', flush=True)
    for line in soak(args.robot, duration, warmup=args.warmup, window=args.window, sample=args.sample,
                     extra=shlex.split(args.run_args), keep=args.samples).lines():
        print(line, flush=True)


if __name__ == '__main__':
    main()

"""The balance plant run's wall time, CPU per tick and real-time factor, before and after, side by
side in one run (docs/decisions/speed-plant-tick.md).

The default plant run (``run_graph octopod --graph plant``: the thesis walk 3 m / 40 s at 100 Hz,
the balance controller, the MuJoCo plant, visuals and the recorder) with ``--stop-after S`` (0:
the whole 40 s), run by the command line of two source trees in turn: *before* (a git worktree of
``--before`` REV, default 338e881, made in a temporary directory) and *after* (this tree), each
in one process and, with ``--modes events processes visuals``, with a process per node and (after
only) with the visuals node alone in a process of its own. The variants
alternate ``--repeat`` times (the machine's load moves; the median is printed). Figures per run:
the runner's wall (``run_graph``: start-up, ticks, drain, bag closed), RTF = sim / wall, and the
CPU of the runner and every process it started (node processes, the required-μ helper) per
tick, start-up included; the 1-minute load average beside it. The two trees' bags of the first
repetition are compared message for message (CDR bytes and log times, every topic; a
``--processes`` bag against the in-process bag of the same tree, padding cut off): the speed
work must change no recorded byte.

With two ``--stop-after`` values (e.g. ``10 20``) it also prints the cost per tick of the ticks
between them, the start-up cancelling out (as ``bench/bench_demo_budget.py``); in one process the
runner's CPU per tick bounds the wall per tick on free cores (the required-μ helper runs on the
other core). Run: ``. scripts/env.sh; bash scripts/netns.sh python bench/bench_plant_tick.py
[--stop-after 10 20] [--modes events processes] [--repeat 2]``. Goal: a 40 s run in <= 40 s of wall (RTF >= 1) on free
cores. Prints, asserts nothing.
"""

from __future__ import annotations

import argparse
import itertools
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'test'))

from helpers.bagcompare import same_payloads  # noqa: E402
from side_by_side import baseline_tree, tree_env  # noqa: E402

RUN = 'line_plane_40s_dynamic_plant_balance'
MODES = {'events': 'one process', 'processes': 'a process per node (--processes)',
         'visuals': 'one process, the visuals node in a process of its own (--process-nodes octopod_visuals; '
                    'after only)'}
WALL = re.compile(r'sim ([0-9.]+) s \((\d+) ticks\), wall ([0-9.]+) s')
SELF = re.compile(r'runner-cpu ([0-9.]+)')
# the runner's command line, then the CPU of its own process (the graph in-process; with
# --processes the clock and the recorder) — the rest of the CPU is its children's
DRIVER = ('import resource, sys\n'
          'from closed_chain_sim.runtime.runner.cli import main\n'
          'code = main(sys.argv[1:])\n'
          'r = resource.getrusage(resource.RUSAGE_SELF)\n'
          'print(f"runner-cpu {r.ru_utime + r.ru_stime:.3f}", flush=True)\n'
          'sys.exit(code)\n')


def load() -> str:
    """The 1-minute load average."""
    return f'load {os.getloadavg()[0]:.2f}'


def run(tree: Path, mode: str, stop_after: float, out: Path, domain: int
        ) -> tuple[float, int, float, float, float, Path]:
    """One plant run of ``tree``'s command line: (sim [s], ticks, wall [s], CPU of every process [s],
    CPU of the runner's process [s], bag)."""
    cmd = [sys.executable, '-c', DRIVER, 'octopod', '--graph', 'plant',
           '--output-dir', str(out), '--overwrite', '--domain-id', str(domain)]
    if stop_after:
        cmd += ['--stop-after', f'{stop_after:g}']
    if mode == 'processes':
        cmd.append('--processes')
    elif mode == 'visuals':
        cmd += ['--process-nodes', 'octopod_visuals']
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run(cmd, cwd=tree, env=tree_env(tree), capture_output=True, text=True, check=False)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    found, own = WALL.search(proc.stdout + proc.stderr), SELF.search(proc.stdout)
    if proc.returncode != 0 or found is None or own is None:
        msg = f'{tree.name} {mode}: exit {proc.returncode}\n{proc.stderr[-2000:]}'
        raise SystemExit(msg)
    sim, ticks, wall = float(found[1]), int(found[2]), float(found[3])
    bag = next(p for p in out.iterdir() if p.name.startswith(RUN))
    return sim, ticks, wall, cpu, float(own[1]), bag


def main() -> None:
    """Parse the options, run the variants in turn, print the figures and the bag comparison."""
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--stop-after', type=float, nargs='+', default=[0.0], metavar='S',
                    help='simulated part of the walk (0: 40 s); two values: also the per-tick cost of the ticks '
                         'between them (start-up cancels out)')
    ap.add_argument('--modes', nargs='+', default=['events'], choices=list(MODES),
                    help='; '.join(f'{k}: {v}' for k, v in MODES.items()))
    ap.add_argument('--repeat', type=int, default=1)
    ap.add_argument('--before', default='338e881', help='git revision of the "before" tree')
    ap.add_argument('--domain-id', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '57')))
    args = ap.parse_args()
    with baseline_tree(args.before) as before:
        measure(args, {'before': before, 'after': ROOT})
    print(f'{load()} at the end')


def measure(args: argparse.Namespace, trees: dict[str, Path]) -> None:
    """Run the variants of both trees in turn; print the figures and the bag comparison."""
    tmp = Path(tempfile.mkdtemp(prefix='bench_plant_tick_'))
    print(f'bench_plant_tick: {os.cpu_count()} cores, {load()} at start; before = {args.before}, after = this tree')
    # (tree, mode, stop_after) -> [(ticks, wall, CPU all, CPU runner)]
    rows: dict[tuple[str, str, float], list[tuple[int, float, float, float]]] = {}
    bags: dict[tuple[str, str], Path] = {}
    try:
        for rep in range(args.repeat):
            for mode in args.modes:
                for stop in args.stop_after:
                    for name, tree in trees.items():
                        if mode == 'visuals' and name == 'before':
                            continue  # no such option before
                        out = tmp / f'{name}_{mode}_{stop:g}_{rep}'
                        t0 = time.perf_counter()
                        sim, ticks, wall, cpu, own, bag = run(tree, mode, stop, out, args.domain_id)
                        rows.setdefault((name, mode, stop), []).append((ticks, wall, cpu, own))
                        bags.setdefault((name, mode), bag)
                        print(f'  {name:6s} {mode:9s} sim {sim:g} s, {ticks} ticks: wall {wall:6.2f} s '
                              f'(command {time.perf_counter() - t0:6.2f} s), RTF {sim / wall:5.2f}, '
                              f'CPU {cpu:6.2f} s = {cpu / ticks * 1e3:5.2f} ms/tick (all processes), runner process '
                              f'{own / ticks * 1e3:5.2f} ms/tick; {load()}', flush=True)
                        if stop != args.stop_after[0] or rep:
                            shutil.rmtree(out, ignore_errors=True)
        print('\nmedians (wall s; CPU ms/tick, start-up included: all processes / the runner\'s; RTF):')
        for mode, stop in itertools.product(args.modes, args.stop_after):
            cells = []
            for name in trees:
                if (name, mode, stop) not in rows:
                    continue
                got = rows[(name, mode, stop)]
                ticks = got[0][0]
                wall, cpu, own = (statistics.median(v[i] for v in got) for i in (1, 2, 3))
                cells.append(f'{name} {wall:6.2f} s, {cpu / ticks * 1e3:5.2f} / {own / ticks * 1e3:5.2f} ms/tick, '
                             f'RTF {(ticks - 1) / 100 / wall:5.2f}')
            print(f'  {mode:9s} {stop:g} s: ' + ' | '.join(cells))
        if len(args.stop_after) >= 2:
            a, b = args.stop_after[:2]
            print(f'\nper tick between {a:g} s and {b:g} s (medians; start-up cancels out; RTF on free cores '
                  f'= 10 ms / the busiest process\'s CPU per tick, in-process: the runner\'s):')
            for mode in args.modes:
                cells = []
                for name in trees:
                    if (name, mode, a) not in rows:
                        continue
                    lo, hi = rows[(name, mode, a)], rows[(name, mode, b)]
                    n = hi[0][0] - lo[0][0]
                    wall, cpu, own = ((statistics.median(v[i] for v in hi) - statistics.median(v[i] for v in lo))
                                      / n * 1e3 for i in (1, 2, 3))
                    cells.append(f'{name} wall {wall:5.2f}, CPU {cpu:5.2f} all / {own:5.2f} runner ms/tick')
                print(f'  {mode:9s} ' + ' | '.join(cells))
        for mode in args.modes:
            ref = bags[('before', 'events' if 'events' in args.modes else mode)]
            differ = same_payloads(bags[('after', mode)], ref, processes=mode != 'events')
            print(f'bags, after {mode} vs before: {differ or "identical payloads on every topic"}')
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    main()

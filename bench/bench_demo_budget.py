"""The octopod demo's cost, run by run, and the whole demo predicted from it, beside the last full
demo before the pool (docs/decisions/octopod-demo-pool.md).

Every graph run of the demo (:func:`octopod_ros.demo.demo_jobs`: the two baselines, the balance
controller's six runs, the open loop, the four terrain walks, the thesis computation, the
scripted-command run) runs in the demo's pool (:func:`octopod_ros.demo_pool.run_pool`, ``--workers``
at once), cut to the first P seconds of its walk (``stop_after``), once for each P of
``--prefixes``. Per run: the CPU time its worker spent on it (nodes, recorder and clock: the whole
graph) and its wall time; from two prefixes, the start-up CPU (plan, models, node start, bag) and
the CPU per tick, and from those the run's CPU over its whole walk. The sum is the demo's graph CPU;
on 2 free cores the pool's wall time is about half of it (the runs are independent and the longest
is far shorter than the sum). The figures of the last full demo before the pool (serial blocks and
two smaller pools, measured with tests alongside at load 3–6) are printed beside them.

CPU time, not wall, is the figure that holds on a shared machine (2 cores, six engineers): the
load average is printed with every line.

Run: ``. scripts/env.sh; bash scripts/netns.sh python bench/bench_demo_budget.py [--prefixes 1 4]
[--workers 2] [--runs balance terrain]`` (``--runs``: substrings of the run names to keep).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from closed_chain_sim.spec.run import with_values
from octopod_ros.demo import demo_jobs
from octopod_ros.demo_pool import WORKERS, PoolRun, run_pool
from octopod_ros.runspec import OctopodRun

#: the last full demo before the pool (``make demo``, octopod part; wall at load 3–6): run or block ->
#: (wall [s], CPU [s] where measured, note)
BASELINE = {
    'thesis computation (dynamics graph)': (15.9, math.nan, 'serial'),
    'baseline min_norm (plant)': (32.3, math.nan, 'serial'),
    'baseline contact_qp (plant)': (80.1, math.nan, 'serial'),
    'balance runs (6, plant)': (384.0, 6 * 88.0, '2 at once, ~88 CPU-s each'),
    'open loop (first 10 s, falls at 1 s)': (1.2, math.nan, 'serial'),
    'scripted commands (5.5 s)': (8.7, math.nan, 'serial'),
    'terrain walks (4, plant)': (230.4, 304.9, '2 at once'),
    'whole octopod demo': (913.7, 1076.6, 'incl. animations and reports'),
}


def ticks_of(spec: OctopodRun) -> int:
    """Ticks the run would simulate (its walk, or its ``stop_after`` prefix), tick 0 included."""
    seconds = spec.graph.stop_after if spec.graph.stop_after > 0.0 else spec.plan.duration
    return round(seconds * spec.plan.rate_hz) + 1


def cut(spec: OctopodRun, prefix: float) -> OctopodRun:
    """``spec`` stopped after ``prefix`` s of its walk (or its own, shorter, stop)."""
    stop = spec.graph.stop_after
    if 0.0 < stop <= prefix or spec.plan.duration <= prefix:
        return spec
    return with_values(spec, {'stop_after': prefix})


def main(argv: list[str] | None = None) -> int:
    """Run the bench (module docstring); exit 0."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--prefixes', type=float, nargs=2, default=[1.0, 4.0], metavar='S',
                        help='two prefixes of each walk to run [s of sim] (default 1 4)')
    parser.add_argument('--workers', type=int, default=WORKERS, help=f'graphs at once (default {WORKERS})')
    parser.add_argument('--runs', nargs='*', default=[], help='keep the runs whose names contain one of these')
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix='bench-demo-budget-') as tmp:
        jobs, _plant, _terrain = demo_jobs(tmp)
        full = [spec for spec, _ in jobs if not args.runs or any(s in spec.run_name() for s in args.runs)]
        measured: list[list[PoolRun]] = []
        for prefix in args.prefixes:
            specs = [cut(spec, prefix) for spec in full]
            t0 = time.perf_counter()
            runs = run_pool(specs, workers=args.workers)
            wall = time.perf_counter() - t0
            cpu = sum(r.cpu for r in runs)
            print(f'prefix {prefix:g} s: {len(runs)} runs in {wall:.1f} s wall ({args.workers} at once), CPU '
                  f'{cpu:.1f} s; load average {os.getloadavg()[0]:.1f}', flush=True)
            measured.append(runs)
    print(f"\n{'run':<100} {'ticks':>6} {'CPU@P1':>7} {'CPU@P2':>7} {'start':>6} {'ms/tick':>8} {'CPU full':>9} "
          f"{'wall@P2':>8}")
    total = 0.0
    longest = 0.0
    for spec, a, b in zip(full, *measured, strict=True):
        na, nb = (r.result.ticks if r.result is not None else 0 for r in (a, b))
        ended = nb < ticks_of(b.spec)  # the plant ended the run (a fall): the whole walk ends there too
        n = nb if ended else ticks_of(spec)
        per_tick = (b.cpu - a.cpu) / (nb - na) if nb > na else 0.0
        start = a.cpu - per_tick * na if nb > na else b.cpu
        predicted = start + per_tick * n
        total += predicted
        longest = max(longest, predicted)
        failed = ' ' + (a.error or b.error) if (a.error or b.error) else ''
        print(f'{spec.run_name()[:100]:<100} {n:>6} {a.cpu:>7.1f} {b.cpu:>7.1f} {start:>6.1f} {per_tick * 1e3:>8.2f} '
              f'{predicted:>9.1f} {b.wall:>8.1f}{failed}')
    print(f'\ngraph runs, predicted over their whole walks: {total:.0f} CPU-s; the pool on 2 free cores: about '
          f'{max(total / 2, longest):.0f} s wall (the longest run {longest:.0f} CPU-s); load average '
          f'{os.getloadavg()[0]:.1f}')
    print('\nbaseline: the last full demo before the pool (wall at load 3-6; CPU where measured)')
    for name, (wall, cpu, note) in BASELINE.items():
        print(f'  {name:<45} wall {wall:7.1f} s   CPU {cpu:7.1f} s   ({note})')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

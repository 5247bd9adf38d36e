"""Wall time of the demo's four terrain walks as plant graphs (docs/terrain.md), beside its goal.

Run:  . scripts/env.sh && bash scripts/netns.sh python bench/bench_terrain_graphs.py [--workers 2] [WALK...]

Runs :func:`octopod_ros.terrain_demo.run_terrain_demo` (two graphs at once by default, each in its
own process on a leased ROS domain; bags under a temporary directory) and prints its wall time,
the CPU time of its graph processes (``os.times`` of the reaped children) and the load average,
beside the goal: ≤ 90 s for the four on an unloaded 2-core machine. On a loaded machine the CPU
time over the cores is the estimate of the unloaded wall time (an upper one: contention inflates
CPU time). Baseline: the same four walks in the library loop, ≈ 135 s one after the other at load
≈ 2 (docs/terrain.md). Asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

from octopod_ros.terrain_demo import TERRAIN_WALKS, run_terrain_demo

GOAL = 90.0  # [s] the four walks, unloaded 2 cores


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('walks', nargs='*', default=list(TERRAIN_WALKS), help=f'of {list(TERRAIN_WALKS)}')
    parser.add_argument('--workers', type=int, default=2, help='graphs at once')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix='bench-terrain-') as tmp:
        t0, c0 = time.perf_counter(), os.times()
        run_terrain_demo(tmp, args.walks, workers=args.workers)
        wall, c1 = time.perf_counter() - t0, os.times()
    cpu = c1.children_user + c1.children_system - c0.children_user - c0.children_system
    cores = os.cpu_count() or 2
    print(f'terrain graphs {args.walks}: wall {wall:.1f} s (with the reports), CPU of the graphs {cpu:.1f} s = '
          f'{cpu / cores:.1f} s on {cores} cores; goal <= {GOAL:g} s for the four unloaded; load average '
          f'{os.getloadavg()[0]:.1f}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

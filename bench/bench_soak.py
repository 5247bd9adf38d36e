"""Memory soak (bounded memory over many runs): back-to-back diamond runs in ONE process, the resident set size after
each.

Each run is the demo's T2 closed loop (3 s, 301 ticks, every topic recorded, markers included)
through :func:`~closed_chain_sim.runtime.runner.run_graph` into the same temporary directory
(``overwrite``). Printed: RSS after the first run (start-up: imports, the first DDS participant),
then every ``--every`` runs, and the growth per run over the second half — a leak grows linearly
with the runs, a bounded process levels off. The baseline beside it is the first run's own RSS.

Run: ``. scripts/env.sh; bash scripts/netns.sh python bench/bench_soak.py [--runs 100]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault('ROS_DOMAIN_ID', '96')

from closed_chain_sim.runtime.nodes.env import force_local_dds
from closed_chain_sim.runtime.runner import run_graph
from diamond_ros.graph import diamond_graph
from diamond_ros.runspec import DiamondRun


def rss_mb() -> float:
    """The current resident set size [MB] (``/proc/self/statm``: pages in memory)."""
    pages = int(Path('/proc/self/statm').read_text().split()[1])
    return pages * os.sysconf('SC_PAGE_SIZE') / 1e6


def main() -> None:
    force_local_dds()  # before any node: discovery on loopback only
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=100)
    parser.add_argument('--every', type=int, default=10)
    args = parser.parse_args()
    graph = diamond_graph(DiamondRun.of(controller='pd'))
    rss: list[float] = []
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.runs):
            result = run_graph(graph, tmp, overwrite=True)
            rss.append(rss_mb())
            if k == 0 or (k + 1) % args.every == 0:
                print(f'run {k + 1:4d}: {sum(result.counts.values())} messages, RSS {rss[-1]:7.1f} MB '
                      f'(load {os.getloadavg()[0]:.1f})', flush=True)
    half = len(rss) // 2
    slope = (rss[-1] - rss[half]) / max(len(rss) - 1 - half, 1)
    print(f'{args.runs} runs in {time.monotonic() - t0:.0f} s: RSS after run 1 {rss[0]:.1f} MB (baseline), '
          f'after run {args.runs} {rss[-1]:.1f} MB; growth over the second half {slope * 1e3:.0f} kB per run')


if __name__ == '__main__':
    main()

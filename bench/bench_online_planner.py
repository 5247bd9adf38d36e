"""Can the online planner keep up with a live run?  (docs/decisions/octopod-planning-online-gait.md)

Goal: one tick of :class:`OnlinePlanner` well inside the 10 ms tick of a run paced at real time
(100 Hz), on the plane and on the 4 m sphere, for the issue's turning command. Baseline printed
beside it: the offline planner's cost per tick of the thesis walk (``plan_walk``, all ticks at once).
Prints the load (``os.getloadavg``) with the figures: timings here are noisy.

Usage: ``python bench/bench_online_planner.py [seconds]`` (default 10 s of sim time).
"""

from __future__ import annotations

import os
import sys
import time

from octopod_ros.core.planning.commands import BodyCommand
from octopod_ros.core.planning.online import OnlineConfig, OnlinePlanner
from octopod_ros.core.planning.plan import plan_walk

TICK_MS = 10.0


def per_tick_ms(config: OnlineConfig, n: int) -> tuple[float, float, float]:
    """(mean wall, mean CPU, worst CPU) time of one step over n ticks [ms] (CPU: this process only)."""
    planner = OnlinePlanner(config)
    planner.submit(BodyCommand(0, 0.075, 0.0, 0.1))
    worst = 0.0
    start, cpu = time.perf_counter(), time.process_time()
    for _ in range(n):
        t0 = time.process_time()
        planner.step()
        worst = max(worst, time.process_time() - t0)
    return (time.perf_counter() - start) / n * 1e3, (time.process_time() - cpu) / n * 1e3, worst * 1e3


def main() -> int:
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
    n = int(seconds * 100)
    t0 = time.perf_counter()
    offline = plan_walk()
    base = (time.perf_counter() - t0) / offline.n * 1e3
    print(f'load {os.getloadavg()[0]:.2f}; offline plan_walk (thesis walk, {offline.n} ticks): {base:.3f} ms per tick')
    for name, cfg in (('plane', OnlineConfig()),
                      ('sphere 4 m', OnlineConfig(surface='sqrt(x**2 + y**2 + (z + 4)**2) - 4'))):
        wall, mean, worst = per_tick_ms(cfg, n)
        verdict = 'met' if worst < TICK_MS else 'MISSED'
        print(f'online planner, {name}, {n} ticks of (0.075 m/s, 0.1 rad/s): CPU {mean:.2f} ms mean, '
              f'{worst:.2f} ms worst per tick (goal < {TICK_MS:g} ms: {verdict}); wall {wall:.2f} ms mean')
    print(f'load {os.getloadavg()[0]:.2f}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

"""Timing of the contact QP (docs/decisions/octopod-dynamics-contact-qp.md) beside the thesis' minimum-norm solver, in
one run.

Run:  . scripts/env.sh && python bench/bench_contact_qp.py [--ticks 400] [--repeat 3]

* one tick per call, as the dynamics node makes it (no time axis): assembly + solve for
  ``min_norm`` and ``contact_qp`` (warm-started from the previous tick), over consecutive ticks of
  the thesis walk around its fastest part (where the contact conditions are active); best and
  median per tick;
* the whole 40 s walk (4001 samples) from its body kinematics: assembly + solve, ``min_norm``
  (``walk_dynamics``) and ``contact_qp`` (``walk_force_distribution``), warm and cold, with the
  infeasible-tick count and the mean active-set iterations.

Goals: ≤ 2 ms per tick, ≤ 6 s for the whole walk. Pins itself to the idlest core, one
BLAS thread; prints the load average (the figures move with it on a shared machine).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from timing import pin_one_core

from octopod_ros.core import BodyKinematics, assemble_blocks, default_params, plan_walk, walk_dynamics, walk_kinematics
from octopod_ros.core.dynamics.contact_qp import solve_force_distribution
from octopod_ros.core.dynamics.walk_contact import plan_normals, walk_force_distribution


def _per_tick(params: Any, plan: Any, kin: Any, ticks: range, distribution: str) -> tuple[float, float]:
    """(best, median) wall time of one tick: assembly + solve, warm start carried along."""
    normals = plan_normals(plan)
    samples = [BodyKinematics(*(np.asarray(f)[k] for f in kin)) for k in ticks]
    times, warm = [], None
    for k, sample in zip(ticks, samples, strict=True):
        t0 = time.perf_counter()
        blocks = assemble_blocks(params, sample, plan.stance[k])
        sol = solve_force_distribution(blocks, distribution, normals[k], warm_start=warm)
        times.append(time.perf_counter() - t0)
        warm = sol.warm
    return min(times), float(np.median(times))


def _load() -> str:
    return 'load average {:.2f} {:.2f} {:.2f}'.format(*os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--ticks', type=int, default=400, help='consecutive ticks for the per-tick timing')
    parser.add_argument('--repeat', type=int, default=3, help='whole-walk repetitions (best is printed)')
    args = parser.parse_args()
    print(pin_one_core())
    params = default_params()
    plan = plan_walk()
    kin = walk_kinematics(params, plan)
    ticks = range(1800, 1800 + args.ticks)
    print(f'one tick per call (assembly + solve, ticks {ticks.start}..{ticks.stop - 1}), {_load()}:')
    for distribution in ('min_norm', 'contact_qp'):
        best, median = _per_tick(params, plan, kin, ticks, distribution)
        print(f'  {distribution:10s}  best {best * 1e3:6.3f} ms   median {median * 1e3:6.3f} ms   (goal <= 2 ms)')
    print(f'whole walk, {plan.n} samples, from the body kinematics (best of {args.repeat}), {_load()}:')
    best = min(_timed_walk(lambda: walk_dynamics(params, plan, static=False, body_kin=kin))
               for _ in range(args.repeat))
    print(f'  min_norm             {best:6.2f} s  ({best / plan.n * 1e3:.3f} ms/sample)')
    for warm in (True, False):
        results = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            w = walk_force_distribution(params, plan, body_kin=kin, warm=warm)
            results.append((time.perf_counter() - t0, w))
        dt, w = min(results, key=lambda r: r[0])
        print(f"  contact_qp {'warm' if warm else 'cold'}      {dt:6.2f} s  ({dt / plan.n * 1e3:.3f} ms/sample; "
              f'{int((~w.feasible).sum())} infeasible ticks at mu = {w.model.mu:g}; '
              f'{w.iterations.mean():.2f} iterations/tick)   (goal <= 6 s)')
    print(_load())


def _timed_walk(fn: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == '__main__':
    main()

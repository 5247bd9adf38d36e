"""Timing of the octopod inverse dynamics (Silva Rico 2009, §3.3, Appendix D): prints figures only.

Run:  . scripts/env.sh && python bench/bench_octopod_dynamics.py [--repeat 3]

Side by side in one run, on samples of the thesis walk (3 m, 40 s, 100 Hz, 4001 samples):

* per-sample solve of the structured solver (octopod_ros.core.dynamics.min_norm, elimination along
  the chains), one sample per call as the dynamics node makes it (no leading time axis, the model
  built once), with and without the assembly: best and median of many short timed windows (a
  preempted window only moves the median);
* the dense references on the same 309 × 342 system: numpy.linalg.lstsq, numpy.linalg.pinv and
  the normal equations Aᵀ (A Aᵀ)⁻¹ b with a dense solve;
* the whole walk (assembly + solve, static, dynamic and both with one factorisation), plus the
  kinematics pipeline (IK → rates → body kinematics) for reference.

Targets: ≤ 1 ms per sample including assembly; whole walk ≤ 4 s. The single-call target
is judged on the median (it must hold reliably, not only in the luckiest window).
Pins itself to the idlest allowed core (``os.sched_setaffinity``, Linux), one BLAS thread.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

# One BLAS thread: the machine has 2 shared cores; threaded OpenBLAS on a loaded machine makes the
# dense references several times slower than their single-thread figures.
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from timing import pin_one_core
from timing import timed as _timed

from octopod_ros.core.dynamics.min_norm import solve_min_norm
from octopod_ros.core.dynamics.newton_euler import assemble_blocks, to_dense
from octopod_ros.core.dynamics.walk_dynamics import (
    _slice_kin,
    walk_dynamics,
    walk_dynamics_both,
    walk_kinematics,
)
from octopod_ros.core.model import build_model
from octopod_ros.core.params import default_params
from octopod_ros.core.planning.plan import plan_walk


def _best(fn: Callable[[], object], repeat: int) -> float:
    return _timed(fn, repeat)[0]






def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--repeat', type=int, default=3, help='repetitions of the dense and walk figures (best)')
    ap.add_argument('--samples', type=int, default=20, help='walk samples used for the single-sample calls')
    ap.add_argument('--windows', type=int, default=200,
                    help='timed windows (one pass over the samples each) of the structured single calls')
    args = ap.parse_args()
    note = pin_one_core()
    p = build_model(default_params())
    t0 = time.perf_counter()
    plan = plan_walk()
    t_plan = time.perf_counter() - t0
    t_kin = _best(lambda: walk_kinematics(p, plan), args.repeat)
    bk = walk_kinematics(p, plan)
    n = plan.t.shape[0]
    picks = np.linspace(0, n - 1, args.samples).astype(int)
    # one sample per call, no leading time axis (as octopod_ros.nodes.dynamics_node calls it)
    singles = [(_slice_kin(bk, int(k)), plan.stance[k]) for k in picks]
    dense = [to_dense(assemble_blocks(p, kin, st)) for kin, st in singles]

    def per_sample(fn: Callable[[int], object], repeat: int = args.repeat) -> tuple[float, float]:
        best, median = _timed(lambda: [fn(i) for i in range(len(singles))], repeat)
        return best / len(singles), median / len(singles)

    def one_call(fn: Callable[[int], object]) -> tuple[float, float]:
        per_sample(fn, 5)  # warm-up (caches, allocator)
        return per_sample(fn, args.windows)

    t_struct_full = one_call(lambda i: solve_min_norm(assemble_blocks(p, *singles[i]), refine=False))
    blocks1 = [assemble_blocks(p, *s) for s in singles]
    t_asm = one_call(lambda i: assemble_blocks(p, *singles[i]))
    t_struct = one_call(lambda i: solve_min_norm(blocks1[i], refine=False))
    t_struct_ref = one_call(lambda i: solve_min_norm(blocks1[i], refine=True))
    t_lstsq = per_sample(lambda i: np.linalg.lstsq(*dense[i], rcond=None))
    t_pinv = per_sample(lambda i: np.linalg.pinv(dense[i][0]) @ dense[i][1])
    t_normal = per_sample(lambda i: dense[i][0].T @ np.linalg.solve(dense[i][0] @ dense[i][0].T, dense[i][1]))
    err = max(np.linalg.norm(solve_min_norm(blocks1[i], refine=False).x
                             - np.linalg.lstsq(*dense[i], rcond=None)[0])
              / np.linalg.norm(np.linalg.lstsq(*dense[i], rcond=None)[0]) for i in range(len(singles)))

    t_walk_dyn = _best(lambda: walk_dynamics(p, plan, static=False, body_kin=bk), args.repeat)
    t_walk_st = _best(lambda: walk_dynamics(p, plan, static=True, body_kin=bk), args.repeat)
    t_walk_both = _best(lambda: walk_dynamics_both(p, plan, body_kin=bk), args.repeat)

    print(f'octopod inverse dynamics, A = 309 x 342 (two swing legs), {args.samples} samples of the walk, '
          f'{note}; OPENBLAS_NUM_THREADS={os.environ["OPENBLAS_NUM_THREADS"]}, numpy {np.__version__}, '
          f'load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores')
    print(f'structured figures: {args.windows} windows of {args.samples} calls; dense: best of {args.repeat}')
    print(f'{"method (one sample per call, no time axis)":<52}{"best ms":>10}{"median ms":>11}')
    rows = [
        ('structured block solver, assembly + solve', t_struct_full),
        ('structured block solver, assembly only', t_asm),
        ('structured block solver, solve only', t_struct),
        ('structured block solver + 1 refinement step', t_struct_ref),
        ('dense numpy.linalg.lstsq (SVD)', t_lstsq),
        ('dense numpy.linalg.pinv @ b', t_pinv),
        ('dense normal equations A^T (A A^T)^-1 b', t_normal),
    ]
    for name, (best, median) in rows:
        print(f'{name:<52}{1e3 * best:>10.3f}{1e3 * median:>11.3f}')
    print(f'max relative difference structured vs lstsq: {err:.2e}')
    print()
    print(f'whole walk, {n} samples (vectorised, chunks of 1000), kinematics given:')
    for name, t in (('dynamic (assembly + solve)', t_walk_dyn), ('static (assembly + solve)', t_walk_st),
                    ('static + dynamic, one factorisation', t_walk_both)):
        print(f'  {name:<48}{t:>8.3f} s   {1e3 * t / n:>7.3f} ms/sample')
    print(f'  (plan_walk {t_plan:.3f} s; kinematics IK -> rates -> body {t_kin:.3f} s)')
    print()
    per_ok = t_struct_full[1] <= 1e-3
    amort_ok = t_walk_dyn / n <= 1e-3
    walk_ok = t_walk_dyn <= 4.0
    print(f'target <= 1 ms/sample incl. assembly: single call {"MET" if per_ok else "NOT met"} '
          f'({1e3 * t_struct_full[1]:.3f} ms median, {1e3 * t_struct_full[0]:.3f} ms best), '
          f'batched {"MET" if amort_ok else "NOT met"} ({1e3 * t_walk_dyn / n:.3f} ms)')
    print(f'target whole walk <= 4 s: {"MET" if walk_ok else "NOT met"} ({t_walk_dyn:.3f} s dynamic; '
          f'{t_walk_both:.3f} s static + dynamic)')


if __name__ == '__main__':
    main()

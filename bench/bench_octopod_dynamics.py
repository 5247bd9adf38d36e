"""Timing of the octopod inverse dynamics (spec octopod §4.6–4.7): prints figures, asserts nothing.

Run:  . .venv/bin/activate && python bench/bench_octopod_dynamics.py [--repeat 3]

Side by side in one run, on samples of the thesis walk (3 m, 40 s, 100 Hz, 4001 samples):

* per-sample solve of the structured solver (octopod_ros.core.min_norm, method "tree"), one sample per
  call, with and without the assembly;
* the dense references on the same 309 × 342 system: numpy.linalg.lstsq, numpy.linalg.pinv and
  the normal equations Aᵀ (A Aᵀ)⁻¹ b with a dense solve;
* the whole walk (assembly + solve, static, dynamic and both with one factorisation), plus the
  kinematics pipeline (IK → rates → body kinematics) for reference.

Targets (brief): ≤ 1 ms per sample including assembly; whole walk ≤ 4 s.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

# One BLAS thread: the machine has 2 shared cores; threaded OpenBLAS on a loaded machine makes the
# dense references several times slower than their single-thread figures (environment.md anchors).
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from octopod_ros.core.min_norm import solve_min_norm  # noqa: E402
from octopod_ros.core.newton_euler import assemble_blocks, to_dense  # noqa: E402
from octopod_ros.core.params import default_params  # noqa: E402
from octopod_ros.core.plan import plan_walk  # noqa: E402
from octopod_ros.core.walk_dynamics import (  # noqa: E402
    _slice_kin,
    walk_dynamics,
    walk_dynamics_both,
    walk_kinematics,
)


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--repeat', type=int, default=3, help='repetitions (the best is printed)')
    ap.add_argument('--samples', type=int, default=20, help='single-sample calls per method')
    args = ap.parse_args()
    p = default_params()
    t0 = time.perf_counter()
    plan = plan_walk()
    t_plan = time.perf_counter() - t0
    t_kin = _best(lambda: walk_kinematics(p, plan), args.repeat)
    bk = walk_kinematics(p, plan)
    n = plan.t.shape[0]
    picks = np.linspace(0, n - 1, args.samples).astype(int)
    singles = [(_slice_kin(bk, slice(k, k + 1)), plan.stance[k:k + 1]) for k in picks]
    dense = [to_dense(assemble_blocks(p, kin, st)) for kin, st in singles]
    dense = [(A[0], b[0]) for A, b in dense]

    def per_sample(fn) -> float:
        return _best(lambda: [fn(i) for i in range(len(singles))], args.repeat) / len(singles)

    t_struct_full = per_sample(lambda i: solve_min_norm(assemble_blocks(p, *singles[i]), refine=False))
    blocks1 = [assemble_blocks(p, *s) for s in singles]
    t_struct = per_sample(lambda i: solve_min_norm(blocks1[i], refine=False))
    t_struct_ref = per_sample(lambda i: solve_min_norm(blocks1[i], refine=True))
    t_lstsq = per_sample(lambda i: np.linalg.lstsq(*dense[i], rcond=None))
    t_pinv = per_sample(lambda i: np.linalg.pinv(dense[i][0]) @ dense[i][1])
    t_normal = per_sample(lambda i: dense[i][0].T @ np.linalg.solve(dense[i][0] @ dense[i][0].T, dense[i][1]))
    err = max(np.linalg.norm(solve_min_norm(blocks1[i], refine=False).x[0]
                             - np.linalg.lstsq(*dense[i], rcond=None)[0])
              / np.linalg.norm(np.linalg.lstsq(*dense[i], rcond=None)[0]) for i in range(len(singles)))

    t_walk_dyn = _best(lambda: walk_dynamics(p, plan, static=False, body_kin=bk), args.repeat)
    t_walk_st = _best(lambda: walk_dynamics(p, plan, static=True, body_kin=bk), args.repeat)
    t_walk_both = _best(lambda: walk_dynamics_both(p, plan, body_kin=bk), args.repeat)

    print(f'octopod inverse dynamics, A = 309 x 342 (two swing legs), {args.samples} samples of the walk,'
          f' best of {args.repeat}; OPENBLAS_NUM_THREADS={os.environ["OPENBLAS_NUM_THREADS"]}, '
          f'load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores')
    print(f'{"method (one sample per call)":<52}{"ms/sample":>12}')
    rows = [
        ('structured block solver, assembly + solve', t_struct_full),
        ('structured block solver, solve only', t_struct),
        ('structured block solver + 1 refinement step', t_struct_ref),
        ('dense numpy.linalg.lstsq (SVD)', t_lstsq),
        ('dense numpy.linalg.pinv @ b', t_pinv),
        ('dense normal equations A^T (A A^T)^-1 b', t_normal),
    ]
    for name, t in rows:
        print(f'{name:<52}{1e3 * t:>12.3f}')
    print(f'max relative difference structured vs lstsq: {err:.2e}')
    print()
    print(f'whole walk, {n} samples (vectorised, chunks of 1000), kinematics given:')
    for name, t in (('dynamic (assembly + solve)', t_walk_dyn), ('static (assembly + solve)', t_walk_st),
                    ('static + dynamic, one factorisation', t_walk_both)):
        print(f'  {name:<48}{t:>8.3f} s   {1e3 * t / n:>7.3f} ms/sample')
    print(f'  (plan_walk {t_plan:.3f} s; kinematics IK -> rates -> body {t_kin:.3f} s)')
    print()
    per_ok = t_struct_full <= 1e-3
    amort_ok = t_walk_dyn / n <= 1e-3
    walk_ok = t_walk_dyn <= 4.0
    print(f'target <= 1 ms/sample incl. assembly: single call {"MET" if per_ok else "NOT met"} '
          f'({1e3 * t_struct_full:.3f} ms), batched {"MET" if amort_ok else "NOT met"} '
          f'({1e3 * t_walk_dyn / n:.3f} ms)')
    print(f'target whole walk <= 4 s: {"MET" if walk_ok else "NOT met"} ({t_walk_dyn:.3f} s dynamic; '
          f'{t_walk_both:.3f} s static + dynamic)')


if __name__ == '__main__':
    main()

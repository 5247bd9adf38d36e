"""QP solvers on the octopod contact QP: accuracy, speed, warm start. Prints a table.

Run:  . scripts/env.sh && python bench/compare_contact_qp_solvers.py [--samples 200] [--mu 1.0]

Every solver gets the same reduced QPs (:func:`octopod_ros.core.dynamics.contact_qp.reduced_qp`) of
consecutive samples of the thesis walk (default t = 19.0–21.0 s, the fastest part, with
infeasible samples at μ = 1), through its own Python API (no wrapper overhead), solved in walk
order; solvers with a warm start get the previous sample's solution. Columns: solved/infeasible
counts, max relative residual ‖Ax − b‖/‖b‖ of the full 342-unknown system, max contact-row
violation [N], max relative difference of x from DAQP, median and max time per solve [ms].

Only the pinned solver (daqp, requirements.txt) is required; the others are compared when
importable, e.g. after ``pip install --target /tmp/qp_cmp proxsuite==0.8.0 clarabel==0.11.1
osqp==1.1.3 quadprog==0.1.14 piqp==0.6.4`` and ``PYTHONPATH=/tmp/qp_cmp:/tmp/qp_cmp/cmeel.prefix/
lib/python3.11/site-packages``. The figures recorded in
docs/decisions/octopod-dynamics-contact-qp.md came from this script.
"""

from __future__ import annotations

import argparse
import importlib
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

from octopod_ros.core import (
    BodyKinematics,
    WalkConfig,
    assemble_blocks,
    default_params,
    plan_walk,
    to_dense,
    walk_kinematics,
)
from octopod_ros.core.dynamics.contact_qp import ContactModel, ReducedQP, chain_reduction, reduced_qp
from octopod_ros.core.dynamics.walk_contact import plan_normals

INF = 1e20

# A solver: (H, f, A_eq, b_eq, C, d, warm) -> (z or None if infeasible/failed, warm state for the next)
Solver = Callable[..., tuple[Any, Any]]


def _daqp() -> Solver:
    daqp = importlib.import_module('daqp')

    def solve(H: Any, f: Any, A_eq: Any, b_eq: Any, C: Any, d: Any, warm: Any) -> Any:
        A = np.vstack([A_eq, C])
        sense = np.r_[np.full(len(b_eq), 5), np.zeros(len(d))].astype(np.int32)
        z, _, flag, info = daqp.solve(H, f, A, np.r_[b_eq, d], np.r_[b_eq, np.full(len(d), -INF)], sense,
                                      primal_tol=1e-9, dual_start=warm)
        return (z, info['lam']) if flag == 1 else (None, None)
    return solve


def _quadprog() -> Solver:
    quadprog = importlib.import_module('quadprog')

    def solve(H: Any, f: Any, A_eq: Any, b_eq: Any, C: Any, d: Any, warm: Any) -> Any:  # noqa: ARG001 - no warm start
        try:
            z = quadprog.solve_qp(H, -f, np.vstack([A_eq, -C]).T, np.r_[b_eq, -d], len(b_eq))[0]
        except ValueError:  # "constraints are inconsistent, no solution"
            return None, None
        return z, None
    return solve


def _proxsuite() -> Solver:
    proxsuite = importlib.import_module('proxsuite')

    def solve(H: Any, f: Any, A_eq: Any, b_eq: Any, C: Any, d: Any, warm: Any) -> Any:
        qp = proxsuite.proxqp.dense.QP(H.shape[0], len(b_eq), len(d))
        qp.settings.eps_abs, qp.settings.eps_rel = 1e-10, 0.0
        if warm is not None:
            qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START
        qp.init(H, f, A_eq, b_eq, C, np.full(len(d), -INF), d)
        if warm is None:
            qp.solve()
        else:
            qp.solve(*warm)
        ok = qp.results.info.status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
        r = qp.results
        return (r.x.copy(), (r.x.copy(), r.y.copy(), r.z.copy())) if ok else (None, None)
    return solve


def _clarabel() -> Solver:
    clarabel = importlib.import_module('clarabel')
    sparse = importlib.import_module('scipy.sparse')

    def solve(H: Any, f: Any, A_eq: Any, b_eq: Any, C: Any, d: Any, warm: Any) -> Any:  # noqa: ARG001 - no warm start
        s = clarabel.DefaultSettings()
        s.verbose = False
        s.tol_gap_abs = s.tol_gap_rel = s.tol_feas = 1e-10
        cones = [clarabel.ZeroConeT(len(b_eq)), clarabel.NonnegativeConeT(len(d))]
        sol = clarabel.DefaultSolver(sparse.csc_matrix(np.triu(H)), f, sparse.csc_matrix(np.vstack([A_eq, C])),
                                     np.r_[b_eq, d], cones, s).solve()
        return (np.array(sol.x), None) if str(sol.status) == 'Solved' else (None, None)
    return solve


def _osqp() -> Solver:
    osqp = importlib.import_module('osqp')
    sparse = importlib.import_module('scipy.sparse')

    def solve(H: Any, f: Any, A_eq: Any, b_eq: Any, C: Any, d: Any, warm: Any) -> Any:
        m = osqp.OSQP()
        m.setup(P=sparse.csc_matrix(np.triu(H)), q=f, A=sparse.csc_matrix(np.vstack([A_eq, C])),
                l=np.r_[b_eq, np.full(len(d), -INF)], u=np.r_[b_eq, d], eps_abs=1e-10, eps_rel=0.0,
                max_iter=20000, polishing=True, verbose=False)
        if warm is not None:
            m.warm_start(x=warm[0], y=warm[1])
        r = m.solve()
        ok = r.info.status in ('solved',)
        return (r.x, (r.x, r.y)) if ok else (None, None)
    return solve


def _piqp() -> Solver:
    piqp = importlib.import_module('piqp')

    def solve(H: Any, f: Any, A_eq: Any, b_eq: Any, C: Any, d: Any, warm: Any) -> Any:  # noqa: ARG001 - no warm start
        s = piqp.DenseSolver()
        s.settings.eps_abs, s.settings.eps_rel = 1e-10, 0.0
        s.setup(np.asfortranarray(H), f, np.asfortranarray(A_eq), b_eq, np.asfortranarray(C), None, d)
        ok = s.solve() == piqp.PIQP_SOLVED
        return (s.result.x.copy(), None) if ok else (None, None)
    return solve


WARM = {'daqp', 'proxsuite', 'osqp'}  # solvers given the previous solution (the others start cold anyway)
SOLVERS = {'daqp': _daqp, 'quadprog': _quadprog, 'proxsuite': _proxsuite, 'clarabel': _clarabel,
           'osqp': _osqp, 'piqp': _piqp}


def _problems(start: int, n: int, model: ContactModel) -> tuple[list[tuple[ReducedQP, int]], Any, Any, Any]:
    params = default_params()
    plan = plan_walk(WalkConfig())
    kin = walk_kinematics(params, plan)
    sl = slice(start, start + n)
    blocks = assemble_blocks(params, BodyKinematics(*(np.asarray(f)[sl] for f in kin)), plan.stance[sl])
    red = chain_reduction(blocks)
    normals = plan_normals(plan)[sl]
    out = []
    for k in range(n):
        one = type(blocks)._make(a[k:k + 1] for a in blocks)
        out.append((reduced_qp(one, red.take(slice(k, k + 1)), normals[k:k + 1], model), k))
    return out, blocks, red, to_dense(blocks)


def _x_of(z: Any, qp: ReducedQP, red: Any, k: int) -> Any:
    u = np.zeros(96)
    u[qp.u_cols] = z[:qp.u_cols.size]
    xc = (np.einsum('lku,lu->lk', red.T[k], u.reshape(8, 12)) + red.t[k, ..., 0]).reshape(-1)
    return np.r_[xc, z[qp.u_cols.size:], np.zeros(3)]


def fmt(values: list[float]) -> str:
    """Largest value in the table's format, '-' if none."""
    return f'{max(values):.1e}' if values else '-'


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--samples', type=int, default=200)
    parser.add_argument('--start', type=int, default=1900)
    parser.add_argument('--mu', type=float, default=1.0)
    args = parser.parse_args()
    note = pin_one_core()
    model = ContactModel(mu=args.mu)
    problems, _, red, (A, b) = _problems(args.start, args.samples, model)
    print(f'{args.samples} walk samples from t = {args.start / 100:.2f} s, mu = {args.mu:g}, '
          f'{model.faces}-face pyramid; {note}')
    print(f'reduced QP: {problems[0][0].H.shape[1]} variables, {problems[0][0].A_eq.shape[1]} equalities, '
          f'{problems[0][0].C.shape[1]} inequalities (full system: {A.shape[1]} x {A.shape[2]})')
    ref: dict[int, Any] = {}
    print(f"{'solver':10s} {'solved':>6s} {'infeas':>6s} {'max rel res':>11s} {'max viol N':>10s} "
          f"{'vs daqp':>8s} {'median ms':>9s} {'max ms':>7s} {'cold ms':>7s}")
    for name, make in SOLVERS.items():
        try:
            solve = make()
        except ImportError:
            print(f'{name:10s} (not installed)')
            continue
        warm, times, res, viol, diff, solved = None, [], [], [], [], 0
        for qp, k in problems:
            args_k = (qp.H[0], qp.f[0], qp.A_eq[0], qp.b_eq[0], qp.C[0], qp.d)
            t0 = time.perf_counter()
            z, warm = solve(*args_k, warm)
            times.append(time.perf_counter() - t0)
            if z is None:
                continue
            solved += 1
            x = _x_of(z, qp, red, k)
            res.append(float(np.linalg.norm(A[k] @ x - b[k]) / np.linalg.norm(b[k])))
            viol.append(max(0.0, float((qp.C[0] @ z - qp.d).max())))
            if name == 'daqp':
                ref[k] = x
            elif k in ref:
                diff.append(np.abs(x - ref[k]).max() / np.abs(ref[k]).max())
        cold = '-'
        if name in WARM:  # the same sequence again, every solve cold
            cold_times = []
            for qp, _ in problems:
                t0 = time.perf_counter()
                solve(qp.H[0], qp.f[0], qp.A_eq[0], qp.b_eq[0], qp.C[0], qp.d, None)
                cold_times.append(time.perf_counter() - t0)
            cold = f'{np.median(cold_times) * 1e3:.3f}'
        print(f'{name:10s} {solved:6d} {len(problems) - solved:6d} {fmt(res):>11s} {fmt(viol):>10s} '
              f'{fmt(diff):>8s} {np.median(times) * 1e3:9.3f} {max(times) * 1e3:7.2f} {cold:>7s}')


if __name__ == '__main__':
    main()

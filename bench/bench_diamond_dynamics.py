"""Timing of the diamond inverse dynamics, measured side by side in one run (prints figures).

    . scripts/env.sh && python bench/bench_diamond_dynamics.py [--n 2000] [--repeat 5]

Rows (per sample, best of ``--repeat``): the project's batch path (one call on (N, 2)), its
scalar path (one call per (2,) sample), the thesis-structured batch path, and the oracle recipes
(Pinocchio RNEA + projection, MuJoCo mj_inverse + projection, sympy constrained Lagrangian), each
including its own kinematics. Goal: batch ≥ 10× faster per sample than the oracle recipe.
Also prints the max |Δτ| of each oracle against the batch path on the same samples.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout
# the oracles (test dependencies)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test' / 'diamond_ros' / 'core'))

from diamond_ros.core.dynamics import forward_dynamics, inverse_dynamics
from diamond_ros.core.dynamics_thesis import inverse_dynamics_thesis
from diamond_ros.core.kinematics import ik_position
from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.trajectory import semi_ellipse


def best_of(fn: Callable[[], object], repeat: int) -> float:
    best = float('inf')
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--n', type=int, default=2000, help='samples along T1 (batch size)')
    ap.add_argument('--n-oracle', type=int, default=300, help='samples for the (slow) oracle recipes')
    ap.add_argument('--repeat', type=int, default=5)
    ap.add_argument('--set', default='T1', choices=['T1', 'T2'])
    args = ap.parse_args()
    p = APPENDIX_B
    plan = semi_ellipse(args.set)
    r = plan.sample(plan.time_grid(args.n))
    q, qd, qdd = r.q, r.qd, r.qdd
    ro = plan.sample(plan.time_grid(args.n_oracle))

    rows: list[tuple[str, float, int]] = []
    rows.append(('project batch   inverse_dynamics (N,2)',
                 best_of(lambda: inverse_dynamics(p, q, qd, qdd), args.repeat), args.n))
    rows.append(('project thesis  inverse_dynamics_thesis (N,2)',
                 best_of(lambda: inverse_dynamics_thesis(p, q, qd, qdd), args.repeat), args.n))
    m = min(args.n, 500)
    rows.append(('project scalar  inverse_dynamics (2,) loop',
                 best_of(lambda: [inverse_dynamics(p, q[k], qd[k], qdd[k]) for k in range(m)], args.repeat), m))
    rows.append(('  of which      kinematics.ik_position (2,) loop',
                 best_of(lambda: [ik_position(p, q[k]) for k in range(m)], args.repeat), m))
    rows.append(('project batch   forward_dynamics (N,2)',
                 best_of(lambda: forward_dynamics(p, q, qd, qdd), args.repeat), args.n))
    rows.append(('project scalar  forward_dynamics (2,) loop (integrator RHS)',
                 best_of(lambda: [forward_dynamics(p, q[k], qd[k], qdd[k]) for k in range(m)], args.repeat), m))

    ours_o = inverse_dynamics(p, ro.q, ro.qd, ro.qdd)
    errors: list[tuple[str, float]] = []
    oracles: list[tuple[str, Any]] = []
    try:
        from oracles.pinocchio_diamond import PinocchioDiamond

        oracles += [('Pinocchio RNEA+projection (mimic)', PinocchioDiamond(p, 'mimic')),
                    ('Pinocchio RNEA+projection (loops)', PinocchioDiamond(p, 'loops'))]
    except ImportError as err:
        print(f'# pinocchio unavailable: {err}')
    try:
        from oracles.mujoco_diamond import MujocoDiamond

        oracles.append(('MuJoCo mj_inverse+projection', MujocoDiamond(p)))
    except ImportError as err:
        print(f'# mujoco unavailable: {err}')
    for name, oracle in oracles:
        def oracle_tau(o: Any = oracle) -> np.ndarray:
            return np.asarray(o.inverse_dynamics(ro.q, ro.qd, ro.qdd))

        rows.append((f'oracle          {name}', best_of(oracle_tau, args.repeat), args.n_oracle))
        errors.append((name, float(np.abs(oracle_tau() - ours_o).max())))
    try:
        from oracles.sympy_diamond import SympyDiamond

        t0 = time.perf_counter()
        sym = SympyDiamond()
        build = time.perf_counter() - t0
        ns = min(args.n_oracle, 100)
        rows.append((f'oracle          sympy Lagrangian+multipliers (build {build:.2f} s once)',
                     best_of(lambda: sym.inverse_dynamics(p, ro.q[:ns], ro.qd[:ns], ro.qdd[:ns]), 2), ns))
        tau_sym = sym.inverse_dynamics(p, ro.q[:ns], ro.qd[:ns], ro.qdd[:ns])
        errors.append(('sympy', float(np.abs(tau_sym - ours_o[:ns]).max())))
    except ImportError as err:
        print(f'# sympy unavailable: {err}')

    batch = rows[0][1] / rows[0][2]
    print(f'# diamond inverse dynamics, trajectory {args.set}, numpy {np.__version__}')
    print(f'{"path":72s} {"N":>6s} {"us/sample":>10s} {"x batch":>8s}')
    for name, t, n in rows:
        per = t / n
        print(f'{name:72s} {n:6d} {per * 1e6:10.3f} {per / batch:8.1f}')
    print('# max |tau_oracle - tau_project| [N m] on the oracle samples')
    for name, e in errors:
        print(f'{name:72s} {e:.3e}')
    # ---- forward simulation (3 s) wall time (diamond_ros/core/simulate.py; its right-hand side is the
    # ---- 'forward_dynamics (2,) loop' row above)
    from diamond_ros.core import TorqueTable, feedforward, simulate
    from diamond_ros.core import semi_ellipse as make_semi_ellipse

    traj = make_semi_ellipse(args.set, 'right_to_left')
    q0 = traj.sample(0.0).q
    print(f'# forward simulation of the 3 s trajectory {args.set}, right to left, from rest (DOP853)')
    for label, torque, tol in (
            ('exact feedforward tau(t), rtol 1e-10', feedforward(p, traj), (1e-10, 1e-12)),
            ('10 ms torque table (thesis From Workspace), rtol 1e-10', TorqueTable.from_trajectory(p, traj),
             (1e-10, 1e-12)),
            ('10 ms torque table, rtol 1e-6', TorqueTable.from_trajectory(p, traj), (1e-6, 1e-9))):
        t0 = time.perf_counter()
        sim = simulate(p, q0, np.zeros(2), traj.duration, torque, rtol=tol[0], atol=tol[1])
        wall = time.perf_counter() - t0
        final = float(np.abs(sim.q[-1] - traj.sample(sim.t[-1]).q).max())
        print(f'{label:72s} wall {wall:7.3f} s  status {sim.status}  final error {final * 1e3:.4f} mm')


if __name__ == '__main__':
    main()

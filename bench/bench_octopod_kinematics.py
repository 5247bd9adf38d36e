"""Throughput of the octopod kinematics core: IK + rates + accelerations for all 8 legs.

Targets (the goals of docs/decisions/speed-octopod-readable-first.md): 4,000 samples in ≤ 0.2 s on one core; one sample
(all 8 legs) ≤ 1 ms. The
model is built once (``build_model``), as the IK node does; the figure of the same single call given
the description instead (the model then built on every call) is printed beside it.
Prints the measured figures (best and median of several repeats, wall clock) and whether each
target is met (on the best figure, as timeit does: the median shows the effect of other load).
Pins itself to the idlest core (``os.sched_setaffinity``, Linux) and sets the BLAS thread counts to
1. Run: ``. scripts/env.sh && python bench/bench_octopod_kinematics.py``.
"""

from __future__ import annotations

import os

os.environ.setdefault('OMP_NUM_THREADS', '1')
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
os.environ.setdefault('MKL_NUM_THREADS', '1')

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from timing import pin_one_core, timed

from octopod_ros.core import (
    LegRates,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    OctopodModel,
    OctopodParams,
    body_kinematics,
    build_model,
    default_params,
    leg_ik,
    leg_rates_accelerations,
    module_accel,
    module_state,
    module_twist,
)

R1_X = np.array([[0.0, 0.0, 0.20], [-0.44, 0.0, 0.20]])
R1_FEET = np.array([
    [0.06, 0.37, 0], [0.06, -0.37, 0], [-0.12, 0.28, 0], [-0.12, -0.28, 0],
    [-0.26, 0.28, 0], [-0.26, -0.28, 0], [-0.44, 0.37, 0], [-0.44, -0.37, 0]], dtype=float)


Inputs = tuple[ModuleState, np.ndarray, ModuleTwist, np.ndarray, ModuleAccel, np.ndarray]


def inputs(n: int, seed: int = 0) -> Inputs:
    """A smooth random motion around case R1: module states, feet and their derivatives."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 5.0, n)[:, None, None]
    w = rng.uniform(0.5, 2.0, (2, 3))
    e, e1, e2 = 0.03 * np.sin(w * t), 0.03 * w * np.cos(w * t), -0.03 * w**2 * np.sin(w * t)
    x, x1, x2 = R1_X + 0.01 * np.sin(w * t), 0.01 * w * np.cos(w * t), -0.01 * w**2 * np.sin(w * t)
    wf = rng.uniform(0.5, 2.0, (8, 3))
    f, f1, f2 = R1_FEET + 0.01 * np.sin(wf * t), 0.01 * wf * np.cos(wf * t), -0.01 * wf**2 * np.sin(wf * t)
    ms = module_state(x, e)
    return ms, f, module_twist(e, e1, x1), f1, module_accel(e, e1, e2, x2), f2


def run(p: OctopodModel | OctopodParams, ms: ModuleState, f: np.ndarray, tw: ModuleTwist, f1: np.ndarray,
        ac: ModuleAccel, f2: np.ndarray, *, bodies: bool = False) -> LegRates:
    """IK + rates + accelerations (and the body kinematics) of the given samples."""
    ik = leg_ik(p, ms, f)
    r = leg_rates_accelerations(p, ik, tw, f1, ac, f2)
    if bodies:
        body_kinematics(p, ms, ik, tw, r.theta_dot, ac, r.theta_ddot)
    return r








def main() -> None:
    note = pin_one_core()
    params = default_params()
    p = build_model(params)
    n = 4000
    batch = inputs(n)
    run(p, *batch)
    t_batch, m_batch = timed(lambda: run(p, *batch), 15)
    t_batch_b, m_batch_b = timed(lambda: run(p, *batch, bodies=True), 5)
    ms, f, tw, f1, ac, f2 = batch
    one: Inputs = (ModuleState(ms.x_c[0], ms.R[0]), f[0], ModuleTwist(tw.v_c[0], tw.omega[0]), f1[0],
                   ModuleAccel(ac.a_c[0], ac.alpha[0]), f2[0])
    run(p, *one)
    k = 20  # calls per timed window: many short windows, so that the best one is rarely preempted
    t_one, m_one = (t / k for t in timed(lambda: [run(p, *one) for _ in range(k)], 100))
    t_one_b, m_one_b = (t / k for t in timed(lambda: [run(p, *one, bodies=True) for _ in range(k)], 25))
    t_one_d, m_one_d = (t / k for t in timed(lambda: [run(params, *one) for _ in range(k)], 25))

    def ok(met: bool) -> str:
        return 'MET' if met else 'NOT MET'

    print(f'octopod kinematics bench, {note}, numpy {np.__version__}')
    print(f'batch  IK + rates + accelerations, {n} samples x 8 legs: {t_batch * 1e3:8.2f} ms best, '
          f'{m_batch * 1e3:.2f} ms median ({n / t_batch:,.0f} samples/s)   target <= 200 ms: '
          f'{ok(t_batch <= 0.2)}')
    print(f'single IK + rates + accelerations, 1 sample x 8 legs:    {t_one * 1e3:8.3f} ms best, '
          f'{m_one * 1e3:.3f} ms median   target <= 1 ms: {ok(t_one <= 1e-3)}')
    print(f'(with body_kinematics: batch {t_batch_b * 1e3:.2f} / {m_batch_b * 1e3:.2f} ms, single '
          f'{t_one_b * 1e3:.3f} / {m_one_b * 1e3:.3f} ms best / median; no target)')
    print(f'(single call given the description, model built per call: {t_one_d * 1e3:.3f} / '
          f'{m_one_d * 1e3:.3f} ms best / median)')


if __name__ == '__main__':
    main()

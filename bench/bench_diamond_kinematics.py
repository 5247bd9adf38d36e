"""Throughput of the diamond kinematics (García Gálvez 2008, §3.3): batch and scalar. Prints figures; asserts nothing.

Usage: python bench/bench_diamond_kinematics.py [n_batch]
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from diamond_ros.core import APPENDIX_B, ik_acceleration, ik_position, ik_velocity, semi_ellipse
from diamond_ros.core.simulate import feedforward, simulate


def _best(fn: Callable[[], object], repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(n: int = 100_000) -> None:
    p = APPENDIX_B
    traj = semi_ellipse('T1')
    ref = traj.sample(traj.time_grid(n))

    def full(q: np.ndarray = ref.q, qd: np.ndarray = ref.qd, qdd: np.ndarray = ref.qdd) -> np.ndarray:
        ik = ik_position(p, q, time_axis=True)
        w = ik_velocity(p, ik, qd)
        return ik_acceleration(p, ik, w, qdd)

    t = _best(full, 5)
    print(f'batch IK position+velocity+acceleration, {n} samples (T1): {t * 1e3:.1f} ms '
          f'= {n / t:,.0f} samples/s')
    t = _best(lambda: ik_position(p, ref.q), 5)
    print(f'batch IK position only, {n} samples: {t * 1e3:.1f} ms = {n / t:,.0f} samples/s')

    q, qd, qdd = ref.q[n // 3], ref.qd[n // 3], ref.qdd[n // 3]
    m = 2000
    t = _best(lambda: [ik_position(p, q) for _ in range(m)], 3)
    print(f'scalar ik_position: {t / m * 1e6:.1f} us/call')
    t = _best(lambda: [full(q, qd, qdd) for _ in range(m)], 3)
    print(f'scalar position+velocity+acceleration: {t / m * 1e6:.1f} us/call')

    tr2 = semi_ellipse('T2')
    r0 = tr2.sample(0.0)
    t0 = time.perf_counter()
    res = simulate(p, r0.q, r0.qd, tr2.duration, feedforward(p, tr2))
    dt = time.perf_counter() - t0
    print(f'simulate T2 exact feedforward, 3 s, DOP853 rtol 1e-10: {dt:.2f} s wall, '
          f'{res.t.size} steps, status {res.status}')


if __name__ == '__main__':
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100_000)

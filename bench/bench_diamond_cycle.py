"""The pick-and-place library path: N cycles closed loop, its real-time factor beside a baseline.

    . scripts/env.sh && python bench/bench_diamond_cycle.py [--cycles 10]

In one run: the planning (workspace map, rectangle, TOPP-RA and quintic timings), then
``run_cycles`` of the standard cycle with 0.1 kg known (time-optimal, then quintic), and as the
baseline the thesis T2 closed loop (3 s, 100 Hz, joint PD) done the same way tick by tick
(feedforward, PD, one ``step_fast``). Figures: wall time, ms per tick and the real-time factor
(goal for the cycles: RTF >= 5), with the load average beside each.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from diamond_ros.core import APPENDIX_B, JointPD, dynamics_terms, semi_ellipse, step_fast
from diamond_ros.core.pick_place import PickPlaceConfig, plan_cycles, run_cycles

P = APPENDIX_B


def load() -> str:
    return f'load {os.getloadavg()[0]:.2f}'


def baseline() -> tuple[float, int]:
    """The T2 closed loop tick by tick (wall [s], ticks)."""
    traj, pd = semi_ellipse('T2', 'right_to_left'), JointPD(5.0, 0.2, P)
    state = np.concatenate((traj.sample(0.0).q + np.array([0.003, -0.002]), np.zeros(2)))
    t0 = time.perf_counter()
    for k in range(300):
        ref = traj.sample(k * 0.01)
        tau = dynamics_terms(P, ref.q, ref.qd, ref.qdd).tau + pd(k * 0.01, state[:2], state[2:], ref)
        state = step_fast(P, state, tau, 0.01)
    return time.perf_counter() - t0, 300


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--cycles', type=int, default=10)
    args = parser.parse_args()
    print(f'bench_diamond_cycle: {os.cpu_count()} cores, {load()}')
    wall, ticks = baseline()
    print(f'  baseline T2 closed loop  {wall:6.2f} s  {wall / ticks * 1e3:6.2f} ms/tick  RTF {3.0 / wall:5.2f} '
          f'({load()})')
    for timing in ('time_optimal', 'quintic'):
        t0 = time.perf_counter()
        plan = plan_cycles(P, PickPlaceConfig(cycles=args.cycles, payload=0.1, timing=timing))
        planning = time.perf_counter() - t0
        t0 = time.perf_counter()
        run = run_cycles(P, plan)
        wall = time.perf_counter() - t0
        ticks = len(run.t) - 1
        print(f'  {timing:12s} {args.cycles} cycles  plan {planning:5.2f} s, run {wall:6.2f} s  '
              f'{wall / ticks * 1e3:6.2f} ms/tick  RTF {run.real_time_factor:5.2f}  ({run.cycles_per_minute:.1f} '
              f'cycles/min, placement max {max(run.placement_errors) * 1e3:.3f} mm; {load()})')
    wall, ticks = baseline()
    print(f'  baseline T2 closed loop  {wall:6.2f} s  {wall / ticks * 1e3:6.2f} ms/tick  RTF {3.0 / wall:5.2f} '
          f'({load()})')


if __name__ == '__main__':
    main()

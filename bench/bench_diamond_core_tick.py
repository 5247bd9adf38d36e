"""The diamond closed loop's core calls per tick, this checkout beside another one, in one run.

    . scripts/env.sh && python bench/bench_diamond_core_tick.py --baseline /path/to/other/checkout

What the closed-loop graph's nodes compute per tick from the core (T2 closed loop, joint PD, all
300 ticks, best of ``--repeat``): the IK node (``ik_position``, ``check_configuration``,
``ik_velocity``, ``ik_acceleration``), the dynamics node (``dynamics_terms`` + the PD law), the
plant node (its step and its measured state: ``ik_position``, ``ik_velocity``, ``forward_dynamics``).
The baseline's ``diamond_ros/core`` is imported as a second package (its own module objects;
the shared ``closed_chain_sim`` is this checkout's), so both run on the same machine at the same
load. The plant step is the plant node's: ``step_fast`` where the core has it, else ``step``.
"""

from __future__ import annotations

import argparse
import importlib
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout


def load() -> str:
    return f'load {os.getloadavg()[0]:.2f}'


def core_of(checkout: Path, name: str, tmp: Path) -> ModuleType:
    """``checkout/diamond_ros/core`` imported as the package ``name``."""
    shutil.copytree(checkout / 'diamond_ros' / 'core', tmp / name)
    sys.path.insert(0, str(tmp))
    return importlib.import_module(name)


def tick_work(core: ModuleType, repeat: int) -> tuple[float, float, float]:
    """Seconds per tick of the IK node's, the dynamics node's and the plant node's core calls."""
    P = core.APPENDIX_B
    traj = core.semi_ellipse('T2', 'right_to_left')
    pd = core.JointPD(5.0, 0.2, P)
    plant_step = getattr(core, 'step_fast', core.step)
    refs = [traj.sample(k * 0.01) for k in range(300)]
    state = np.concatenate((refs[0].q + np.array([0.003, -0.002]), np.zeros(2)))
    states, taus = [], []
    for ref in refs:
        tau = core.dynamics_terms(P, ref.q, ref.qd, ref.qdd).tau + pd(float(ref.t), state[:2], state[2:], ref)
        states.append(state)
        taus.append(tau)
        state = plant_step(P, state, tau, 0.01)

    def ik_node() -> None:
        for ref in refs:
            ik = core.ik_position(P, ref.q)
            core.check_configuration(P, ik)
            core.ik_acceleration(P, ik, core.ik_velocity(P, ik, ref.qd), ref.qdd)

    def dynamics_node() -> None:
        for ref, s in zip(refs, states, strict=True):
            core.dynamics_terms(P, ref.q, ref.qd, ref.qdd)
            pd(float(ref.t), s[:2], s[2:], ref)

    def plant_node() -> None:
        for s, tau in zip(states, taus, strict=True):
            new = plant_step(P, s, tau, 0.01)
            ik = core.ik_position(P, new[:2])
            core.ik_velocity(P, ik, new[2:])
            core.forward_dynamics(P, new[:2], new[2:], tau)

    out = []
    for fn in (ik_node, dynamics_node, plant_node):
        best = float('inf')
        for _ in range(repeat):
            t0 = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t0)
        out.append(best / len(refs))
    return out[0], out[1], out[2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--baseline', type=Path, required=True, help='another checkout (e.g. main)')
    parser.add_argument('--repeat', type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        this = importlib.import_module('diamond_ros.core')
        base = core_of(args.baseline.resolve(), 'baseline_diamond_core', Path(tmp))
        print(f'bench_diamond_core_tick: {os.cpu_count()} cores, {load()}; baseline {args.baseline}')
        rows = {}
        for round_ in range(2):  # interleaved: this, baseline, this, baseline
            for name, core in (('this checkout', this), ('baseline', base)):
                work = tick_work(core, args.repeat)
                rows.setdefault(name, []).append(work)
                print(f'  round {round_ + 1} {name:14s} IK {work[0] * 1e6:7.1f}  dynamics {work[1] * 1e6:7.1f}  '
                      f'plant {work[2] * 1e6:7.1f}  sum {sum(work) * 1e6:7.1f} us/tick ({load()})')
        best = {name: min(sum(w) for w in works) for name, works in rows.items()}
        print(f'  best sum: this {best["this checkout"] * 1e6:.1f} us/tick, baseline {best["baseline"] * 1e6:.1f} '
              f'us/tick, ratio {best["this checkout"] / best["baseline"]:.2f} ({load()})')


if __name__ == '__main__':
    main()

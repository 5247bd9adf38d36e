"""Time to build the whole octopod motion plan (prints figures).

    . scripts/env.sh && python bench/bench_octopod_plan.py [--repeat 5] [--rate 100]

Rows (best and median of ``--repeat``, after one warm-up): ``plan_walk`` for the thesis example
(3 m line on z = 0 in 40 s, Silva Rico 2009, ch. IV) and for curved cases (circle on a plane, line over
sinusoidal terrain, helix on a cylinder), each including the sympy differentiation and compilation
of the inputs. Target: thesis example at 100 Hz in ≤ 1 s. Also prints the batch leg IK
time of the kinematics core on the plan, for reference.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from octopod_ros.core.kinematics.frames import ModuleState
from octopod_ros.core.kinematics.ik import leg_ik
from octopod_ros.core.params import default_params
from octopod_ros.core.planning.curve import circle, helix, on_height_field
from octopod_ros.core.planning.plan import WalkConfig, plan_walk
from octopod_ros.core.planning.surface import cylinder, sinusoidal_terrain

TARGET_S = 1.0


def _cases(rate: float) -> dict[str, WalkConfig]:
    terrain = sinusoidal_terrain(0.02, 1.5)
    return {
        'thesis line 3 m / 40 s': WalkConfig(rate_hz=rate),
        'circle rho=1.5 on plane': WalkConfig(curve=circle(1.5), gamma_f=2.0, rate_hz=rate),
        'line over sin terrain': WalkConfig(surface=terrain, curve=on_height_field(terrain, 'gamma', '0'),
                                            rate_hz=rate),
        'helix on cylinder rho=2': WalkConfig(surface=cylinder(2.0), curve=helix(2.0, 6.0), gamma_f=1.5,
                                              rate_hz=rate),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=5)
    parser.add_argument('--rate', type=float, default=100.0)
    args = parser.parse_args()
    print(f'plan_walk, 40 s at {args.rate:g} Hz ({int(40 * args.rate) + 1} ticks), {args.repeat} runs')
    print(f'{"case":28s} {"best [s]":>9s} {"median [s]":>11s} {"IK [s]":>8s}')
    thesis_best = float('nan')
    P = default_params()
    for name, cfg in _cases(args.rate).items():
        plan_walk(cfg)  # warm-up (imports, numpy caches)
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            plan = plan_walk(cfg)
            times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        leg_ik(P, ModuleState(plan.x, plan.R), plan.feet_p, trajectory=True)
        t_ik = time.perf_counter() - t0
        best = min(times)
        if name.startswith('thesis'):
            thesis_best = best
        print(f'{name:28s} {best:9.3f} {statistics.median(times):11.3f} {t_ik:8.3f}')
    met = thesis_best <= TARGET_S
    print(f'target: thesis plan at 100 Hz <= {TARGET_S:g} s -> {thesis_best:.3f} s: '
          f'{"MET" if met else "NOT MET"}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

"""Cost of a height-field ground against the plane's: the plant step per 10 ms tick, side by side.

Run:  . scripts/env.sh && python bench/bench_terrain_plant.py [--seconds 10] [--start 15] [--rounds 3]

The thesis walk (3 m line on z = 0, 40 s) with the plan's feedforward (minimum norm) + joint PD,
stepped by three plants in turn, tick for tick with the same commands, on one pinned core:

* ``plane``: the plane geom (today's ground);
* ``height field``: the same plane sampled as a MuJoCo height field over the walk (a plane is
  interpolated exactly, so the robot moves the same; only the collider differs);
* ``rough``: the plane with ±1 cm bumps (λ = 0.3 m) — another motion, shown for scale.

The plants are stepped untimed to ``--start`` s, then ``--seconds`` s are timed in ``--rounds``
interleaved blocks (plane, height field, rough, plane, …) so that the machine's load falls on all
alike. Goal: height field ≤ 1.5 × plane (median). Prints the medians and their ratio; asserts nothing.
"""

from __future__ import annotations

import argparse
import itertools
import os
import sys
import time
from pathlib import Path

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from timing import pin_one_core

from octopod_ros.core import ACTUATED_INDEX, default_params, plan_walk, walk_dynamics, walk_joints
from octopod_ros.core.plant import (
    OctopodPlant,
    PlantCommand,
    Roughness,
    height_field_ground,
    plan_ground,
    walk_region,
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seconds', type=float, default=10.0, help='timed length of the walk [s]')
    ap.add_argument('--start', type=float, default=15.0, help='start of the timed window [s]')
    ap.add_argument('--rounds', type=int, default=3, help='interleaved blocks per plant')
    args = ap.parse_args()
    note = pin_one_core()
    p = default_params()
    plan = plan_walk()
    ik, rates = walk_joints(p, plan)
    tau = walk_dynamics(p, plan, static=False).tau.reshape(plan.n, 24)
    q = ik.theta[..., ACTUATED_INDEX].reshape(plan.n, 24)
    qd = rates.theta_dot[..., ACTUATED_INDEX].reshape(plan.n, 24)
    feet = plan.feet_p[plan.stance][::50]
    flat_field = height_field_ground(plan.config.surface, walk_region(plan), feet)
    rough = plan_ground(plan, roughness=Roughness(amplitude=0.01, wavelength=0.3))
    grounds = {'plane': None, 'height field': flat_field, 'rough': rough}
    plants = {name: OctopodPlant.from_plan(p, plan, ground=g) for name, g in grounds.items()}
    k0 = round(args.start * 100)
    k1 = min(plan.n, k0 + round(args.seconds * 100))
    for plant in plants.values():
        for k in range(k0):
            plant.step(PlantCommand(tau[k], q[k], qd[k]))
    times: dict[str, list[float]] = {name: [] for name in plants}
    bounds = np.linspace(k0, k1, args.rounds + 1).round().astype(int)
    for a, b in itertools.pairwise(bounds):
        for name, plant in plants.items():
            for k in range(a, b):
                t0 = time.perf_counter()
                plant.step(PlantCommand(tau[k], q[k], qd[k]))
                times[name].append(time.perf_counter() - t0)
    med = {name: float(np.median(t)) * 1e3 for name, t in times.items()}
    print(f'plant step per 10 ms tick, ticks {k0}..{k1 - 1} of the thesis walk, {args.rounds} interleaved rounds '
          f'({note}; load average {os.getloadavg()[0]:.2f})')
    print(f'  {flat_field.describe()}')
    print(f'  {rough.describe()}')
    for name, t in times.items():
        ms = np.asarray(t) * 1e3
        print(f'  {name:13s} median {med[name]:.3f} ms, mean {ms.mean():.3f} ms, p95 {np.percentile(ms, 95):.3f} ms')
    print(f'  height field / plane = {med["height field"] / med["plane"]:.2f}   [goal <= 1.5]; '
          f'rough / plane = {med["rough"] / med["plane"]:.2f}')


if __name__ == '__main__':
    main()

"""The octopod through the plant on curved and rough ground (library level, no ROS): figures of merit.

Run:  . scripts/env.sh && nice python bench/terrain_walks.py [--only sphere hill waves bumps] [--feedback none]

Each walk is planned on its smooth surface, its feedforward is the contact QP's torques (normals of
the plan's surface, μ = 1), and the plant (MuJoCo, default settings) stands on the ground of
``plan_ground`` (a sphere geom, a height field within 0.5 mm, or the flat ground with ±1 cm bumps
the plan does not know). The drives track the plan's IK with joint PD; with ``--feedback
swing_pose`` (the default) the swing legs are re-solved at the measured module poses (the best
controller available before the balance controller); ``--mu`` sets the friction of the ground and
of the contact QP alike (default 1). Walks:

* ``sphere``: the circle of latitude of ring radius 1 m on the sphere ρ = 4 m (polar angle 14.5°),
  2 m of CG arc in 20 s;
* ``hill``: 3 m along x over a Gaussian hill of 0.1 m (σ = 0.5 m) centred at x = 1.5 m, 40 s;
* ``waves``: 3 m along x on z = 0.05 sin(2x) cos(y), 40 s;
* ``bumps``: the thesis line (3 m, 40 s) on the plane with ±1 cm bumps (λ = 0.3 m, seed 0);
* controls on the plane z = 0 with the same controller: ``flat`` (the thesis line, for hill, waves
  and bumps) and ``circle`` (the sphere's circle, ring radius 1 m, 2 m of CG arc in 20 s).

Per walk: the ground's line (grid and bound), the CG error RMS / max, heading, roll/pitch relative
to the plan (whose module z axis is the surface normal), stance slip, feet in contact (least), the
touchdowns (tip height above the ground at the detected and at the planned touchdown; early, late,
missed) and the wall time. Asserts nothing.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from closed_chain_sim.core.errors import BranchJumpError
from octopod_ros.core import (
    ACTUATED_INDEX,
    ContactModel,
    ModuleState,
    Surface,
    WalkConfig,
    circle,
    default_params,
    on_height_field,
    plan_walk,
    walk_force_distribution,
    walk_joints,
)
from octopod_ros.core.plant import (
    OctopodPlant,
    PlantCommand,
    PlantRun,
    PlantSettings,
    Roughness,
    SimulationError,
    orientation_errors,
    plan_ground,
    plant_metrics,
    swing_pose_targets,
)
from octopod_ros.core.plant.touchdown import touchdowns

RHO, RING, H = 4.0, 1.0, 0.20


def walk_config(name: str) -> tuple[WalkConfig, Roughness | None]:
    """The walk of ``name`` and its unmodelled bumps."""
    if name == 'sphere':
        zc = math.sqrt(RHO**2 - RING**2) - RHO
        cg_ring = RING * (RHO + H) / RHO  # the CG path runs h above the curve along the normal
        return WalkConfig(surface=f'sqrt(x**2 + y**2 + (z + {RHO})**2) - {RHO}',
                          curve=circle(RING, center=(0.0, 0.0, zc)), gamma_f=2.0 / cg_ring, duration=20.0), None
    if name == 'hill':
        s = Surface('z - 0.1*exp(-((x - 1.5)**2 + y**2)/(2*0.5**2))')
        return WalkConfig(surface=s, curve=on_height_field(s, 'gamma', '0'), gamma_f=3.0, duration=40.0), None
    if name == 'waves':
        s = Surface('z - 0.05*sin(2*x)*cos(y)')
        return WalkConfig(surface=s, curve=on_height_field(s, 'gamma', '0'), gamma_f=3.0, duration=40.0), None
    if name == 'bumps':
        return WalkConfig(), Roughness(amplitude=0.01, wavelength=0.3, seed=0)
    if name == 'flat':
        return WalkConfig(), None
    if name == 'circle':
        return WalkConfig(curve=circle(RING), gamma_f=2.0 / RING, duration=20.0), None
    msg = f'unknown walk {name!r}'
    raise SystemExit(msg)


def run_walk(name: str, feedback: str, mu: float) -> None:
    t_start = time.perf_counter()
    p = default_params()
    cfg, rough = walk_config(name)
    plan = plan_walk(cfg)
    ik, rates = walk_joints(p, plan)
    wc = walk_force_distribution(p, plan, distribution='contact_qp', model=ContactModel(mu=mu))
    tau = wc.dynamics.tau.reshape(plan.n, 24)
    ground = plan_ground(plan, roughness=rough)
    print(f'[{name}] {ground.describe()}', flush=True)
    print(f'[{name}] mu = {mu:g} (ground and contact QP); contact QP infeasible on '
          f'{np.count_nonzero(~wc.feasible)} of {plan.n} ticks; '
          f'planning + dynamics {time.perf_counter() - t_start:.1f} s', flush=True)
    plant = OctopodPlant.from_plan(p, plan, PlantSettings(friction=mu), ground=ground)
    n = plan.n
    rec = {k: [] for k in ('x', 'R', 'in_contact', 'force', 'slip', 'feet', 'effort')}
    previous, fallbacks, jumps = None, 0, 0
    t_loop = time.perf_counter()
    try:
        for k in range(n):
            theta = ik.theta[k]
            if feedback == 'swing_pose':
                pose = plant.module_pose()
                try:
                    out = swing_pose_targets(p, ModuleState(x_c=pose.x, R=pose.R), plan.feet_p[k], plan.stance[k],
                                             theta, previous=previous)
                    theta, fallbacks = out.theta, fallbacks + int(out.fallback.any())
                except BranchJumpError:
                    jumps += 1
            previous = theta
            s = plant.step(PlantCommand(tau[k], theta[:, ACTUATED_INDEX].ravel(),
                                        rates.theta_dot[k][:, ACTUATED_INDEX].ravel()))
            for key, values in rec.items():
                values.append(getattr(s, 'contact_force' if key == 'force' else key))
    except SimulationError as err:
        print(f'[{name}] plant diverged at tick {len(rec["x"])}: {err}', flush=True)
    m = len(rec['x'])
    arr = {k: np.array(v) for k, v in rec.items()}
    run = PlantRun(name=name, t=plan.t[:m], x_plan=plan.x[:m], R_plan=plan.R[:m], x_meas=arr['x'], R_meas=arr['R'],
                   stance=plan.stance[:m], in_contact=arr['in_contact'], force=arr['force'], slip=arr['slip'],
                   F07=wc.dynamics.F07[:m], tau_cmd=tau[:m], effort=arr['effort'])
    met = plant_metrics(run)
    tilt = np.abs(orientation_errors(run.R_plan, run.R_meas)[..., :2]).max()
    down = arr['in_contact'].sum(axis=-1)
    fell = tilt > math.radians(10.0) or down.min() < 5
    td = touchdowns(run.stance, run.in_contact, arr['feet'], ground.height)
    tds = td.summary(0.01)
    surface_height = plan.config.surface.value(arr['feet']) / np.linalg.norm(
        plan.config.surface.gradient(arr['feet']), axis=-1)
    td_surface = touchdowns(run.stance, run.in_contact, arr['feet'], lambda _p: surface_height)
    print(f'[{name}] {m} of {n} ticks, feedback {feedback} (fallback ticks {fallbacks}, branch jumps {jumps}); '
          f'CG error RMS {met["rms_error"] * 1e3:.2f} mm, max {met["max_error"] * 1e3:.2f} mm, final '
          f'{met["final_error"] * 1e3:.2f} mm; heading max {math.degrees(met["max_heading_error"]):.2f} deg; '
          f'roll/pitch max {math.degrees(tilt):.2f} deg; stance slip max {met["max_stance_slip"] * 1e3:.2f} mm; '
          f'feet in contact >= {down.min()} (< 5 on {np.count_nonzero(down < 5)} ticks); '
          f'{"FELL" if fell else "no fall"}', flush=True)
    print(f'[{name}] touchdowns {tds["touchdowns"]:.0f}: missed {tds["missed"]:.0f}, early {tds["early"]:.0f}, '
          f'late {tds["late"]:.0f} (largest offset {tds["max_offset"] * 1e3:.0f} ms); tip height above the ground at '
          f'detection max {tds["max_height_at_detected"] * 1e3:.3f} mm, at the planned touchdown max '
          f'{tds["max_height_at_planned"] * 1e3:.2f} mm; above the plan\'s surface F at detection max '
          f'{td_surface.summary(0.01)["max_height_at_detected"] * 1e3:.3f} mm', flush=True)
    print(f'[{name}] plant loop {time.perf_counter() - t_loop:.1f} s, total {time.perf_counter() - t_start:.1f} s '
          f'(load average {os.getloadavg()[0]:.1f})', flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--only', nargs='+', default=['sphere', 'hill', 'waves', 'bumps'])
    ap.add_argument('--feedback', choices=('swing_pose', 'none'), default='swing_pose')
    ap.add_argument('--mu', type=float, default=1.0, help='friction of the ground and of the contact QP')
    args = ap.parse_args()
    for name in args.only:
        run_walk(name, args.feedback, args.mu)


if __name__ == '__main__':
    main()

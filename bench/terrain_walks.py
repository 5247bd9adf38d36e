"""The octopod through the plant on curved and rough ground (library level, no ROS): figures of merit.

Run:  . scripts/env.sh && nice python bench/terrain_walks.py [--only sphere hill waves bumps]
      [--controller balance|swing_pose] [--style balanced|thesis] [--seconds S]

Each walk is planned on its smooth surface and the plant (MuJoCo, default settings) stands on the
ground of ``plan_ground`` (a sphere geom, a height field within 0.5 mm, or the flat ground with
±1 cm bumps the plan does not know). ``--mu`` sets the friction of the ground and of the
controller alike (default 1). Controllers:

* ``balance`` (default; the balanced gait style by default): the whole-body balance controller
  (``octopod_ros.core.control``) with the touchdown rules (stance from the plant's contact report,
  late feet descending to a bound), through the library closed loop ``run_closed_loop``, drives
  Kp 30, Kd 1;
* ``swing_pose`` (the thesis style by default): the contact QP's torques of the plan (normals of
  the plan's surface) + joint PD on the plan's IK, the swing legs re-solved at the measured module
  poses — the best controller before the balance controller (phase 1's table in docs/terrain.md);
  ``--feedback none`` drops the re-solving.

Walks:

* ``sphere``: the circle of latitude of ring radius 1 m on the sphere ρ = 4 m (polar angle 14.5°),
  2 m of CG arc in 20 s;
* ``hill``: 3 m along x over a Gaussian hill of 0.1 m (σ = 0.5 m) centred at x = 1.5 m, 40 s;
* ``waves``: 3 m along x on z = 0.05 sin(2x) cos(y), 40 s;
* ``bumps``: the thesis line (3 m, 40 s) on the plane with ±1 cm bumps (λ = 0.3 m, seed 0);
* controls on the plane z = 0 with the same controller: ``flat`` (the thesis line, for hill, waves
  and bumps) and ``circle`` (the sphere's circle, ring radius 1 m, 2 m of CG arc in 20 s).

Per walk: the ground's line (grid and bound), the CG error RMS / max, heading, roll/pitch relative
to the plan (whose module z axis is the surface normal), stance slip, feet in contact (least), the
touchdowns (tip height above F at detection: the goals' touchdown error; early, late, missed
against the plan's clock), each beside its goal (docs/terrain.md), and the wall time.
Asserts nothing.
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
    default_params,
    plan_walk,
    walk_force_distribution,
    walk_joints,
)
from octopod_ros.core.plant import (
    OctopodPlant,
    PlantCommand,
    PlantRun,
    PlantSettings,
    SimulationError,
    plan_ground,
    plant_metrics,
    swing_pose_targets,
)
from octopod_ros.core.plant.touchdown import terrain_figures
from octopod_ros.terrain_demo import goal_verdicts, report, run_terrain_walk, surface_height, terrain_walk

MM, DEG = 1e3, math.degrees(1.0)


def swing_pose_loop(plan, ground, mu: float, feedback: str, ticks: int):
    """Phase 1's controller: the plan's contact-QP torques + joint PD, swing legs re-solved at the
    measured module poses; returns (PlantRun, feet (N, 8, 3), a note)."""
    p = default_params()
    ik, rates = walk_joints(p, plan)
    wc = walk_force_distribution(p, plan, distribution='contact_qp', model=ContactModel(mu=mu))
    tau = wc.dynamics.tau.reshape(plan.n, 24)
    plant = OctopodPlant.from_plan(p, plan, PlantSettings(friction=mu), ground=ground)
    rec: dict[str, list[np.ndarray]] = {k: [] for k in ('x', 'R', 'in_contact', 'force', 'slip', 'feet', 'effort')}
    previous, fallbacks, jumps, note = None, 0, 0, ''
    try:
        for k in range(ticks):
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
        note = f'plant diverged at tick {len(rec["x"])}: {err}; '
    m = len(rec['x'])
    arr = {k: np.array(v) for k, v in rec.items()}
    run = PlantRun(name='run', t=plan.t[:m], x_plan=plan.x[:m], R_plan=plan.R[:m], x_meas=arr['x'], R_meas=arr['R'],
                   stance=plan.stance[:m], in_contact=arr['in_contact'], force=arr['force'], slip=arr['slip'],
                   F07=wc.dynamics.F07[:m], tau_cmd=tau[:m], effort=arr['effort'])
    note += (f'contact QP infeasible on {np.count_nonzero(~wc.feasible)} ticks; swing_pose fallback ticks '
             f'{fallbacks}, branch jumps {jumps}')
    return run, arr['feet'], plant_metrics(run), note


def run_walk(name: str, controller: str, style: str, feedback: str, mu: float, seconds: float | None) -> None:
    if controller == 'balance':
        cfg_ticks = None if seconds is None else round(seconds * 100) + 1
        tr = run_terrain_walk(name, style=style, mu=mu, ticks=cfg_ticks)
        print(report(tr), f'(load average {os.getloadavg()[0]:.1f})', flush=True)
        return
    t_start = time.perf_counter()
    cfg, rough = terrain_walk(name, style)
    plan = plan_walk(cfg)
    ground = plan_ground(plan, roughness=rough)
    ticks = plan.n if seconds is None else min(plan.n, round(seconds * 100) + 1)
    print(f'[{name}] {ground.describe()}', flush=True)
    run, feet, met, note = swing_pose_loop(plan, ground, mu, feedback, ticks)
    fig = terrain_figures(run, feet, surface_height(plan), ground.height)
    met = {**met, **fig, 'all_detected': float(fig['missed'] == 0)}
    print(f'[{name}] swing_pose controller ({feedback}), {style} style, mu = {mu:g}: {run.t.shape[0]} of {plan.n} '
          f'ticks; {note}', flush=True)
    print(f'[{name}] CG error RMS {met["rms_error"] * MM:.2f} mm, max {met["max_error"] * MM:.2f} mm; heading max '
          f'{met["max_heading_error"] * DEG:.2f} deg; roll/pitch (local surface) max {met["max_local_tilt"] * DEG:.2f} '
          f'deg; stance slip max {met["max_stance_slip"] * MM:.2f} mm; feet down >= {met["min_feet"]:.0f}; '
          f'{"no fall" if met["no_fall"] else "FELL"}; touchdowns {met["touchdowns"]:.0f}: missed '
          f'{met["missed"]:.0f}, early {met["early"]:.0f}, late {met["late"]:.0f}; touchdown error max '
          f'{met["touchdown_error"] * MM:.3f} mm', flush=True)
    print(f'[{name}] goals: ' + ', '.join(f'{k} {v:.3g} <= {b:g} {"ok" if ok else "MISSED"}'
                                          for k, v, b, ok in goal_verdicts(name, met)), flush=True)
    print(f'[{name}] total {time.perf_counter() - t_start:.1f} s (load average {os.getloadavg()[0]:.1f})', flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--only', nargs='+', default=['sphere', 'hill', 'waves', 'bumps'])
    ap.add_argument('--controller', choices=('balance', 'swing_pose'), default='balance')
    ap.add_argument('--style', choices=('balanced', 'thesis'), default=None,
                    help='gait style (default: balanced for the balance controller, thesis for swing_pose)')
    ap.add_argument('--feedback', choices=('swing_pose', 'none'), default='swing_pose',
                    help='swing_pose controller only')
    ap.add_argument('--mu', type=float, default=1.0, help='friction of the ground and of the controller')
    ap.add_argument('--seconds', type=float, default=None, help='simulate only the first S seconds')
    args = ap.parse_args()
    style = args.style or ('balanced' if args.controller == 'balance' else 'thesis')
    for name in args.only:
        run_walk(name, args.controller, style, args.feedback, args.mu, args.seconds)


if __name__ == '__main__':
    main()

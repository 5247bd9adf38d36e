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
against the plan's clock), each beside its goal of issue 21 (docs/terrain.md), and the wall time.
Asserts nothing.
"""

from __future__ import annotations

import argparse
import dataclasses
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
    build_model,
    circle,
    default_params,
    on_height_field,
    plan_walk,
    walk_force_distribution,
    walk_joints,
)
from octopod_ros.core.control import BalanceController
from octopod_ros.core.control.loop import balance_metrics, run_closed_loop
from octopod_ros.core.planning.styles import gait_style
from octopod_ros.core.plant import (
    DriveGains,
    OctopodPlant,
    PlantCommand,
    PlantRun,
    PlantSettings,
    Roughness,
    SimulationError,
    plan_ground,
    plant_metrics,
    swing_pose_targets,
)
from octopod_ros.core.plant.touchdown import terrain_figures

RHO, RING, H = 4.0, 1.0, 0.20
MM, DEG = 1e3, math.degrees(1.0)
# issue 21's goals per walk: metric -> (bound, unit factor); no_fall / every touchdown detected as 1/0
GOALS: dict[str, dict[str, float]] = {
    'sphere': {'rms_error': 5, 'max_error': 12, 'max_stance_slip': 2, 'touchdown_error': 1, 'max_heading_error': 1},
    'hill': {'rms_error': 5, 'max_error': 12, 'max_stance_slip': 2, 'touchdown_error': 1, 'no_fall': 1},
    'waves': {'rms_error': 8, 'max_error': 20, 'max_stance_slip': 3, 'touchdown_error': 1, 'no_fall': 1},
    'bumps': {'rms_error': 10, 'max_error': 25, 'max_stance_slip': 3, 'no_fall': 1, 'all_detected': 1},
}
UNITS = {'rms_error': MM, 'max_error': MM, 'max_stance_slip': MM, 'touchdown_error': MM, 'max_heading_error': DEG,
         'no_fall': 1.0, 'all_detected': 1.0}


def walk_config(name: str, style: str) -> tuple[WalkConfig, Roughness | None]:
    """The walk of ``name`` in gait ``style`` and its unmodelled bumps."""
    st = gait_style(style)
    kw = {'gait': st.gait, 'timing': st.timing}
    if name == 'sphere' and style == 'balanced':
        # the plumb-point centring moves the pattern h (n − ẑ/n_z) ≈ 5 cm sideways on the 14.5° lateral
        # tilt of this circle: leg 4 out of reach (docs/decisions/terrain-curved-walks.md)
        kw['gait'] = dataclasses.replace(st.gait, center='module')
    if name == 'sphere':
        zc = math.sqrt(RHO**2 - RING**2) - RHO
        cg_ring = RING * (RHO + H) / RHO  # the CG path runs h above the curve along the normal
        return WalkConfig(surface=f'sqrt(x**2 + y**2 + (z + {RHO})**2) - {RHO}',
                          curve=circle(RING, center=(0.0, 0.0, zc)), gamma_f=2.0 / cg_ring, duration=20.0, **kw), None
    if name == 'hill':
        s = Surface('z - 0.1*exp(-((x - 1.5)**2 + y**2)/(2*0.5**2))')
        return WalkConfig(surface=s, curve=on_height_field(s, 'gamma', '0'), gamma_f=3.0, duration=40.0, **kw), None
    if name == 'waves':
        s = Surface('z - 0.05*sin(2*x)*cos(y)')
        return WalkConfig(surface=s, curve=on_height_field(s, 'gamma', '0'), gamma_f=3.0, duration=40.0, **kw), None
    if name == 'bumps':
        return WalkConfig(**kw), Roughness(amplitude=0.01, wavelength=0.3, seed=0)
    if name == 'flat':
        return WalkConfig(**kw), None
    if name == 'circle':
        return WalkConfig(curve=circle(RING), gamma_f=2.0 / RING, duration=20.0, **kw), None
    msg = f'unknown walk {name!r}'
    raise SystemExit(msg)


def swing_pose_loop(plan, ground, mu: float, feedback: str, ticks: int):
    """Phase 1's controller: the plan's contact-QP torques + joint PD, swing legs re-solved at the
    measured module poses; returns (PlantRun, feet (N, 8, 3), a note)."""
    p = default_params()
    ik, rates = walk_joints(p, plan)
    wc = walk_force_distribution(p, plan, distribution='contact_qp', model=ContactModel(mu=mu))
    tau = wc.dynamics.tau.reshape(plan.n, 24)
    plant = OctopodPlant.from_plan(p, plan, PlantSettings(friction=mu), ground=ground)
    rec = {k: [] for k in ('x', 'R', 'in_contact', 'force', 'slip', 'feet', 'effort')}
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


def balance_loop(plan, ground, mu: float, ticks: int):
    """The balance controller with the touchdown rules through the library closed loop."""
    model = build_model(default_params())
    res = run_closed_loop(model, plan, balance=BalanceController(model), settings=PlantSettings(friction=mu),
                          gains=DriveGains(kp=30.0, kd=1.0), ground=ground, ticks=ticks)
    met = balance_metrics(res)
    note = (f'QP relaxed {met["relaxed_ticks"]:.0f}, infeasible {met["infeasible_ticks"]:.0f} ticks; '
            f'rules: early foot-ticks {np.count_nonzero(res.early)}, late {np.count_nonzero(res.late)}, '
            f'at the descent bound {np.count_nonzero(res.bottomed)}; controller median '
            f'{met["controller_median"] * 1e3:.2f} ms' + (f'; STOPPED: {res.failure}' if res.failure else ''))
    return res.run, res.feet, met, note


def run_walk(name: str, controller: str, style: str, feedback: str, mu: float, seconds: float | None) -> None:
    t_start = time.perf_counter()
    cfg, rough = walk_config(name, style)
    plan = plan_walk(cfg)
    ground = plan_ground(plan, roughness=rough)
    ticks = plan.n if seconds is None else min(plan.n, round(seconds * 100) + 1)
    print(f'[{name}] {ground.describe()}', flush=True)
    t_loop = time.perf_counter()
    if controller == 'balance':
        run, feet, met, note = balance_loop(plan, ground, mu, ticks)
    else:
        run, feet, met, note = swing_pose_loop(plan, ground, mu, feedback, ticks)
    surface = plan.config.surface

    def height_f(pts: np.ndarray) -> np.ndarray:
        return surface.value(pts) / np.linalg.norm(surface.gradient(pts), axis=-1)

    fig = terrain_figures(run, feet, height_f, ground.height)
    met = {**met, **fig, 'all_detected': float(fig['missed'] == 0)}
    print(f'[{name}] {controller} controller, {style} style, mu = {mu:g}: {run.t.shape[0]} of {plan.n} ticks; {note}',
          flush=True)
    print(f'[{name}] CG error RMS {met["rms_error"] * MM:.2f} mm, max {met["max_error"] * MM:.2f} mm, final '
          f'{met["final_error"] * MM:.2f} mm; heading max {met["max_heading_error"] * DEG:.2f} deg; '
          f'roll/pitch (local surface) max {met["max_local_tilt"] * DEG:.2f} deg; stance slip max '
          f'{met["max_stance_slip"] * MM:.2f} mm; feet in contact >= {met["min_feet"]:.0f}; '
          f'{"no fall" if met["no_fall"] else "FELL"}', flush=True)
    print(f'[{name}] touchdowns {met["touchdowns"]:.0f}: missed {met["missed"]:.0f}, early {met["early"]:.0f}, late '
          f'{met["late"]:.0f} (largest offset {met["max_offset"] * 1e3:.0f} ms); touchdown error (tip above F at '
          f'detection) max {met["touchdown_error"] * MM:.3f} mm', flush=True)
    goals = GOALS.get(name, {})
    flags = ('no_fall', 'all_detected')
    verdict = ', '.join(
        f'{k} {met[k] * UNITS[k]:.3g} {"==" if k in flags else "<="} {b:g} '
        f'{"ok" if (met[k] == b if k in flags else met[k] * UNITS[k] <= b) else "MISSED"}' for k, b in goals.items())
    if verdict:
        print(f'[{name}] goals: {verdict}', flush=True)
    print(f'[{name}] plant loop {time.perf_counter() - t_loop:.1f} s, total {time.perf_counter() - t_start:.1f} s '
          f'(load average {os.getloadavg()[0]:.1f})', flush=True)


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

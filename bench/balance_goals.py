"""The balance goals, measured through the library closed loop (plan → controller → MuJoCo plant).

Run:  . scripts/env.sh && nice python bench/balance_goals.py [--runs mu1 push ...] [--seconds 40]

Each run is the thesis path (3 m in 40 s at 100 Hz; the slopes 3 m along x up z = 0.1 x and
z = 0.3 x), the balanced gait style and the default balance controller (drives Kp 30, Kd 1), except
the baseline: the thesis gait with its minimum-norm feedforward and joint PD (Kp 200, Kd 5, the
plant graph's ``closed_loop``). Per run: the plan's required μ (largest over the ticks, pyramid),
the figures of merit against the goals of docs/octopod-balance.md, the QP's relaxed/infeasible and
friction-active ticks, the controller's median step and the run's real-time factor (with the load:
the machine is shared). About 1–2 min per 40 s run on this machine.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')


sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from octopod_ros.core import WalkConfig, build_model, default_params, plan_walk
from octopod_ros.core.control import BalanceController
from octopod_ros.core.control.loop import balance_metrics, run_closed_loop
from octopod_ros.core.dynamics.walk_contact import walk_required_mu
from octopod_ros.core.planning.styles import gait_style
from octopod_ros.core.plant import DriveGains, Payload, PlantSettings, Push

MM, DEG = 1e3, math.degrees(1.0)
# run: (surface slope, plant friction, style, controller, settings extras, goals {metric: bound})
RUNS: dict[str, dict[str, Any]] = {
    'mu1': {'goals': {'rms_error': 2, 'max_error': 5, 'final_error': 3, 'max_heading_error': 0.5,
                      'max_roll_pitch_error': 1, 'max_stance_slip': 1, 'plan_mu': 0.6}},
    'mu0.6': {'friction': 0.6, 'goals': {'rms_error': 3, 'max_error': 8, 'final_error': 5, 'max_heading_error': 0.5,
                                         'max_roll_pitch_error': 1, 'max_stance_slip': 2}},
    'slope0.1': {'slope': 0.1, 'goals': {'rms_error': 3, 'max_error': 8, 'final_error': 5, 'max_heading_error': 1,
                                         'max_stance_slip': 2, 'no_fall': 1}},
    'slope0.3': {'slope': 0.3, 'goals': {'rms_error': 10, 'max_error': 25, 'final_error': 15, 'max_heading_error': 2,
                                         'max_stance_slip': 5, 'no_fall': 1}},
    'push': {'push': Push(module=1, force=(0.0, 50.0, 0.0), start=10.0, duration=0.1),
             'goals': {'final_error': 5, 'max_roll_pitch_error': 5, 'recovery_time': 3}},
    'payload': {'payload': Payload(mass=5.0), 'goals': {'rms_error': 5, 'max_error': 12, 'final_error': 8,
                                                         'max_heading_error': 1, 'max_roll_pitch_error': 2,
                                                         'max_stance_slip': 2}},
    'baseline': {'style': 'thesis', 'controller': 'baseline', 'goals': {}},
}
UNITS = {'rms_error': MM, 'max_error': MM, 'final_error': MM, 'max_heading_error': DEG, 'max_roll_pitch_error': DEG,
         'max_stance_slip': MM, 'recovery_time': 1.0, 'plan_mu': 1.0, 'no_fall': 1.0}


def _walk(spec: dict[str, Any]) -> WalkConfig:
    style = gait_style(spec.get('style', 'balanced'))
    slope = spec.get('slope')
    extra: dict[str, Any] = {} if slope is None else {'surface': f'z - {slope}*x',
                                                      'curve': ('gamma', '0', f'{slope}*gamma')}
    return WalkConfig(gait=style.gait, timing=style.timing, **extra)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--runs', nargs='*', default=list(RUNS), choices=list(RUNS))
    ap.add_argument('--seconds', type=float, default=40.0, help='simulated time per run [s]')
    args = ap.parse_args()
    model = build_model(default_params())
    for name in args.runs:
        spec = RUNS[name]
        plan = plan_walk(_walk(spec))
        normal = plan.config.surface.normal(plan.feet_p[0, :1])[0]
        friction = walk_required_mu(model.params, plan)
        baseline = spec.get('controller') == 'baseline'
        settings = PlantSettings(friction=spec.get('friction', 1.0), payload=spec.get('payload'),
                                 pushes=(spec['push'],) if 'push' in spec else ())
        gains = DriveGains(kp=200.0, kd=5.0) if baseline else DriveGains(kp=30.0, kd=1.0)
        ticks = min(plan.n, round(args.seconds * 100) + 1)
        t0 = time.perf_counter()
        result = run_closed_loop(model, plan, controller='baseline' if baseline else 'balance',
                                 balance=BalanceController(model), settings=settings, gains=gains, ticks=ticks,
                                 name=name)
        wall = time.perf_counter() - t0
        met = balance_metrics(result, normal=normal, push_start=spec['push'].start if 'push' in spec else None)
        met['plan_mu'] = float(friction.mu.max())
        load = f'{os.getloadavg()[0]:.1f}' if hasattr(os, 'getloadavg') else '?'
        print(f'== {name}: {friction.summary(0.6)}')
        cells = []
        for key in ('rms_error', 'max_error', 'final_error', 'max_heading_error', 'max_roll_pitch_error',
                    'max_stance_slip', 'recovery_time', 'no_fall', 'plan_mu'):
            if key not in met:
                continue
            value = met[key] * UNITS[key]
            bound = spec['goals'].get(key)
            mark = '' if bound is None else (' ok' if (value >= bound if key == 'no_fall' else value <= bound)
                                             else ' MISSED')
            cells.append(f'{key} {value:.3g}{"" if bound is None else f" (goal {bound:g})"}{mark}')
        print('   ' + '; '.join(cells))
        print(f"   min feet {met['min_feet']:.0f}, max tilt {met['max_tilt'] * DEG:.2f} deg, lost-contact episodes "
              f"{met['lost_contact_count']:.0f}; QP relaxed {met['relaxed_ticks']:.0f}, infeasible "
              f"{met['infeasible_ticks']:.0f}, friction-active ticks {met['active_friction_ticks']:.0f}; controller "
              f"median {met['controller_median'] * 1e3:.1f} ms; RTF {met['duration'] / wall:.2f} (load {load})"
              + (f'; FAILED {result.failure}' if result.failure else ''))
        sys.stdout.flush()


if __name__ == '__main__':
    main()

"""Timing of the whole-body balance controller per 10 ms tick, beside the plant step and today's contact QP.

Run:  . scripts/env.sh && python bench/bench_balance_controller.py [--seconds 5] [--start 15]

One run, one core (pinned to the idlest, one BLAS thread), on the balanced walk (the thesis path,
3 m in 40 s, 100 Hz), closed loop through the MuJoCo plant (default settings, drives Kp 30, Kd 1):

* controller: ``BalanceController.step`` (measured configuration, task PD, the Newton–Euler
  system at the measured state, the balance QP, the swing legs' targets), the median over the
  timed ticks, and the share of ticks that needed the relaxation;
* plant: ``OctopodPlant.step`` under the controller's commands (10 MuJoCo steps + readout) and
  ``OctopodPlant.measure`` (the state read before the command);
* today's contact QP per tick as the dynamics node runs it: the plan's body kinematics → the
  Newton–Euler blocks → ``solve_contact_qp`` (cold), on the same ticks.

Goal (docs/octopod-balance.md): the controller ≤ 2 ms per tick, judged on the median, printed beside
the two baselines of the same run (the machine is shared: compare ratios, quote the load). Prints,
asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from timing import pin_one_core, stats_line

from octopod_ros.core import BodyKinematics, WalkConfig, assemble_blocks, build_model, default_params, plan_walk
from octopod_ros.core.control import BalanceController, reference_at
from octopod_ros.core.dynamics.contact_qp import solve_contact_qp
from octopod_ros.core.dynamics.walk_contact import plan_normals
from octopod_ros.core.dynamics.walk_dynamics import walk_joints, walk_kinematics
from octopod_ros.core.planning.styles import gait_style
from octopod_ros.core.plant import DriveGains, OctopodPlant, PlantCommand


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seconds', type=float, default=5.0, help='timed length of the walk [s]')
    ap.add_argument('--start', type=float, default=15.0, help='start of the timed window [s]')
    args = ap.parse_args()
    note = pin_one_core()
    model = build_model(default_params())
    style = gait_style('balanced')
    plan = plan_walk(WalkConfig(gait=style.gait, timing=style.timing))
    ik, rates = walk_joints(model, plan)
    normals = plan_normals(plan)
    ctl = BalanceController(model)
    plant = OctopodPlant.from_plan(model.params, plan, gains=DriveGains(kp=30.0, kd=1.0))
    k0 = round(args.start * 100)
    k1 = min(plan.n, k0 + round(args.seconds * 100))
    t_ctl, t_plant, t_measure, relaxed = [], [], [], 0
    for k in range(k1):
        t0 = time.perf_counter()
        meas = plant.measure()
        t1 = time.perf_counter()
        out = ctl.step(reference_at(plan, ik, rates, normals, k), meas)
        t2 = time.perf_counter()
        plant.step(PlantCommand(out.tau_ff, out.q_ref, out.qd_ref))
        t3 = time.perf_counter()
        if k >= k0:
            t_measure.append(t1 - t0)
            t_ctl.append(t2 - t1)
            t_plant.append(t3 - t2)
            relaxed += out.status != 'ok'
    kin = walk_kinematics(model, plan)
    model_qp = ctl.contact
    t_qp = []
    for k in range(k0, k1):
        t0 = time.perf_counter()
        blocks = assemble_blocks(model, BodyKinematics(*(np.asarray(f)[k] for f in kin)), plan.stance[k])
        solve_contact_qp(blocks, normals[k], model_qp, warm=False, first_index=None)
        t_qp.append(time.perf_counter() - t0)
    print(f'balance controller per 10 ms tick, ticks {k0}..{k1 - 1} of the balanced walk ({note})')
    print(f'  controller step (BalanceController.step):     {stats_line(t_ctl)}   [goal <= 2 ms]; '
          f'{relaxed} of {k1 - k0} ticks relaxed')
    print(f'  plant step (10 x mj_step at 1 kHz + readout):  {stats_line(t_plant)}')
    print(f'  plant measure (state before the command):     {stats_line(t_measure)}')
    print(f'  contact QP per tick (NE blocks + solve):      {stats_line(t_qp)}')


if __name__ == '__main__':
    main()

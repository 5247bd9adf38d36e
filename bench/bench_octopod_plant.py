"""Timing of the octopod plant (MuJoCo) per 10 ms tick, beside the IK and dynamics per tick.

Run:  . scripts/env.sh && python bench/bench_octopod_plant.py [--seconds 10] [--start 15]

One run, one core (pinned to the idlest, one BLAS thread), on the thesis walk (3 m, 40 s, 100 Hz):

* plant: ``OctopodPlant.step`` per tick (10 MuJoCo steps at 1 kHz with the drives' PD, plus the
  readout: 72 joint angles, module poses, contact forces, slip), closed loop (feedforward + PD,
  default settings), over ``--seconds`` of the walk from ``--start`` s (the fastest part is around
  t = 20 s); the ticks before ``--start`` are simulated untimed. Also the MuJoCo steps alone
  (``mj_step`` × 10 from the same states) to show what the readout costs, and the plant without
  MuJoCo's no-slip post-solver (``noslip_iterations = 0``) beside the default.
* controller per tick (the ``swing_pose`` feedback): ``swing_pose_targets`` at the measured pose.
* IK per tick as the IK node calls it: ``leg_ik`` (one sample, ``previous=``) + rates/accelerations.
* dynamics per tick as the dynamics node calls it: body kinematics + Newton–Euler blocks +
  minimum-norm solve, one sample.

Goal (docs/decisions/octopod-plant-engine-settings.md): the plant ≤ 2 ms per 10 ms tick, judged on the median. Prints,
asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from timing import pin_one_core, stats_line

from octopod_ros.core import (
    ACTUATED_INDEX,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    assemble_blocks,
    body_kinematics,
    default_params,
    leg_ik,
    leg_rates_accelerations,
    plan_walk,
    solve_min_norm,
    walk_dynamics,
    walk_joints,
)
from octopod_ros.core.plant import OctopodPlant, PlantCommand, PlantSettings, swing_pose_targets

State = tuple[np.ndarray, np.ndarray]  # MuJoCo (qpos, qvel)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seconds', type=float, default=10.0, help='timed length of the walk [s]')
    ap.add_argument('--start', type=float, default=15.0, help='start of the timed window [s]')
    args = ap.parse_args()
    note = pin_one_core()
    p = default_params()
    plan = plan_walk()
    ik, rates = walk_joints(p, plan)
    tau = walk_dynamics(p, plan, static=False).tau.reshape(plan.n, 24)
    q = ik.theta[..., ACTUATED_INDEX].reshape(plan.n, 24)
    qd = rates.theta_dot[..., ACTUATED_INDEX].reshape(plan.n, 24)
    k0 = round(args.start * 100)
    k1 = min(plan.n, k0 + round(args.seconds * 100))

    def timed_plant(settings: PlantSettings | None) -> tuple[OctopodPlant, list[float], list[State]]:
        plant = OctopodPlant.from_plan(p, plan, settings)
        for k in range(k0):
            plant.step(PlantCommand(tau[k], q[k], qd[k]))
        times, states = [], []
        for k in range(k0, k1):
            states.append(plant.state())
            t0 = time.perf_counter()
            plant.step(PlantCommand(tau[k], q[k], qd[k]))
            times.append(time.perf_counter() - t0)
        return plant, times, states

    plant, t_plant, states = timed_plant(None)
    _, t_plain, _ = timed_plant(PlantSettings(noslip_iterations=0))
    m, d, pm = plant.pm.model, mujoco.MjData(plant.pm.model), plant.pm
    kp, kd = np.tile(pm.gains.kp_per_type, 8), np.tile(pm.gains.kd_per_type, 8)
    t_steps = []
    for (qpos, qvel), k in zip(states, range(k0, k1), strict=True):
        d.qpos[:], d.qvel[:] = qpos, qvel
        d.ctrl[pm.actuator] = tau[k] + kp * q[k] + kd * qd[k]
        t0 = time.perf_counter()
        for _ in range(plant.substeps):
            mujoco.mj_step(m, d)
        t_steps.append(time.perf_counter() - t0)

    t_ctrl = []
    for k in range(k0, k1):
        measured = ModuleState(x_c=plan.x[k] + 0.002, R=plan.R[k])  # a body 2 mm off the plan
        t0 = time.perf_counter()
        swing_pose_targets(p, measured, plan.feet_p[k], plan.stance[k], ik.theta[k], previous=ik.theta[k - 1])
        t_ctrl.append(time.perf_counter() - t0)

    t_ik, t_dyn = [], []
    prev = ik.theta[k0 - 1]
    for k in range(k0, k1):
        mk = ModuleState(x_c=plan.x[k], R=plan.R[k])
        twk = ModuleTwist(v_c=plan.v[k], omega=plan.omega[k])
        ack = ModuleAccel(a_c=plan.a[k], alpha=plan.alpha[k])
        t0 = time.perf_counter()
        ik_k = leg_ik(p, mk, plan.feet_p[k], previous=prev)
        r_k = leg_rates_accelerations(p, ik_k, twk, plan.feet_v[k], ack, plan.feet_a[k])
        t1 = time.perf_counter()
        kin = body_kinematics(p, mk, ik_k, twk, r_k.theta_dot, ack, r_k.theta_ddot)
        solve_min_norm(assemble_blocks(p, kin, plan.stance[k], static=False), refine=False)
        t2 = time.perf_counter()
        prev = ik_k.theta
        t_ik.append(t1 - t0)
        t_dyn.append(t2 - t1)

    print(f'octopod plant per 10 ms tick, ticks {k0}..{k1 - 1} of the thesis walk ({note})')
    print(f'  plant step (10 x mj_step at 1 kHz + readout): {stats_line(t_plant)}   [goal <= 2 ms]')
    print(f'  the same without the no-slip post-solver:     {stats_line(t_plain)}')
    print(f'  MuJoCo steps alone (10 x mj_step):            {stats_line(t_steps)}')
    print(f'  controller per tick (swing_pose_targets):     {stats_line(t_ctrl)}')
    print(f'  IK per tick (leg_ik + rates):                 {stats_line(t_ik)}')
    print(f'  dynamics per tick (body kin + NE + min-norm): {stats_line(t_dyn)}')


if __name__ == '__main__':
    main()

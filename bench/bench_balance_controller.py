"""Timing of the whole-body balance controller per 10 ms tick, beside the plant step and today's contact QP.

Run:  . scripts/env.sh && python bench/bench_balance_controller.py [--seconds 5] [--start 15] [--stages]

One run, one core (pinned to the idlest, one BLAS thread), on the balanced walk (the thesis path,
3 m in 40 s, 100 Hz), closed loop through the MuJoCo plant (default settings, drives Kp 30, Kd 1)
driven by the controller as the suite runs it (its fast paths):

* controller: ``BalanceController.step`` (measured configuration, task PD, the Newton–Euler
  system at the measured state, the balance QP, the swing legs' targets), and on the same inputs
  of every tick ``BalanceController(fast=False).step`` (the readable forms only: the reference the
  fast paths are tested equal to; "before"), the two in alternating order; the largest difference
  of their torques is printed;
* plant: ``OctopodPlant.step`` under the controller's commands (10 MuJoCo steps + readout) and
  ``OctopodPlant.measure`` (the state read before the command);
* today's contact QP per tick as the dynamics node runs it: the plan's body kinematics → the
  Newton–Euler blocks → ``solve_contact_qp`` (cold), on the same ticks;
* the real-time factor of the timed window: simulated time / (measure + controller + plant step);
* with ``--stages``: the CPU time per stage of both steps on the same ticks (the functions the
  controller calls, each wrapped with a thread-time clock: the stage figures carry the wrappers'
  cost, ~1 µs a call, and are for comparing the two columns).

Each line: median and p90 of the wall time, and the median CPU time of the thread (what the tick
costs when the shared machine's other jobs take the core away: compare ratios, quote the load).
Goal (docs/octopod-balance.md): the controller ≤ 2 ms per tick, judged on the median. Prints,
asserts nothing.
"""

from __future__ import annotations

import argparse
import collections
import os
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from timing import pin_one_core

import octopod_ros.core.control.controller as controller_module
import octopod_ros.core.control.wbc as wbc_module
from octopod_ros.core import BodyKinematics, WalkConfig, assemble_blocks, build_model, default_params, plan_walk
from octopod_ros.core.control import BalanceController, reference_at
from octopod_ros.core.dynamics.contact_qp import solve_contact_qp
from octopod_ros.core.dynamics.walk_contact import plan_normals
from octopod_ros.core.dynamics.walk_dynamics import walk_joints, walk_kinematics
from octopod_ros.core.planning.styles import gait_style
from octopod_ros.core.plant import DriveGains, OctopodPlant, PlantCommand

T = TypeVar('T')


def _line(wall: list[float], cpu: list[float]) -> str:
    """'median …, p90 … ms (CPU median … ms)' of times given in seconds."""
    w, c = np.asarray(wall) * 1e3, np.asarray(cpu) * 1e3
    return f'median {np.median(w):.3f} ms, p90 {np.percentile(w, 90):.3f} ms (CPU median {np.median(c):.3f} ms)'


def _timed(fn: Callable[..., T], *args: Any) -> tuple[T, float, float]:
    """fn(*args) with its wall and thread CPU time [s]."""
    c0, t0 = time.thread_time(), time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0, time.thread_time() - c0


# stage → (module, names of the functions the controller calls for it); the fast and the readable
# form of a stage are both listed (the step that runs calls one of them)
_STAGES: dict[str, tuple[Any, tuple[str, ...]]] = {
    'check of the measurement': (controller_module, ('check_measured',)),
    'measured feet': (controller_module, ('measured_feet', 'body_kinematics_from_joints')),
    'touchdown rules': (controller_module, ('contact_set',)),
    'IK (measured feet, swing and stance targets)': (controller_module, ('controller_ik', 'leg_ik')),
    'task PD (nu_d, module accelerations, swing feet)': (controller_module, (
        'desired_nu', 'module_accel', 'swing_acceleration')),
    'joint rates and accelerations': (controller_module, ('controller_rates', 'leg_rates_accelerations')),
    "bodies' kinematics": (controller_module, ('assembly_kinematics', 'body_kinematics')),
    'Newton-Euler assembly': (controller_module, ('assemble_blocks',)),
    'chain reduction': (wbc_module, ('chain_reduction',)),
    'balance QP (whole, incl. the reduction)': (controller_module, ('solve_balance_qp',)),
}


@contextmanager
def _stage_clocks(acc: dict[str, float]) -> Iterator[None]:
    """Wrap the stage functions of :data:`_STAGES` with thread-time clocks adding into ``acc`` [s]."""
    saved = []
    for stage, (module, names) in _STAGES.items():
        for name in names:
            fn = getattr(module, name)
            saved.append((module, name, fn))

            def clocked(*a: Any, _fn: Callable[..., Any] = fn, _stage: str = stage, **k: Any) -> Any:
                c0 = time.thread_time()
                try:
                    return _fn(*a, **k)
                finally:
                    acc[_stage] += time.thread_time() - c0

            setattr(module, name, clocked)
    try:
        yield
    finally:
        for module, name, fn in saved:
            setattr(module, name, fn)


def _stage_table(ticks: list[tuple[Any, Any]], steps: dict[str, BalanceController]) -> None:
    """Median per tick of each stage's CPU time, both steps on the same recorded ticks."""
    per: dict[str, dict[str, list[float]]] = {name: collections.defaultdict(list) for name in steps}
    for name, ctl in steps.items():
        for ref, meas in ticks:
            acc: dict[str, float] = collections.defaultdict(float)
            with _stage_clocks(acc):
                c0 = time.thread_time()
                ctl.step(ref, meas)
                acc['total'] = time.thread_time() - c0
            for stage in (*_STAGES, 'total'):
                per[name][stage].append(acc[stage])
    print('  per stage, CPU median per tick [ms] (fast | readable):')
    for stage in (*_STAGES, 'total'):
        cells = ' | '.join(f'{np.median(per[name][stage]) * 1e3:.3f}' for name in steps)
        print(f'    {stage:50s} {cells}')


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seconds', type=float, default=5.0, help='timed length of the walk [s]')
    ap.add_argument('--start', type=float, default=15.0, help='start of the timed window [s]')
    ap.add_argument('--stages', action='store_true', help='also the CPU time per stage of both steps')
    args = ap.parse_args()
    note = pin_one_core()
    model = build_model(default_params())
    style = gait_style('balanced')
    plan = plan_walk(WalkConfig(gait=style.gait, timing=style.timing))
    ik, rates = walk_joints(model, plan)
    normals = plan_normals(plan)
    ctl, readable = BalanceController(model), BalanceController(model, fast=False)
    plant = OctopodPlant.from_plan(model.params, plan, gains=DriveGains(kp=30.0, kd=1.0))
    k0 = round(args.start * 100)
    k1 = min(plan.n, k0 + round(args.seconds * 100))
    times: dict[str, tuple[list[float], list[float]]] = {
        name: ([], []) for name in ('controller', 'readable', 'plant', 'measure', 'qp')}
    relaxed, diff = 0, 0.0
    recorded: list[tuple[Any, Any]] = []

    def record(name: str, wall: float, cpu: float) -> None:
        times[name][0].append(wall)
        times[name][1].append(cpu)

    for k in range(k1):
        meas, *t_measure = _timed(plant.measure)
        ref = reference_at(plan, ik, rates, normals, k)
        if k >= k0 and k % 2:  # the readable step first on odd ticks
            before, *t_before = _timed(readable.step, ref, meas)
        out, *t_ctl = _timed(ctl.step, ref, meas)
        if k >= k0 and not k % 2:
            before, *t_before = _timed(readable.step, ref, meas)
        _, *t_plant = _timed(plant.step, PlantCommand(out.tau_ff, out.q_ref, out.qd_ref))
        if k >= k0:
            recorded.append((ref, meas))
            record('measure', *t_measure)
            record('controller', *t_ctl)
            record('readable', *t_before)
            record('plant', *t_plant)
            relaxed += out.status != 'ok'
            diff = max(diff, float(np.abs(out.tau_ff - before.tau_ff).max()))
    kin = walk_kinematics(model, plan)

    def contact_qp(k: int) -> object:
        blocks = assemble_blocks(model, BodyKinematics(*(np.asarray(f)[k] for f in kin)), plan.stance[k])
        return solve_contact_qp(blocks, normals[k], ctl.contact, warm=False, first_index=None)

    for k in range(k0, k1):
        record('qp', *_timed(contact_qp, k)[1:])
    loop = sum(sum(times[name][0]) for name in ('measure', 'controller', 'plant'))
    print(f'balance controller per 10 ms tick, ticks {k0}..{k1 - 1} of the balanced walk ({note})')
    print(f'  controller step (BalanceController.step):     {_line(*times["controller"])}   [goal <= 2 ms]; '
          f'{relaxed} of {k1 - k0} ticks relaxed')
    print(f'  readable forms only (fast=False, "before"):   {_line(*times["readable"])}; '
          f'max |tau difference| {diff:.2g} N m')
    print(f'  plant step (10 x mj_step at 1 kHz + readout):  {_line(*times["plant"])}')
    print(f'  plant measure (state before the command):     {_line(*times["measure"])}')
    print(f'  contact QP per tick (NE blocks + solve):      {_line(*times["qp"])}')
    print(f'  real-time factor of the window (measure + controller + plant): {(k1 - k0) * 0.01 / loop:.2f}')
    if args.stages:
        _stage_table(recorded, {'fast': BalanceController(model), 'readable': BalanceController(model, fast=False)})


if __name__ == '__main__':
    main()

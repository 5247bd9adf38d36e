"""The octopod plant demo (issue 14): the thesis walk executed by the MuJoCo plant, as ROS graphs.

Four runs, each its own bag under ``output/octopod/<run-name>/`` (clock → trajectory + gait → IK →
dynamics → plant, all recorded):

* ``line_plane_40s_plant_closed_loop``: the thesis walk (3 m line on z = 0, 40 s), τ_ff + PD;
* ``line_plane_40s_plant_pd_only``: the same drives without the feedforward;
* ``line_plane_40s_plant_open_loop``: the feedforward alone (Kp = Kd = 0);
* ``line_slope10_40s_plant_closed_loop``: 3 m up the slope z = 0.1 x, τ_ff + PD.

For each run one line of figures of merit computed from the bag (:func:`plant_metrics`) and the
real-time factor; for the open loop when it departs (module-1 CG error first above 10 mm, tilt
first above 5°); the ratio of the PD-only and the closed-loop RMS errors; and three figures per
run in ``output/octopod/figures/`` (:mod:`octopod_ros.plant_figures`).

Usage: ``python -m octopod_ros.plant_demo [duration] [output_dir]``.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from closed_chain_sim.runtime.runner import RunResult, run_graph
from octopod_ros.core.plant import PlantRun, orientation_errors, plant_metrics

from .graph import octopod_graph
from .plant_figures import load_plant_run, write_plant_figures

THESIS_DURATION, THESIS_LENGTH = 40.0, 3.0
DEPARTURE_ERROR, DEPARTURE_TILT = 0.010, math.radians(5.0)


class PlantDemoRun(NamedTuple):
    """One demo run: its label, controller and walk overrides."""

    label: str
    controller: str
    walk: dict[str, Any]


PLANT_RUNS = (
    PlantDemoRun('line_plane', 'closed_loop', {}),
    PlantDemoRun('line_plane', 'pd_only', {}),
    PlantDemoRun('line_plane', 'open_loop', {}),
    PlantDemoRun('line_slope10', 'closed_loop', {'surface': 'z - 0.1*x', 'curve': ['gamma', '0', '0.1*gamma']}),
)


def plant_graph(run: PlantDemoRun, duration: float = THESIS_DURATION) -> Any:
    """The graph of a demo run: the thesis speed over ``duration`` s (40 s: the thesis walk)."""
    return octopod_graph(duration=duration, graph='plant', controller=run.controller,
                         gamma_f=THESIS_LENGTH * duration / THESIS_DURATION,
                         run_name=f'{run.label}_{duration:g}s_plant_{run.controller}', **run.walk)


def departure(run: PlantRun) -> str:
    """When the run first leaves the plan: CG error > 10 mm, and module tilt error > 5°."""
    err = np.linalg.norm(run.x_meas[:, 0] - run.x_plan[:, 0], axis=-1)
    tilt = np.abs(orientation_errors(run.R_plan, run.R_meas)[..., :2]).max(axis=(-1, -2))
    parts = []
    for what, over in (('CG error > 10 mm', err > DEPARTURE_ERROR), ('tilt > 5 deg', tilt > DEPARTURE_TILT)):
        k = np.flatnonzero(over)
        parts.append(f'{what} from t = {run.t[k[0]]:.2f} s' if k.size else f'{what}: never')
    return ', '.join(parts)


def metrics_line(name: str, m: dict[str, float], rtf: float) -> str:
    """One printed line of figures of merit (mm, degrees, N m)."""
    return (f"{name}: module-1 CG error final {m['final_error'] * 1e3:.2f} mm, max {m['max_error'] * 1e3:.2f} mm, "
            f"RMS {m['rms_error'] * 1e3:.2f} mm; max heading error {math.degrees(m['max_heading_error']):.3f} deg, "
            f"max roll/pitch error {math.degrees(m['max_roll_pitch_error']):.3f} deg; max stance slip "
            f"{m['max_stance_slip'] * 1e3:.2f} mm; stance feet without contact: {m['lost_contact_count']:.0f} "
            f"episodes, {m['lost_contact_time']:.2f} s in all, longest {m['lost_contact_longest']:.2f} s; "
            f"RMS torque PD {m['rms_pd']:.3g} N m vs feedforward {m['rms_ff']:.3g} N m (ratio "
            f"{m['pd_ff_ratio']:.3g}); min-norm pull ticks (stance F07,z < 0): {m['pull_ticks']:.0f}; "
            f'real-time factor {rtf:.2f}')


def run_plant_demo(output_dir: Path | str = 'output/octopod', duration: float = THESIS_DURATION) -> list[RunResult]:
    """Run the four plant graphs, print their figures of merit and write their figures."""
    out = Path(output_dir)
    results, rms = [], {}
    for demo in PLANT_RUNS:
        graph = plant_graph(demo, duration)
        result = run_graph(graph, out, progress=lambda line: print(line, flush=True))
        print(result.summary(), flush=True)
        run = load_plant_run(result.bag)
        m = plant_metrics(run, feedforward=demo.controller != 'pd_only')
        rtf = m['duration'] / result.wall_time if result.wall_time > 0 else float('inf')
        print(metrics_line(result.bag.name, m, rtf), flush=True)
        if demo.controller == 'open_loop':
            print(f'{result.bag.name}: departs: {departure(run)}', flush=True)
        rms[(demo.label, demo.controller)] = m['rms_error']
        for path in write_plant_figures(run, out / 'figures'):
            print(path, flush=True)
        results.append(result)
    closed, pd = rms.get(('line_plane', 'closed_loop')), rms.get(('line_plane', 'pd_only'))
    if closed and pd:
        print(f'plant: RMS CG error PD only / feedforward + PD = {pd / closed:.2f}', flush=True)
    return results


if __name__ == '__main__':
    args = sys.argv[1:]
    run_plant_demo(args[1] if len(args) > 1 else 'output/octopod', float(args[0]) if args else THESIS_DURATION)

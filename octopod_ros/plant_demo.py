"""The octopod plant demo: the thesis walk, with both force distributions, executed
by the MuJoCo plant, as ROS graphs (clock → trajectory + gait → IK → dynamics [→ controller] →
plant, all recorded), each run its own bag under ``output/octopod/<run-name>/``.

The octopod demo (:func:`octopod_ros.demo.run_demo`) runs its two force distributions through the
plant with the same drives (feedforward + joint PD, the same gains):

* ``line_plane_40s_dynamic_plant_closed_loop``: the thesis walk (3 m line on z = 0, 40 s) with the
  thesis' minimum-norm torques;
* ``line_plane_40s_dynamic_contact_qp_plant_closed_loop``: the same with the contact QP's torques;

and then the runs of :data:`PLANT_RUNS`:

* ``line_plane_40s_dynamic_plant_pd_only``: the drives' PD without the feedforward;
* ``line_plane_40s_dynamic_plant_open_loop_first10s``: the feedforward alone (Kp = Kd = 0), the
  first 10 s of the walk (it falls within 1.5 s);
* ``curve-8c4084db_surface-28379413_40s_dynamic_contact_qp_plant_closed_loop``: 3 m up the slope
  z = 0.1 x (the curve and surface expressions as hashes), contact QP, feedforward + PD (the
  swing-pose feedback tips the robot over there: docs/decisions/octopod-control-swing-pose-feedback.md);
* ``line_plane_40s_dynamic_contact_qp_plant_closed_loop_swing_pose``: the thesis walk with the
  same controller (the body-pose feedback option, :mod:`octopod_ros.nodes.controller_node`);
* ``line_plane_40s_friction2_dynamic_contact_qp_mu2_plant_closed_loop_swing_pose``: the same with
  μ = 2 for the ground and the QP: the thesis walk needs μ ≥ 1.54 on some ticks
  (docs/decisions/octopod-dynamics-contact-infeasibility.md), so at μ = 1 its feet must slide there; this run shows the
  walk where every tick is
  contact-feasible.

For each run one line of figures of merit computed from its bag (:func:`plant_metrics`: final,
max and RMS module-1 CG error, heading, roll/pitch, stance slip, lost contacts, PD vs feedforward
RMS torque, ticks where the computed distribution pulls) and the real-time factor; for the open loop when it departs
(module-1 CG error first above 10 mm, tilt first above 5°); the ratio of the PD-only and the
closed-loop RMS errors; the tracking of both force distributions side by side; and three figures
per run in ``output/octopod/figures/`` (:mod:`octopod_ros.visuals.plant_figures`), and an animation per
run in ``output/octopod/animations/<run-name>.gif``, drawn from the markers of its bag: the plant
graphs' visuals draw the measured robot (the plant's poses, joint angles and contact forces, the
planned feet as a faint ghost), so the open loop's animation shows the robot falling.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from closed_chain_sim.runtime.runner import RunResult, run_spec
from closed_chain_sim.spec.run import with_values
from closed_chain_sim.visuals.animation import AnimationWorker
from octopod_ros.core.dynamics.contact_qp import DEFAULT_MU
from octopod_ros.core.plant import PlantRun, ground_plane, orientation_errors, plant_metrics

from .runspec import CONTROLLERS, OctopodRun
from .visuals.animation import write_animation
from .visuals.plant_figures import load_plant_run, write_plant_figures

THESIS_DURATION, THESIS_LENGTH = 40.0, 3.0
DEPARTURE_ERROR, DEPARTURE_TILT = 0.010, math.radians(5.0)
# [s] of the walk the open loop runs: it falls within 1.5 s (docs/decisions/octopod-plant-demo-runs.md)
OPEN_LOOP_PREFIX = 10.0
SLOPE = (('surface', 'z - 0.1*x'), ('curve', ('gamma', '0', '0.1*gamma')))  # 3 m along x up z = 0.1 x
FEASIBLE_MU = 2.0  # a friction at which every tick of the thesis walk is contact-feasible (it needs 1.54)


class PlantDemoRun(NamedTuple):
    """One plant run of the demo: drive mode, feedback, force distribution, walk overrides, and the
    part of the walk simulated (``prefix`` seconds of it; 0: all of it)."""

    controller: str
    feedback: str = 'none'
    force_distribution: str = 'min_norm'
    walk: tuple[tuple[str, str | tuple[str, ...]], ...] = ()  # plan fields of the run, as (name, value) pairs
    prefix: float = 0.0
    mu: float = DEFAULT_MU       # the force distribution's friction coefficient
    friction: float | None = None  # the plant's ground friction (None: the plant's default)


#: the plant runs beyond the two force distributions of :func:`octopod_ros.demo.run_demo`
PLANT_RUNS = (
    PlantDemoRun('pd_only'),
    PlantDemoRun('open_loop', prefix=OPEN_LOOP_PREFIX),
    PlantDemoRun('closed_loop', 'none', 'contact_qp', SLOPE),
    PlantDemoRun('closed_loop', 'swing_pose', 'contact_qp'),
    PlantDemoRun('closed_loop', 'swing_pose', 'contact_qp', mu=FEASIBLE_MU, friction=FEASIBLE_MU),
)


def plant_run(run: PlantDemoRun, duration: float = THESIS_DURATION, output_dir: Path | str | None = None
              ) -> OctopodRun:
    """The run spec of a plant run: the thesis speed over ``duration`` s (40 s: the thesis walk);
    with a ``prefix`` shorter than the walk, the clock stops after that many seconds of the same
    walk (the run name ends in ``_first<prefix>s``)."""
    values: dict[str, object] = {**dict(run.walk), 'gamma_f': THESIS_LENGTH * duration / THESIS_DURATION,
                                 'duration': duration, 'graph': 'plant', 'controller': run.controller,
                                 'feedback': run.feedback, 'force_distribution': run.force_distribution,
                                 'mu': run.mu}
    if run.friction is not None:
        values['friction'] = run.friction
    if 0.0 < run.prefix < duration:
        values['stop_after'] = run.prefix
    spec = with_values(OctopodRun(), values)
    return spec if output_dir is None else with_values(spec, {'output_dir': str(output_dir)})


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
            f"{m['pd_ff_ratio']:.3g}); pull ticks of the computed distribution (stance F07.n < 0): "
            f"{m['pull_ticks']:.0f}; "
            f'real-time factor {rtf:.2f}')


def report_run(result: RunResult, spec: OctopodRun, figures: Path) -> dict[str, float]:
    """Print the figures of merit of one plant run (and when an open loop departs), write its
    figures into ``figures``; returns the metrics."""
    run = load_plant_run(result.bag)
    feedforward = bool(CONTROLLERS[spec.controller.controller]['feedforward'])
    m = plant_metrics(run, feedforward=feedforward, normal=ground_plane(spec.plan.surface).normal)
    rtf = m['duration'] / result.wall_time if result.wall_time > 0 else float('inf')
    print(metrics_line(result.bag.name, m, rtf) + f'; wall {result.wall_time:.1f} s (load average '
          f'{os.getloadavg()[0]:.1f})', flush=True)
    if spec.controller.controller == 'open_loop':  # Kp = Kd = 0
        print(f'{result.bag.name}: departs: {departure(run)}', flush=True)
    for path in write_plant_figures(run, figures):
        print(path, flush=True)
    return m


def compare_line(label: str, a: tuple[str, dict[str, float]], b: tuple[str, dict[str, float]]) -> str:
    """One line comparing the tracking of two runs (RMS / max CG error, max stance slip)."""
    parts = [f"{name}: RMS {m['rms_error'] * 1e3:.2f} mm, max {m['max_error'] * 1e3:.2f} mm, slip "
             f"{m['max_stance_slip'] * 1e3:.2f} mm, heading {math.degrees(m['max_heading_error']):.2f} deg"
             for name, m in (a, b)]
    return f'{label}: ' + ' | '.join(parts)


def run_plant_demo(output_dir: Path | str, duration: float = THESIS_DURATION,
                   closed_loop: Sequence[tuple[RunResult, OctopodRun]] = (),
                   animations: AnimationWorker | None = None) -> list[RunResult]:
    """Report the closed-loop runs already done (``closed_loop``: the force distributions, the same
    gains), run :data:`PLANT_RUNS` and report them, then print the comparisons.

    The animation of each run of :data:`PLANT_RUNS` is queued on ``animations`` (rendered from its
    bag while the demo goes on, ``<output_dir>/animations/<run-name>.gif``; the caller waits for
    them): it shows the measured robot, as the plant graph's markers do.
    """
    out = Path(output_dir)
    figures = out / 'figures'
    metrics: dict[str, dict[str, float]] = {}
    for result, spec in closed_loop:
        metrics[spec.run_name()] = report_run(result, spec, figures)
    results = []
    for demo in PLANT_RUNS:
        spec = plant_run(demo, duration, out)
        result = run_spec(spec, overwrite=True,  # reruns replace the demo's own bag
                          progress=lambda line: print(line, flush=True))
        print(result.summary(), flush=True)
        if animations is not None:
            animations.submit(write_animation, result.bag, out / 'animations' / f'{result.bag.name}.gif')
        metrics[spec.run_name()] = report_run(result, spec, figures)
        results.append(result)
    names = list(metrics)
    default = next((n for n in names if n.endswith('_dynamic_plant_closed_loop')), None)
    qp = next((n for n in names if n.endswith('_dynamic_contact_qp_plant_closed_loop')), None)
    pd = next((n for n in names if n.endswith('_plant_pd_only')), None)
    if default and pd:
        ratio = metrics[pd]['rms_error'] / metrics[default]['rms_error']
        print(f'plant: RMS CG error PD only / feedforward + PD (same gains) = {ratio:.2f}', flush=True)
    if default and qp:
        print(compare_line('plant, the same gains, min_norm vs contact_qp', (default, metrics[default]),
                           (qp, metrics[qp])), flush=True)
    return results

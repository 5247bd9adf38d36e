"""The octopod plant demo: the balance controller's runs, the baseline beside them, each a ROS graph
(clock → trajectory + gait → IK → controller ⇄ MuJoCo plant, all recorded) with its own bag under
``output/octopod/<run-name>/``.

The octopod demo (:func:`octopod_ros.demo.run_demo`) also runs the thesis gait through the plant
with the baseline drives (the plan's feedforward + joint PD: ``..._dynamic_plant_closed_loop``
with the thesis' minimum-norm torques, and with the contact QP's); this module adds, all in the
demo's one pool of worker processes (:func:`~octopod_ros.demo_pool.run_pool`, each graph on a ROS
domain of its own)

* :data:`BALANCE_RUNS`, the default controller (the whole-body balance controller on the balanced
  gait, docs/octopod-balance.md): the thesis path at μ = 1
  (``line_plane_40s_dynamic_plant_balance``) and on a ground of μ = 0.6 the controller does not
  know of (``..._friction0.6_...``), 3 m up the slopes z = 0.1 x and z = 0.3 x (the curve and
  surface expressions as hashes), a 5 N·s lateral push on module 1 at t = 10 s (``..._push5_...``),
  a 5 kg payload on module 1 (``..._payload5_...``);
* :data:`PLANT_RUNS`: the feedforward alone (Kp = Kd = 0) over the first 10 s (it falls within
  1.5 s; docs/decisions/octopod-plant-demo-runs.md).

Each run prints (:class:`PlantReport`, as it ends, in that order), from its bag, one line of figures
of merit (:func:`metrics_line`: :func:`~octopod_ros.core.plant.plant_metrics`), its controller's
report (the plan's required μ, max and where; the QP's active friction constraints; relaxed and
infeasible ticks), its goals (docs/octopod-balance.md) met or not (:data:`GOALS`), the push's
recovery time, and its wall time and real-time factor; then ``figures/tracking_error_all.png`` (the
tracking error of every controller side by side) and three figures per run
(:mod:`octopod_ros.visuals.plant_figures`). The baseline's own required μ is not in its bag (it has
no balance controller): it is printed from the plan (labelled so).
"""

from __future__ import annotations

import functools
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from closed_chain_sim.runtime.runner import RunResult
from closed_chain_sim.spec.run import with_values
from closed_chain_sim.visuals.animation import AnimationWorker
from octopod_ros.core.plant import PlantRun, ground_plane, orientation_errors, plant_metrics
from octopod_ros.core.plant.metrics import fall_check, recovery_time

from .demo_pool import WORKERS, PoolRun, loaded_machine, pool_line, run_pool
from .runspec import CONTROLLERS, OctopodRun
from .visuals.animation import write_animation
from .visuals.plant_figures import load_control_report, load_plant_run, write_plant_figures, write_tracking_comparison

THESIS_DURATION, THESIS_LENGTH = 40.0, 3.0
DEPARTURE_ERROR, DEPARTURE_TILT = 0.010, math.radians(5.0)
# [s] of the walk the open loop runs: it falls within 1.5 s (docs/decisions/octopod-plant-demo-runs.md)
OPEN_LOOP_PREFIX = 10.0
SLOPE = (('surface', 'z - 0.1*x'), ('curve', ('gamma', '0', '0.1*gamma')))  # 3 m along x up z = 0.1 x
STEEP = (('surface', 'z - 0.3*x'), ('curve', ('gamma', '0', '0.3*gamma')))  # the same up z = 0.3 x (16.7°)
PUSH = (('push', 5.0),)  # 5 N s along +y on module 1 at t = 10 s over 0.1 s (the push defaults)


class PlantDemoRun(NamedTuple):
    """One plant run of the demo: controller, feedback, force distribution, other run fields as
    (name, value) pairs, and the part of the walk simulated (``prefix`` seconds of it; 0: all)."""

    controller: str
    feedback: str = 'none'
    force_distribution: str = 'min_norm'
    walk: tuple[tuple[str, object], ...] = ()
    prefix: float = 0.0
    label: str = ''


#: the balance controller's runs (docs/octopod-balance.md), run in parallel
BALANCE_RUNS = (
    PlantDemoRun('balance', label='balance, mu = 1'),
    PlantDemoRun('balance', walk=(('friction', 0.6),), label='balance, ground mu = 0.6'),
    PlantDemoRun('balance', walk=SLOPE, label='balance, slope z = 0.1 x'),
    PlantDemoRun('balance', walk=STEEP, label='balance, slope z = 0.3 x'),
    PlantDemoRun('balance', walk=PUSH, label='balance, push 5 N s'),
    PlantDemoRun('balance', walk=(('payload', 5.0),), label='balance, payload 5 kg'),
)
#: the further runs (one after the other)
PLANT_RUNS = (PlantDemoRun('open_loop', prefix=OPEN_LOOP_PREFIX, label='open loop (thesis gait)'),)

#: the balance goals (docs/octopod-balance.md) on the recorded bags: metric -> bound (mm, degrees, s), by run label
GOALS: dict[str, dict[str, float]] = {
    'balance, mu = 1': {'rms_error': 2, 'max_error': 5, 'final_error': 3, 'max_heading_error': 0.5,
                        'max_roll_pitch_error': 1, 'max_stance_slip': 1, 'plan_mu': 0.6},
    'balance, ground mu = 0.6': {'rms_error': 3, 'max_error': 8, 'final_error': 5, 'max_heading_error': 0.5,
                                 'max_roll_pitch_error': 1, 'max_stance_slip': 2},
    'balance, slope z = 0.1 x': {'rms_error': 3, 'max_error': 8, 'final_error': 5, 'max_heading_error': 1,
                                 'max_stance_slip': 2, 'fall': 0},
    'balance, slope z = 0.3 x': {'rms_error': 10, 'max_error': 25, 'final_error': 15, 'max_heading_error': 2,
                                 'max_stance_slip': 5, 'fall': 0},
    'balance, push 5 N s': {'final_error': 5, 'max_roll_pitch_error': 5, 'recovery_time': 3},
    'balance, payload 5 kg': {'rms_error': 5, 'max_error': 12, 'final_error': 8, 'max_heading_error': 1,
                              'max_roll_pitch_error': 2, 'max_stance_slip': 2},
}
_SCALE = {'rms_error': 1e3, 'max_error': 1e3, 'final_error': 1e3, 'max_stance_slip': 1e3,
          'max_heading_error': 180.0 / math.pi, 'max_roll_pitch_error': 180.0 / math.pi}


def plant_run(run: PlantDemoRun, duration: float = THESIS_DURATION, output_dir: Path | str | None = None
              ) -> OctopodRun:
    """The run spec of a plant run: the thesis speed over ``duration`` s (40 s: the thesis walk);
    with a ``prefix`` shorter than the walk, the clock stops after that many seconds of the same
    walk (the run name ends in ``_first<prefix>s``)."""
    values: dict[str, object] = {'gamma_f': THESIS_LENGTH * duration / THESIS_DURATION, 'duration': duration,
                                 'graph': 'plant', 'controller': run.controller, **dict(run.walk)}
    if run.controller != 'balance':
        values.update(feedback=run.feedback, force_distribution=run.force_distribution)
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


def goals_line(label: str, m: dict[str, float]) -> str:
    """``goals: rms_error 0.09 <= 2 ok, ...`` for the run's :data:`GOALS` ('' if it has none)."""
    goals = GOALS.get(label)
    if not goals:
        return ''
    parts, met = [], True
    for key, bound in goals.items():
        value = m.get(key, math.nan) * _SCALE.get(key, 1.0)
        ok = value <= bound
        met &= ok
        parts.append(f"{key} {value:.3g} <= {bound:g} {'ok' if ok else 'NOT MET'}")
    return f"{label}: goals {'all met' if met else 'NOT all met'}: " + ', '.join(parts)


def report_bag(bag: Path, spec: OctopodRun, wall: float, figures: Path, label: str = '') -> dict[str, float]:
    """Print the figures of merit of one plant run from its bag (and its controller's report, the
    goals, the push's recovery), write its figures into ``figures``; returns the metrics."""
    run = load_plant_run(bag)
    feedforward = bool(CONTROLLERS[spec.controller.controller]['feedforward'])
    normal = ground_plane(spec.plan.surface).normal
    m = plant_metrics(run, feedforward=feedforward, normal=normal)
    rtf = m['duration'] / wall if wall > 0 else float('nan')  # 0: not run here (wall time unknown)
    print(metrics_line(bag.name, m, rtf) + f'; wall {wall:.1f} s (load average {os.getloadavg()[0]:.1f})',
          flush=True)
    no_fall, first = fall_check(run, normal)
    m['fall'] = 0.0 if no_fall else 1.0
    print(f'{bag.name}: ' + ('no fall' if no_fall else f'falls at t = {run.t[first]:.2f} s (tick {first})'),
          flush=True)
    report = load_control_report(bag)
    if report is not None:
        m['plan_mu'] = float(report.required_mu.max())
        m['active_friction_ticks'] = float(np.count_nonzero(report.active))
        print(f'{bag.name}: {report.summary()}', flush=True)
    if spec.disturbances.push > 0.0:
        start = spec.disturbances.push_at
        m['recovery_time'] = recovery_time(run, start)
        after = run.t >= start
        err = np.linalg.norm(run.x_meas[after, 0] - run.x_plan[after, 0], axis=-1)
        print(f"{bag.name}: push at t = {start:g} s: peak error after it {err.max() * 1e3:.2f} mm, back under 5 mm "
              f"{m['recovery_time']:.2f} s after it began (0: never above)", flush=True)
    if spec.controller.controller == 'open_loop':  # Kp = Kd = 0
        print(f'{bag.name}: departs: {departure(run)}', flush=True)
    line = goals_line(label, m)
    if line:
        print(line, flush=True)
    for path in write_plant_figures(run, figures):
        print(path, flush=True)
    return m


def report_run(result: RunResult, spec: OctopodRun, figures: Path, label: str = '') -> dict[str, float]:
    """:func:`report_bag` of a run made in this process."""
    return report_bag(result.bag, spec, result.wall_time, figures, label)


def compare_line(label: str, a: tuple[str, dict[str, float]], b: tuple[str, dict[str, float]]) -> str:
    """One line comparing the tracking of two runs (RMS / max CG error, max stance slip)."""
    parts = [f"{name}: RMS {m['rms_error'] * 1e3:.2f} mm, max {m['max_error'] * 1e3:.2f} mm, slip "
             f"{m['max_stance_slip'] * 1e3:.2f} mm, heading {math.degrees(m['max_heading_error']):.2f} deg"
             for name, m in (a, b)]
    return f'{label}: ' + ' | '.join(parts)


class PlantReport:
    """The plant demo's report, run by run as the runs end (:func:`run_plant_demo`, the octopod
    demo's pool): each run's lines from its bag (:func:`report_bag`), the animations queued, the
    metrics and tracking errors kept for :meth:`finish` (the side-by-side figure, the comparison).

    The animation of the push run and of each run of :data:`PLANT_RUNS` is queued on ``animations``
    (rendered from its bag while the demo goes on, ``<output_dir>/animations/<run-name>.gif``; the
    caller waits for them).
    """

    def __init__(self, output_dir: Path | str, animations: AnimationWorker | None = None) -> None:
        self.out = Path(output_dir)
        self.figures = self.out / 'figures'
        self.animations = animations
        self.metrics: dict[str, dict[str, float]] = {}
        self.compared: list[tuple[str, PlantRun]] = []

    def _animate(self, bag: Path) -> None:
        if self.animations is not None:
            self.animations.submit(write_animation, bag, self.out / 'animations' / f'{bag.name}.gif')

    def closed_loop(self, result: RunResult, spec: OctopodRun) -> None:
        """A baseline run of the demo (feedforward + joint PD: :func:`octopod_ros.demo.demo_run`)."""
        self.metrics[spec.run_name()] = report_run(result, spec, self.figures)
        self.compared.append((f'baseline {spec.dynamics.force_distribution} ({spec.plan.style(spec.balanced)} gait)',
                              load_plant_run(result.bag)))

    def balance(self, demo: PlantDemoRun, run: PoolRun) -> None:
        """A run of :data:`BALANCE_RUNS`: its lines, goals and figures (its error if it stopped)."""
        result = run.finished()
        if result is None:
            return
        if result.failures:
            print(f'{run.bag.name}: FAILED TICKS: {result.failure_summary()}', flush=True)
        self.metrics[run.spec.run_name()] = report_bag(run.bag, run.spec, run.wall, self.figures, demo.label)
        self.compared.append((demo.label, load_plant_run(run.bag)))
        if run.spec.disturbances.push > 0.0:
            self._animate(run.bag)

    def further(self, demo: PlantDemoRun, run: PoolRun) -> None:
        """A run of :data:`PLANT_RUNS`: its summary, lines and animation."""
        result = run.finished()
        if result is None:
            return
        print(result.summary(), flush=True)
        self._animate(run.bag)
        self.metrics[run.spec.run_name()] = report_run(result, run.spec, self.figures, demo.label)

    def finish(self) -> None:
        """The tracking errors of every run side by side, and the baseline against the balance controller."""
        if self.compared:
            print(write_tracking_comparison(self.compared, self.figures / 'tracking_error_all.png'), flush=True)
        names = list(self.metrics)
        baseline = next((n for n in names if n.endswith('_dynamic_plant_closed_loop')), None)
        balance = next((n for n in names if n.endswith('_dynamic_plant_balance')), None)
        if baseline and balance:
            print(compare_line('plant, the thesis path: baseline (thesis gait) vs balance controller (balanced gait)',
                               (baseline, self.metrics[baseline]), (balance, self.metrics[balance])), flush=True)


def plant_jobs(report: PlantReport, duration: float = THESIS_DURATION
               ) -> list[tuple[OctopodRun, Callable[[PoolRun], None]]]:
    """The run specs of :data:`BALANCE_RUNS` and :data:`PLANT_RUNS` (in that order, the runner's
    limits for a loaded machine) with the report of each, for :func:`~octopod_ros.demo_pool.run_pool`."""
    jobs: list[tuple[OctopodRun, Callable[[PoolRun], None]]] = [
        (loaded_machine(plant_run(demo, duration, report.out)), functools.partial(report.balance, demo))
        for demo in BALANCE_RUNS]
    jobs += [(loaded_machine(plant_run(demo, duration, report.out)), functools.partial(report.further, demo))
             for demo in PLANT_RUNS]
    return jobs


def run_plant_demo(output_dir: Path | str, duration: float = THESIS_DURATION,
                   closed_loop: Sequence[tuple[RunResult, OctopodRun]] = (),
                   animations: AnimationWorker | None = None, workers: int = WORKERS) -> list[RunResult]:
    """Report the baseline runs already done (``closed_loop``), run :data:`BALANCE_RUNS` and
    :data:`PLANT_RUNS` in one pool (:func:`~octopod_ros.demo_pool.run_pool`, ``workers`` at once),
    report each from its bag as it ends (:class:`PlantReport`, in that order), draw the tracking
    errors side by side and print the comparisons; returns the results of the runs that completed.
    (The octopod demo puts these runs in its own pool with the others: :func:`octopod_ros.demo.run_demo`.)
    """
    report = PlantReport(output_dir, animations)
    for result, spec in closed_loop:
        report.closed_loop(result, spec)
    jobs = plant_jobs(report, duration)
    t0 = time.perf_counter()
    runs = run_pool([spec for spec, _ in jobs], [rep for _, rep in jobs], workers=workers,
                    progress=lambda line: print(line, flush=True))
    print(pool_line(runs, time.perf_counter() - t0, workers), flush=True)
    report.finish()
    return [r.result for r in runs if r.result is not None]


def label_of(spec: OctopodRun) -> str:
    """The :data:`GOALS` label of a balance run (its run spec matched against :data:`BALANCE_RUNS`),
    or '' for another run."""
    for demo in BALANCE_RUNS:
        want = plant_run(demo, spec.plan.duration)
        if (want.plan, want.controller, want.disturbances, want.plant) == (spec.plan, spec.controller,
                                                                           spec.disturbances, spec.plant):
            return demo.label
    return ''


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m octopod_ros.plant_demo BAG...``: report plant-run bags as the demo does (each
    from its bag and its ``run_spec.yaml``), then their tracking errors side by side in
    ``<first bag's parent>/figures/tracking_error_all.png``; exit 2 naming a bag that is not one."""
    import argparse

    from closed_chain_sim.spec.files import read_spec_file, spec_from_data

    parser = argparse.ArgumentParser(prog='octopod_ros.plant_demo', description=main.__doc__)
    parser.add_argument('bags', nargs='+', type=Path, help='plant-run bag directories (with run_spec.yaml)')
    args = parser.parse_args(argv)
    try:
        specs = [spec_from_data(OctopodRun, read_spec_file(bag), where=str(bag)) for bag in args.bags]
    except (ValueError, OSError) as err:  # ParameterError is a ValueError
        print(f'{parser.prog}: error: {err}', file=sys.stderr)
        return 2
    figures = args.bags[0].parent / 'figures'
    compared = []
    for bag, spec in zip(args.bags, specs, strict=True):
        label = label_of(spec) or ('baseline' if spec.controller.controller == 'closed_loop' else bag.name)
        report_bag(bag, spec, 0.0, figures, label)
        compared.append((label, load_plant_run(bag)))
    print(write_tracking_comparison(compared, figures / 'tracking_error_all.png'), flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

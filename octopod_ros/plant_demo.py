"""The octopod plant demo: the balance controller's runs, the baseline beside them, each a ROS graph
(clock → trajectory + gait → IK → controller ⇄ MuJoCo plant, all recorded) with its own bag under
``output/octopod/<run-name>/``.

The octopod demo (:func:`octopod_ros.demo.run_demo`) first runs the thesis gait through the plant
with the baseline drives (the plan's feedforward + joint PD: ``..._dynamic_plant_closed_loop``
with the thesis' minimum-norm torques, and with the contact QP's); this module then runs

* :data:`BALANCE_RUNS`, the default controller (the whole-body balance controller on the balanced
  gait, docs/octopod-balance.md), several graphs at once in processes of their own
  (:func:`run_parallel`, each on a ROS domain of its own): the thesis path at μ = 1
  (``line_plane_40s_dynamic_plant_balance``) and on a ground of μ = 0.6 the controller does not
  know of (``..._friction0.6_...``), 3 m up the slopes z = 0.1 x and z = 0.3 x (the curve and
  surface expressions as hashes), a 5 N·s lateral push on module 1 at t = 10 s (``..._push5_...``),
  a 5 kg payload on module 1 (``..._payload5_...``);
* :data:`PLANT_RUNS`: the feedforward alone (Kp = Kd = 0) over the first 10 s (it falls within
  1.5 s; docs/decisions/octopod-plant-demo-runs.md).

Each run prints, from its bag, one line of figures of merit (:func:`metrics_line`:
:func:`~octopod_ros.core.plant.plant_metrics`), its controller's report (the plan's required μ,
max and where; the QP's active friction constraints; relaxed and infeasible ticks), its goals
(docs/octopod-balance.md) met or not (:data:`GOALS`), the push's recovery time, and its wall time
and real-time factor; then ``figures/tracking_error_all.png`` (the tracking error of every controller side by
side) and three figures per run (:mod:`octopod_ros.visuals.plant_figures`). The baseline's own
required μ is not in its bag (it has no balance controller): it is printed from the plan
(labelled so).
"""

from __future__ import annotations

import contextlib
import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from closed_chain_sim.runtime.runner import RunResult, run_spec
from closed_chain_sim.spec.files import spec_text
from closed_chain_sim.spec.run import with_values
from closed_chain_sim.visuals.animation import AnimationWorker
from octopod_ros.core.plant import PlantRun, ground_plane, orientation_errors, plant_metrics
from octopod_ros.core.plant.metrics import fall_check, recovery_time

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
WORKERS = 2  # graphs at once (the machine's cores)
# several graphs at once on a shared machine: a 40 s walk may take longer than the runner's 600 s
# whole-run and 10 s per-tick limits (measured: 627 s at load 12); the limits are not part of the run
LOADED_MACHINE = ('--timeout', '3600', '--stall-timeout', '120')
_EXIT_FAILED_TICKS = 3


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


class ParallelRun(NamedTuple):
    """A graph run in a process of its own: its bag, its wall time [s], its exit code and last lines."""

    bag: Path
    wall: float
    returncode: int
    tail: str


def run_parallel(specs: Sequence[OctopodRun], workers: int = WORKERS,
                 progress: Callable[[str], None] | None = None) -> list[ParallelRun]:
    """Run the graphs of ``specs`` with ``run_graph`` (``--from-bag`` of each spec's YAML), at most
    ``workers`` at once, each in a process of its own on a ROS domain of its own (leased, so no two
    graphs of this machine share one), and return them in the order given. A run that fails keeps
    its bag so far; the caller reports it (exit code 3: failed ticks)."""
    from closed_chain_sim.runtime.graph.domains import DEFAULT_DOMAINS, domain_lease

    say = progress or (lambda _line: None)
    results: dict[int, ParallelRun] = {}
    with tempfile.TemporaryDirectory(prefix='octopod-plant-demo-') as tmp:
        pending = list(enumerate(specs))
        running: dict[int, tuple[subprocess.Popen[str], float, contextlib.ExitStack, Path]] = {}
        while pending or running:
            while pending and len(running) < workers:
                i, spec = pending.pop(0)
                spec_file = Path(tmp) / f'{i}.yaml'
                spec_file.write_text(spec_text(spec))
                lease = contextlib.ExitStack()
                domain = lease.enter_context(domain_lease(DEFAULT_DOMAINS))
                env = {**os.environ, 'ROS_DOMAIN_ID': str(domain), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
                env.pop('ROS_STATIC_PEERS', None)
                cmd = [sys.executable, '-m', 'closed_chain_sim.sweep.graph_child', str(os.getpid()), '--from-bag',
                       str(spec_file), '--domain-id', str(domain), '--overwrite', *LOADED_MACHINE]
                say(f'[plant demo] {spec.run_name()}: started (domain {domain})')
                proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                running[i] = (proc, time.perf_counter(), lease, spec.bag_path())
            time.sleep(0.2)
            for i, (proc, start, lease, bag) in list(running.items()):
                if proc.poll() is None:
                    continue
                wall = time.perf_counter() - start
                out = proc.stdout.read() if proc.stdout is not None else ''
                lease.close()
                lines = [line for line in out.splitlines() if line.strip() and not line.startswith('[run]')]
                results[i] = ParallelRun(bag, wall, proc.returncode, ' | '.join(lines[-2:]))
                say(f'[plant demo] {bag.name}: exit {proc.returncode}, wall {wall:.1f} s')
                del running[i]
    return [results[i] for i in range(len(specs))]


def compare_line(label: str, a: tuple[str, dict[str, float]], b: tuple[str, dict[str, float]]) -> str:
    """One line comparing the tracking of two runs (RMS / max CG error, max stance slip)."""
    parts = [f"{name}: RMS {m['rms_error'] * 1e3:.2f} mm, max {m['max_error'] * 1e3:.2f} mm, slip "
             f"{m['max_stance_slip'] * 1e3:.2f} mm, heading {math.degrees(m['max_heading_error']):.2f} deg"
             for name, m in (a, b)]
    return f'{label}: ' + ' | '.join(parts)


def run_plant_demo(output_dir: Path | str, duration: float = THESIS_DURATION,
                   closed_loop: Sequence[tuple[RunResult, OctopodRun]] = (),
                   animations: AnimationWorker | None = None, workers: int = WORKERS) -> list[RunResult]:
    """Report the baseline runs already done (``closed_loop``), run :data:`BALANCE_RUNS` in parallel
    and :data:`PLANT_RUNS` after them, report each from its bag, draw the tracking errors side by
    side and print the comparisons; returns the results of :data:`PLANT_RUNS` (the parallel runs'
    bags are reported here).

    The animation of the push run and of each run of :data:`PLANT_RUNS` is queued on ``animations``
    (rendered from its bag while the demo goes on, ``<output_dir>/animations/<run-name>.gif``; the
    caller waits for them).
    """
    out = Path(output_dir)
    figures = out / 'figures'
    metrics: dict[str, dict[str, float]] = {}
    compared: list[tuple[str, PlantRun]] = []
    for result, spec in closed_loop:
        metrics[spec.run_name()] = report_run(result, spec, figures)
        compared.append((f'baseline {spec.dynamics.force_distribution} ({spec.plan.style(spec.balanced)} gait)',
                         load_plant_run(result.bag)))
    specs = [plant_run(demo, duration, out) for demo in BALANCE_RUNS]
    t0 = time.perf_counter()
    done = run_parallel(specs, workers, progress=lambda line: print(line, flush=True))
    wall = time.perf_counter() - t0
    print(f'plant demo: {len(specs)} balance-controller runs in {wall:.1f} s wall ({workers} at once; load average '
          f'{os.getloadavg()[0]:.1f})', flush=True)
    for demo, spec, par in zip(BALANCE_RUNS, specs, done, strict=True):
        if par.returncode not in (0, _EXIT_FAILED_TICKS):
            print(f'{spec.run_name()}: run_graph exited {par.returncode}: {par.tail}', flush=True)
            continue
        if par.returncode == _EXIT_FAILED_TICKS:
            print(f'{spec.run_name()}: FAILED TICKS: {par.tail}', flush=True)
        metrics[spec.run_name()] = report_bag(par.bag, spec, par.wall, figures, demo.label)
        compared.append((demo.label, load_plant_run(par.bag)))
        if animations is not None and spec.disturbances.push > 0.0:
            animations.submit(write_animation, par.bag, out / 'animations' / f'{par.bag.name}.gif')
    results = []
    for demo in PLANT_RUNS:
        spec = plant_run(demo, duration, out)
        result = run_spec(spec, overwrite=True,  # reruns replace the demo's own bag
                          progress=lambda line: print(line, flush=True))
        print(result.summary(), flush=True)
        if animations is not None:
            animations.submit(write_animation, result.bag, out / 'animations' / f'{result.bag.name}.gif')
        metrics[spec.run_name()] = report_run(result, spec, figures, demo.label)
        results.append(result)
    if compared:
        print(write_tracking_comparison(compared, figures / 'tracking_error_all.png'), flush=True)
    names = list(metrics)
    baseline = next((n for n in names if n.endswith('_dynamic_plant_closed_loop')), None)
    balance = next((n for n in names if n.endswith('_dynamic_plant_balance')), None)
    if baseline and balance:
        print(compare_line('plant, the thesis path: baseline (thesis gait) vs balance controller (balanced gait)',
                           (baseline, metrics[baseline]), (balance, metrics[balance])), flush=True)
    return results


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

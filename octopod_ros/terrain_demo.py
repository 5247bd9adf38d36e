"""The octopod on curved and rough ground through the plant with the balance controller (docs/terrain.md).

The four walks of docs/terrain.md, each planned on its smooth surface with the balanced gait style
(docs/decisions/terrain-curved-walks.md), the plant standing on the ground ``plan_ground`` builds
from the surface (an exact sphere, a height field within 0.5 mm, the plane with ±1 cm bumps the
plan does not know), the balance controller with the touchdown rules
(docs/decisions/terrain-touchdown-rules.md) closing the loop:

* ``sphere_rho4_latitude_2m_20s``: the circle of latitude of ring radius 1 m on the sphere
  ρ = 4 m (polar angle 14.5°), 2 m of CG arc in 20 s;
* ``hill_gauss0.1_3m_40s``: 3 m along x over a Gaussian hill of 0.1 m (σ = 0.5 m) at x = 1.5 m;
* ``waves_0.05sin2x_cosy_3m_40s``: 3 m along x on z = 0.05 sin(2x) cos(y);
* ``line_plane_40s_bumps1cm``: the thesis line (3 m, 40 s) on the plane with ±1 cm bumps
  (λ = 0.3 m, seed 0).

:func:`run_terrain_demo` (the demo's, :mod:`octopod_ros.demo`) runs them as plant graphs
(:func:`terrain_run`: the run spec with ``touchdown = 'sensed'``, the plant's ground from the
planned walk, ``roughness_*`` for the bumps, ``foot_center = 'module'`` on the sphere), in
one pool of worker processes (:func:`octopod_ros.demo_pool.run_pool`; the octopod demo's pool
holds them with its other runs), each recorded in its bag under ``output/octopod/<run-name>/``,
and prints from each bag (:class:`TerrainReport`) one line of figures beside the terrain goals
(:func:`bag_terrain_figures`) and writes the plant figures. :func:`run_terrain_library`
runs the same walks in the library closed loop
(:func:`octopod_ros.core.control.loop.run_closed_loop`: the per-tick calls a plant graph makes;
``python -m octopod_ros.terrain_demo --library``, ``bench/terrain_walks.py``).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.types import F64
from closed_chain_sim.spec.run import with_values

from .core import Surface, WalkConfig, build_model, circle, default_params, on_height_field, plan_walk
from .core.control import BalanceController
from .core.control.loop import BalanceRun, balance_metrics, run_closed_loop
from .core.planning.plan import Plan
from .core.planning.styles import gait_style
from .core.plant import DriveGains, PlantSettings, Roughness, plan_ground, plant_metrics
from .core.plant.ground import Ground
from .core.plant.touchdown import terrain_figures
from .demo_pool import WORKERS, PoolRun, loaded_machine, pool_line, run_pool
from .runspec import OctopodRun

__all__ = ['GOALS', 'TERRAIN_WALKS', 'TerrainReport', 'TerrainResult', 'bag_feet', 'bag_terrain_figures',
           'goal_verdicts', 'run_plan_ground', 'run_terrain_demo', 'run_terrain_library', 'run_terrain_walk',
           'terrain_jobs', 'terrain_run', 'terrain_walk']

RHO, RING, H = 4.0, 1.0, 0.20  # sphere radius, ring radius of the curve, CG height above the surface [m]
GAINS = DriveGains(kp=30.0, kd=1.0)  # the balance controller's soft drives (docs/octopod-balance.md)
MM, DEG = 1e3, math.degrees(1.0)

TERRAIN_WALKS = {
    'sphere': 'sphere_rho4_latitude_2m_20s',
    'hill': 'hill_gauss0.1_3m_40s',
    'waves': 'waves_0.05sin2x_cosy_3m_40s',
    'bumps': 'line_plane_40s_bumps1cm',
}
"""The four walks: short name → run name (what was asked)."""

GOALS: dict[str, dict[str, float]] = {
    'sphere': {'rms_error': 5, 'max_error': 12, 'max_stance_slip': 2, 'touchdown_error': 1, 'max_heading_error': 1},
    'hill': {'rms_error': 5, 'max_error': 12, 'max_stance_slip': 2, 'touchdown_error': 1, 'no_fall': 1},
    'waves': {'rms_error': 8, 'max_error': 20, 'max_stance_slip': 3, 'touchdown_error': 1, 'no_fall': 1},
    'bumps': {'rms_error': 10, 'max_error': 25, 'max_stance_slip': 3, 'no_fall': 1, 'all_detected': 1},
}
"""The terrain goals (docs/terrain.md) per walk, in mm and degrees; ``no_fall`` and ``all_detected`` are 1 = yes."""
UNITS = {'rms_error': MM, 'max_error': MM, 'max_stance_slip': MM, 'touchdown_error': MM, 'max_heading_error': DEG,
         'no_fall': 1.0, 'all_detected': 1.0}
FLAGS = ('no_fall', 'all_detected')


def terrain_walk(name: str, style: str = 'balanced') -> tuple[WalkConfig, Roughness | None]:
    """The walk ``name`` (a key of :data:`TERRAIN_WALKS`, or the controls ``flat`` and ``circle`` on
    the plane) in gait ``style``, and the unmodelled bumps of its ground.

    Raises:
        KeyError: an unknown name.
    """
    st = gait_style(style)
    gait, timing = st.gait, st.timing
    if name == 'sphere' and style == 'balanced':
        # the plumb-point centring moves the pattern h (n − ẑ/n_z) ≈ 5 cm sideways on this circle's
        # 14.5° lateral tilt: leg 4 out of reach (docs/decisions/terrain-curved-walks.md)
        gait = dataclasses.replace(gait, center='module')
    if name == 'sphere':
        zc = math.sqrt(RHO**2 - RING**2) - RHO
        cg_ring = RING * (RHO + H) / RHO  # the CG path runs h above the curve along the normal
        return WalkConfig(surface=f'sqrt(x**2 + y**2 + (z + {RHO})**2) - {RHO}',
                          curve=circle(RING, center=(0.0, 0.0, zc)), gamma_f=2.0 / cg_ring, duration=20.0,
                          gait=gait, timing=timing), None
    if name in ('hill', 'waves'):
        s = Surface('z - 0.1*exp(-((x - 1.5)**2 + y**2)/(2*0.5**2))' if name == 'hill' else 'z - 0.05*sin(2*x)*cos(y)')
        return WalkConfig(surface=s, curve=on_height_field(s, 'gamma', '0'), gamma_f=3.0, duration=40.0, gait=gait,
                          timing=timing), None
    if name == 'bumps':
        return WalkConfig(gait=gait, timing=timing), Roughness(amplitude=0.01, wavelength=0.3, seed=0)
    if name == 'flat':
        return WalkConfig(gait=gait, timing=timing), None
    if name == 'circle':
        return WalkConfig(curve=circle(RING), gamma_f=2.0 / RING, duration=20.0, gait=gait, timing=timing), None
    msg = f'unknown terrain walk {name!r}: expected one of {[*TERRAIN_WALKS, "flat", "circle"]}'
    raise KeyError(msg)


class TerrainResult(NamedTuple):
    """One walk through the plant: the plan, the plant's ground, the closed-loop run and its figures
    (:func:`~octopod_ros.core.control.loop.balance_metrics` and
    :func:`~octopod_ros.core.plant.touchdown.terrain_figures`, SI units) and the wall time [s]."""

    name: str
    plan: Plan
    ground: Ground
    result: BalanceRun
    figures: dict[str, float]
    wall: float


def surface_height(plan: Plan) -> Callable[[F64], F64]:
    """Signed height above the plan's surface F = 0 of points (..., 3): F/‖∇F‖ (the distance to
    first order; exact on planes and for the sphere's F = distance − ρ)."""
    surface = Surface(plan.config.surface) if isinstance(plan.config.surface, str) else plan.config.surface

    def height(p: F64) -> F64:
        out: F64 = surface.value(p) / np.linalg.norm(surface.gradient(p), axis=-1)
        return out

    return height


def run_terrain_walk(name: str, *, style: str = 'balanced', mu: float = 1.0, ticks: int | None = None
                     ) -> TerrainResult:
    """Plan walk ``name``, build its ground, run it through the plant with the balance controller
    (ground and controller friction ``mu``) for ``ticks`` ticks (default all) and measure it."""
    t0 = time.perf_counter()
    cfg, rough = terrain_walk(name, style)
    plan = plan_walk(cfg)
    ground = plan_ground(plan, roughness=rough)
    model = build_model(default_params())
    res = run_closed_loop(model, plan, balance=BalanceController(model), settings=PlantSettings(friction=mu),
                          gains=GAINS, ground=ground, ticks=ticks, name=TERRAIN_WALKS.get(name, name))
    fig = terrain_figures(res.run, res.feet, surface_height(plan), ground.height)
    figures = {**balance_metrics(res), **fig, 'all_detected': float(fig['missed'] == 0)}
    return TerrainResult(name, plan, ground, res, figures, time.perf_counter() - t0)


def bag_feet(bag_dir: Path | str) -> F64:
    """(N, 8, 3) the measured foot tips of a plant run's bag (``/octopod/contacts`` positions) on the
    tick grid of :func:`~octopod_ros.visuals.plant_figures.load_plant_run`.

    Raises:
        ValueError: not a plant run, or a tick without its contacts message.
    """
    from closed_chain_sim.runtime.bags.bag_arrays import aligned, by_name, grid, messages_by_stamp

    from .topics import CONTACTS, LEG_NAMES, TRACKING_ERROR

    per_topic = messages_by_stamp(bag_dir, (CONTACTS, TRACKING_ERROR))
    t_ns, _ = grid(per_topic, TRACKING_ERROR, Path(bag_dir), 'an octopod plant run')
    feet = aligned(t_ns, {t: by_name(m.name, np.reshape(m.position, (-1, 3)).tolist(), LEG_NAMES,
                                     where=f'{bag_dir} {CONTACTS} t = {t} ns')
                          for t, m in per_topic[CONTACTS].items()}, (8, 3))
    if feet.shape[0] != t_ns.size or np.isnan(feet).any():
        msg = f'{bag_dir}: {CONTACTS} lacks ticks of the plant run'
        raise ValueError(msg)
    return np.asarray(feet, dtype=np.float64)


def bag_terrain_figures(bag_dir: Path | str, plan: Plan, ground: Ground) -> dict[str, float]:
    """:func:`~octopod_ros.core.plant.metrics.plant_metrics` and
    :func:`~octopod_ros.core.plant.touchdown.terrain_figures` of a plant run's bag, on ``plan``'s
    surface and the plant's ``ground`` (what :func:`run_terrain_walk` measures in the library)."""
    from .visuals.plant_figures import load_plant_run

    run = load_plant_run(bag_dir)
    fig = terrain_figures(run, bag_feet(bag_dir), surface_height(plan), ground.height)
    return {**plant_metrics(run), **fig, 'all_detected': float(fig['missed'] == 0)}


def goal_verdicts(name: str, figures: dict[str, float]) -> list[tuple[str, float, float, bool]]:
    """(metric, value in mm/deg, bound, met) for every goal of walk ``name``."""
    out = []
    for key, bound in GOALS.get(name, {}).items():
        value = figures[key] * UNITS[key]
        out.append((key, value, bound, value == bound if key in FLAGS else value <= bound))
    return out


def report(tr: TerrainResult) -> str:
    """The lines printed for one walk."""
    m, res = tr.figures, tr.result
    lines = [
        f'{tr.result.run.name}: {tr.ground.describe()}',
        f'  module-1 CG error RMS {m["rms_error"] * MM:.2f} mm, max {m["max_error"] * MM:.2f} mm, final '
        f'{m["final_error"] * MM:.2f} mm; heading max {m["max_heading_error"] * DEG:.2f} deg; roll/pitch (local '
        f'surface) max {m["max_local_tilt"] * DEG:.2f} deg; stance slip max {m["max_stance_slip"] * MM:.2f} mm; '
        f'feet down >= {m["min_feet"]:.0f}; {"no fall" if m["no_fall"] else "FELL"}',
        f'  touchdowns {m["touchdowns"]:.0f}: missed {m["missed"]:.0f}, early {m["early"]:.0f}, late '
        f'{m["late"]:.0f}; touchdown error (tip above F at detection) max {m["touchdown_error"] * MM:.3f} mm; '
        f'rules: early foot-ticks {np.count_nonzero(res.early)}, late {np.count_nonzero(res.late)}, support '
        f'{np.count_nonzero(res.support)}, at the bound {np.count_nonzero(res.bottomed)}; QP relaxed '
        f'{m["relaxed_ticks"]:.0f}, infeasible {m["infeasible_ticks"]:.0f} ticks; controller median '
        f'{m["controller_median"] * 1e3:.2f} ms; wall {tr.wall:.1f} s'
        + (f'; STOPPED: {res.failure}' if res.failure else ''),
        '  goals: ' + ', '.join(f'{k} {v:.3g} {"==" if k in FLAGS else "<="} {b:g} {"ok" if ok else "MISSED"}'
                                for k, v, b, ok in goal_verdicts(tr.name, m)),
    ]
    return '\n'.join(lines)


def run_terrain_library(names: Sequence[str] = tuple(TERRAIN_WALKS)) -> list[TerrainResult]:
    """Run and print the walks ``names`` (default the four of :data:`TERRAIN_WALKS`) in the library loop."""
    out = []
    for name in names:
        tr = run_terrain_walk(name)
        print(report(tr), flush=True)
        out.append(tr)
    return out


# ------------------------------------------------------------------------------ the graph runs
def terrain_run(name: str, output_dir: Path | str | None = None, stop_after: float = 0.0) -> OctopodRun:
    """The run spec of walk ``name`` (:func:`terrain_walk`) as a plant graph with the balance
    controller and the touchdown rules (``stop_after`` > 0: only that many seconds of it)."""
    cfg, rough = terrain_walk(name)
    curve = cfg.curve
    values: dict[str, object] = {
        'surface': ('z' if cfg.surface == WalkConfig().surface
                    else cfg.surface if isinstance(cfg.surface, str) else cfg.surface.expression),
        'curve': (curve if isinstance(curve, tuple) else ('line',) if curve == WalkConfig().curve
                  else (curve.x, curve.y, curve.z)),
        'gamma_f': cfg.gamma_f, 'duration': cfg.duration, 'graph': 'plant', 'controller': 'balance',
        'touchdown': 'sensed'}
    if cfg.gait.center != gait_style('balanced').gait.center:
        values['foot_center'] = cfg.gait.center
    if rough is not None:
        values.update(roughness_amplitude=rough.amplitude, roughness_wavelength=rough.wavelength,
                      roughness_seed=rough.seed)
    if stop_after:
        values['stop_after'] = stop_after
    if output_dir is not None:
        values['output_dir'] = str(output_dir)
    return with_values(OctopodRun(), values)


def run_plan_ground(spec: OctopodRun) -> tuple[Plan, Ground]:
    """The plan and the plant's ground a run's graph builds (its gait and plant nodes' cores)."""
    from closed_chain_sim.sweep.figures import node_core

    from .graph import octopod_graph
    from .nodes.common import plan_of
    from .nodes.plant_node import OctopodPlantNode

    values = {node.name: node.parameters for node in octopod_graph(spec).nodes}
    plant = node_core(OctopodPlantNode.check_parameters, values, OctopodPlantNode.NODE_NAME)
    return plan_of(values['octopod_gait']), plant.model.ground


def bag_report(name: str, bag: Path, figures: dict[str, float], wall: float) -> str:
    """The lines printed for one walk's bag."""
    m = figures
    return '\n'.join([
        f'{bag.name}: module-1 CG error RMS {m["rms_error"] * MM:.2f} mm, max {m["max_error"] * MM:.2f} mm, final '
        f'{m["final_error"] * MM:.2f} mm; heading max {m["max_heading_error"] * DEG:.2f} deg; roll/pitch (local '
        f'surface) max {m["max_local_tilt"] * DEG:.2f} deg; stance slip max {m["max_stance_slip"] * MM:.2f} mm; '
        f'feet down >= {m["min_feet"]:.0f}; {"no fall" if m["no_fall"] else "FELL"}; touchdowns '
        f'{m["touchdowns"]:.0f}: missed {m["missed"]:.0f}, early {m["early"]:.0f}, late {m["late"]:.0f}; touchdown '
        f'error max {m["touchdown_error"] * MM:.3f} mm; wall {wall:.1f} s (from its bag)',
        f'{bag.name}: goals ' + ', '.join(f'{k} {v:.3g} {"==" if k in FLAGS else "<="} {b:g} {"ok" if ok else "MISSED"}'
                                          for k, v, b, ok in goal_verdicts(name, m))])


class TerrainReport:
    """The terrain walks' report, walk by walk as the runs end (:func:`run_terrain_demo`, the octopod
    demo's pool): each walk's lines from its bag beside its goals, its controller's report, its
    plant figures in ``<output_dir>/figures``; the figures kept by run name (:attr:`results`)."""

    def __init__(self, output_dir: Path | str) -> None:
        self.out = Path(output_dir)
        self.results: dict[str, dict[str, float]] = {}
        self.runs: list[PoolRun] = []

    def walk(self, name: str, run: PoolRun) -> None:
        """Report walk ``name`` from its bag (its error first if it stopped)."""
        from .visuals.plant_figures import load_control_report, load_plant_run, write_plant_figures

        self.runs.append(run)
        if run.result is None or not run.result.ok:
            why = run.error if run.result is None else (run.result.outcome_summary() or run.result.failure_summary())
            print(f'{run.spec.run_name()}: the run did not complete: {why}', flush=True)
            if not (run.bag / 'metadata.yaml').exists():
                return
        plan, ground = run_plan_ground(run.spec)
        figures = bag_terrain_figures(run.bag, plan, ground)
        print(bag_report(name, run.bag, figures, run.wall), flush=True)
        report_ = load_control_report(run.bag)
        if report_ is not None:
            print(f'{run.bag.name}: {report_.summary()}', flush=True)
        for path in write_plant_figures(load_plant_run(run.bag), self.out / 'figures'):
            print(path, flush=True)
        self.results[run.spec.run_name()] = figures

    def finish(self) -> None:
        """One line: the walks' wall and CPU time (the CPU over the machine's 2 cores: their wall time on
        an unloaded machine if they keep it busy)."""
        cpu, wall = sum(r.cpu for r in self.runs), sum(r.wall for r in self.runs)
        print(f'terrain demo: {len(self.runs)} walks, {wall:.1f} s of wall in all (load average '
              f'{os.getloadavg()[0]:.1f}); their graphs used {cpu:.1f} s of CPU ({cpu / 2:.1f} s on 2 unloaded cores)',
              flush=True)


def terrain_jobs(report: TerrainReport, names: Sequence[str] = tuple(TERRAIN_WALKS)
                 ) -> list[tuple[OctopodRun, Callable[[PoolRun], None]]]:
    """The run specs of the walks ``names`` (the runner's limits for a loaded machine) with the
    report of each, for :func:`~octopod_ros.demo_pool.run_pool`."""
    return [(loaded_machine(terrain_run(name, report.out)), functools.partial(report.walk, name)) for name in names]


def run_terrain_demo(output_dir: Path | str, names: Sequence[str] = tuple(TERRAIN_WALKS),
                     workers: int | None = None) -> dict[str, dict[str, float]]:
    """Run the walks ``names`` as plant graphs in one pool (module docstring), report each from its
    bag as it ends, write its plant figures into ``<output_dir>/figures``; returns the figures by
    run name. (The octopod demo puts these runs in its own pool: :func:`octopod_ros.demo.run_demo`.)"""
    report = TerrainReport(output_dir)
    jobs = terrain_jobs(report, names)
    t0 = time.perf_counter()
    n = WORKERS if workers is None else workers
    runs = run_pool([spec for spec, _ in jobs], [rep for _, rep in jobs], workers=n,
                    progress=lambda line: print(line, flush=True))
    print(pool_line(runs, time.perf_counter() - t0, n), flush=True)
    report.finish()
    return report.results


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m octopod_ros.terrain_demo [--library] [--output-dir D] [WALK...]``."""
    import argparse

    parser = argparse.ArgumentParser(prog='octopod_ros.terrain_demo', description=__doc__.split('\n')[0])
    parser.add_argument('walks', nargs='*', help=f'walks to run, of {list(TERRAIN_WALKS)} (default all four)')
    parser.add_argument('--library', action='store_true', help='the library closed loop instead of the graphs')
    parser.add_argument('--output-dir', type=Path, default=Path('output/octopod'), help='where the bags go')
    args = parser.parse_args(argv)
    names = args.walks or list(TERRAIN_WALKS)
    unknown = [n for n in names if n not in TERRAIN_WALKS]
    if unknown:
        parser.error(f'unknown walks {unknown}: expected some of {list(TERRAIN_WALKS)}')  # exit 2
    if args.library:
        run_terrain_library(names)
    else:
        run_terrain_demo(args.output_dir, names)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

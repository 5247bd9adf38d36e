"""The octopod demo: the thesis walk (3 m straight line on the plane z = 0 in 40 s, 100 Hz) run
as a ROS graph on sim time — trajectory + gait -> IK -> dynamics — recorded to
``output/octopod/<run-name>/``, with a one-line summary of the torques and the foot forces and the
thesis figures of the walk (:mod:`octopod_ros.visuals.figures`) in ``output/octopod/figures/`` and an
animation of each run (rendered from its bag in a worker process) in ``output/octopod/animations/``.

The runs: the thesis' own computation, without a plant (``line_plane_40s_dynamic``: trajectory + gait
-> IK -> dynamics with the minimum-norm distribution; the thesis figures are drawn from it). Then the
same walk runs twice through the plant: with the thesis' minimum-norm force distribution
(``..._dynamic_plant_closed_loop``: the baseline the balance controller is compared with) and with
the contact QP (``..._dynamic_contact_qp_plant_closed_loop``:
no stance foot pulls, friction μ = 1.0), each executed by the MuJoCo plant with the same drives
(feedforward + joint PD, the same gains), and the demo prints, for each, the ticks with a pulling
foot and the ticks the contact conditions cannot be met, draws both side by side
(``figures/force_distribution.png``), and reports the plant's tracking of both; then the plant runs
of :mod:`octopod_ros.plant_demo` (the balance controller, the default of plant runs, on the
thesis path at μ = 1 and 0.6, two slopes, a push and a payload; and the feedforward alone), a
short run driven by body-velocity commands (:mod:`octopod_ros.live_demo`: an arc, then rest, its
goals measured on the bag), and the four curved and rough walks of :mod:`octopod_ros.terrain_demo`
(the whole walks, whatever ``duration``). All of them run in one pool of worker processes, two
at once (:mod:`octopod_ros.demo_pool`), each reported as it ends in a fixed order (:func:`run_demo`).

The default is the thesis walk itself (20–40 s of wall time per run on a 2-core machine); a shorter
``duration`` walks ``3 m · duration / 40 s`` of the same line with the same speed profile and gait.

Usage: ``python -m octopod_ros.demo [duration] [static|dynamic]``.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.graph.robot_graph import node_values
from closed_chain_sim.runtime.runner import RunResult, run_spec
from closed_chain_sim.spec.execution import Output
from closed_chain_sim.visuals.animation import AnimationWorker

from .core import default_params, walk_kinematics
from .core.dynamics.contact_qp import DEFAULT_MU
from .demo_pool import WORKERS, PoolRun, loaded_machine, pool_line, run_pool
from .live_demo import live_demo_job, report_live
from .nodes.common import plan_of
from .plant_demo import PlantReport, plant_jobs
from .runspec import OctopodController, OctopodDynamics, OctopodGraph, OctopodRun, WalkPlan
from .terrain_demo import TerrainReport, terrain_jobs
from .topics import DYNAMICS, TORQUE_COMMAND
from .visuals.animation import write_animation
from .visuals.distribution import ContactCounts, contact_counts, distribution_figure
from .visuals.figures import load_walk, write_figures

ACTUATOR_TYPES = ('theta2', 'theta6', 'theta19')  # tau (8, 3) columns τ1, τ2, τ3 (Silva Rico 2009, §3.3)
THESIS_DURATION, THESIS_LENGTH = 40.0, 3.0
DEFAULT_DURATION = 40.0
DISTRIBUTIONS = ('min_norm', 'contact_qp')  # the demo's runs, the thesis first
#: the terrain walks in the demo's pool: the bumps walk first (the balance runs' plan: a worker that ran
#: one of them still holds its required-mu table), the 20 s sphere walk last
TERRAIN_ORDER = ('bumps', 'hill', 'waves', 'sphere')


def demo_run(duration: float = DEFAULT_DURATION, mode: str = 'dynamic', force_distribution: str = 'min_norm',
             graph: str = 'plant', output_dir: Path | str | None = None) -> OctopodRun:
    """The thesis line at thesis speed over ``duration`` seconds (40 s: the thesis walk); with
    ``graph = 'plant'`` the thesis gait executed by the plant with the baseline drives, feedforward +
    joint PD (the plant's default gains; the balance controller's runs are
    :mod:`octopod_ros.plant_demo`'s), with ``'dynamics'`` the thesis' computation alone (no plant)."""
    plant = graph == 'plant'
    return OctopodRun(plan=WalkPlan(duration=duration, gamma_f=THESIS_LENGTH * duration / THESIS_DURATION),
                      dynamics=OctopodDynamics(mode=mode, force_distribution=force_distribution),
                      graph=OctopodGraph(graph=graph),
                      controller=OctopodController(controller='closed_loop' if plant else 'balance'),
                      output=Output(output_dir=None if output_dir is None else str(output_dir)))


def summarise(result: RunResult, run: OctopodRun) -> dict[str, float]:
    """Peak |τ| per actuator type [N·m]; max |Σ F07 − W ẑ| [N] (W the total weight; in the dynamic
    mode this is the inertial force Σ m a_G) and max |Σ F07 − W ẑ − Σ m a_G| (linear-momentum
    balance of the recorded forces, Σ m a_G from the batch body kinematics of the same plan)."""
    tau = np.array([r.msg.effort for r in read_bag(result.bag, [TORQUE_COMMAND])]).reshape(-1, 8, 3)
    f07 = np.array([np.reshape(r.msg.reaction_force, (-1, 3))[:8] for r in read_bag(result.bag, [DYNAMICS])])
    p = default_params()
    weight = p.total_mass * p.g
    net = f07.sum(axis=1) - np.array([0.0, 0.0, weight])
    kin = walk_kinematics(p, plan_of(node_values(run)))
    ma = (p.module_mass()[:, None] * kin.a_Gm).sum(axis=-2) + (p.geom.m[..., None] * kin.a_G).sum(axis=(-3, -2))
    dynamic = run.dynamics.mode == 'dynamic'
    out = {f'peak_tau_{name}': float(np.abs(tau[:, :, j]).max()) for j, name in enumerate(ACTUATOR_TYPES)}
    out.update(weight=weight, max_sum_F07_minus_W=float(np.linalg.norm(net, axis=-1).max()),
               max_momentum_error=float(np.linalg.norm(net - (ma if dynamic else 0.0), axis=-1).max()))
    return out


def report_walk(result: RunResult, run: OctopodRun, animations: AnimationWorker | None = None) -> None:
    """Print a walk's summary lines (its run's, and :func:`summarise`'s) and queue its animation on
    ``animations`` (rendered from the bag while the demo goes on)."""
    print(result.summary(), flush=True)
    if animations is not None:
        out = Path(run.output.output_dir or result.bag.parent)
        animations.submit(write_animation, result.bag, out / 'animations' / f'{result.bag.name}.gif')
    s = summarise(result, run)
    print(f"{result.bag.name}: peak |tau| theta2 {s['peak_tau_theta2']:.4g} N m, theta6 "
          f"{s['peak_tau_theta6']:.4g} N m, theta19 {s['peak_tau_theta19']:.4g} N m; "
          f"max |sum F07 - W| = {s['max_sum_F07_minus_W']:.4g} N (W = {s['weight']:.4g} N, {run.dynamics.mode}), "
          f"momentum balance error {s['max_momentum_error']:.2g} N; wall {result.wall_time:.1f} s", flush=True)


def run_walk(output_dir: Path | str, duration: float, mode: str, force_distribution: str,
             animations: AnimationWorker | None = None, graph_kind: str = 'plant') -> RunResult:
    """Run one walk as a graph in this process (``graph_kind``: ``'plant'`` or ``'dynamics'``) and
    print its summary (:func:`report_walk`)."""
    run = demo_run(duration, mode, force_distribution, graph_kind, output_dir)
    result = run_spec(run, overwrite=True,  # reruns replace the demo's own bag
                      progress=lambda line: print(line, flush=True))
    report_walk(result, run, animations)
    return result


def format_counts(name: str, c: ContactCounts) -> str:
    """The demo's contact line of one run."""
    return (f'{name}: force distribution {c.distribution}: {c.pulling_ticks} of {c.ticks} ticks with a pulling '
            f'stance foot (min F07,z {c.min_normal:.3g} N); {c.violation_ticks} ticks outside the contact '
            f'conditions (mu = {DEFAULT_MU:g}; largest violation {c.max_violation:.3g} N)')


class DemoReport:
    """The reports of the thesis run and the two baseline plant runs (the module docstring), as
    their runs end: each walk's lines; once both baselines are in, their contact lines, the
    side-by-side figure of both and their plant reports (:class:`~octopod_ros.plant_demo.PlantReport`)."""

    def __init__(self, output_dir: Path | str, animations: AnimationWorker | None, plant: PlantReport) -> None:
        self.figures = Path(output_dir) / 'figures'
        self.animations, self.plant = animations, plant
        self.closed: dict[str, tuple[RunResult, OctopodRun]] = {}
        self.results: list[RunResult] = []

    def _finished(self, run: PoolRun) -> RunResult | None:
        """The run's result, kept for the demo's summary (None if it stopped: said so)."""
        result = run.finished()
        if result is not None:
            self.results.append(result)
        return result

    def thesis(self, run: PoolRun) -> None:
        """The thesis' computation: its lines and the thesis figures of the walk."""
        result = self._finished(run)
        if result is None:
            return
        report_walk(result, run.spec, self.animations)
        for path in write_figures(load_walk(result.bag), self.figures):
            print(path, flush=True)

    def closed_loop(self, run: PoolRun) -> None:
        """A baseline plant run; after the last of :data:`DISTRIBUTIONS`, the comparison of both."""
        result = self._finished(run)
        if result is None:
            return
        report_walk(result, run.spec, self.animations)
        self.closed[run.spec.dynamics.force_distribution] = (result, run.spec)
        if set(self.closed) != set(DISTRIBUTIONS):
            return
        compared = []
        for distribution in DISTRIBUTIONS:
            result, _ = self.closed[distribution]
            walk = load_walk(result.bag)
            counts = contact_counts(walk, result.bag)
            print(format_counts(result.bag.name, counts), flush=True)
            compared.append((walk, counts))
        self.figures.mkdir(parents=True, exist_ok=True)
        print(distribution_figure(compared, self.figures / 'force_distribution.png'), flush=True)
        for distribution in DISTRIBUTIONS:
            self.plant.closed_loop(*self.closed[distribution])


def demo_jobs(output_dir: Path | str, duration: float = DEFAULT_DURATION, mode: str = 'dynamic',
              animations: AnimationWorker | None = None
              ) -> tuple[list[tuple[OctopodRun, Callable[[PoolRun], None]]], PlantReport, TerrainReport]:
    """The demo's graph runs in the order :func:`run_demo` starts and reports them (each spec with the
    runner's limits for a loaded machine, and its report), and the plant and terrain reports they
    feed (whose ``finish`` comes after the last run). Writes the scripted-command run's script."""
    out = Path(output_dir)
    plant = PlantReport(out, animations)
    demo = DemoReport(out, animations, plant)
    terrain = TerrainReport(out)
    live_spec, script, script_path = live_demo_job(out)
    jobs: list[tuple[OctopodRun, Callable[[PoolRun], None]]] = [
        (loaded_machine(demo_run(duration, mode, d, 'plant', out)), demo.closed_loop) for d in reversed(DISTRIBUTIONS)]
    jobs += plant_jobs(plant, duration)
    jobs += terrain_jobs(terrain, TERRAIN_ORDER)
    jobs.append((loaded_machine(demo_run(duration, mode, 'min_norm', 'dynamics', out)), demo.thesis))

    def live(run: PoolRun) -> None:
        result = run.finished()
        if result is not None:
            report_live(result, script, script_path, live_spec)

    jobs.append((loaded_machine(live_spec), live))
    return jobs, plant, terrain


def run_demo(output_dir: Path | str = 'output/octopod', duration: float = DEFAULT_DURATION,
             mode: str = 'dynamic', workers: int = WORKERS) -> list[RunResult]:
    """Run every graph of the demo in one pool of ``workers`` processes
    (:func:`~octopod_ros.demo_pool.run_pool`; docs/decisions/octopod-demo-pool.md) and report each
    as it ends, in a fixed order (the longest runs first, so the pool ends with short ones):

    1. the two baseline plant runs (:data:`DISTRIBUTIONS`, contact QP first): one summary line
       each; then one contact line per run, the side-by-side figure of both
       (``<output_dir>/figures/force_distribution.png``) and their plant reports;
    2. the balance controller's runs and the open loop (:mod:`octopod_ros.plant_demo`);
    3. the four terrain walks (:mod:`octopod_ros.terrain_demo`, the whole walks, whatever ``duration``;
       in the order of :data:`TERRAIN_ORDER`);
    4. the thesis walk without a plant (its summary line, the thesis figures);
    5. the scripted-command run (:mod:`octopod_ros.live_demo`);

    then the tracking errors of every plant run side by side, the comparison of the baseline with
    the balance controller, the pool's wall and CPU time, and the animations' paths (one GIF per
    run queued: the thesis run, both baselines, the push, the open loop; rendered in a worker
    process while the runs go on). The plant runs' animations show the measured robot (the plant
    graph's visuals, ``source = measured``), the thesis run's the plan.
    """
    animations = AnimationWorker()
    jobs, plant, terrain = demo_jobs(output_dir, duration, mode, animations)
    t0 = time.perf_counter()
    runs = run_pool([spec for spec, _ in jobs], [report for _, report in jobs], workers=workers,
                    progress=lambda line: print(line, flush=True))
    wall = time.perf_counter() - t0
    plant.finish()
    terrain.finish()
    print(pool_line(runs, wall, workers), flush=True)
    for path in animations.wait():
        print(path, flush=True)
    return [r.result for r in runs if r.result is not None]


if __name__ == '__main__':
    args = sys.argv[1:]
    run_demo(duration=float(args[0]) if args else DEFAULT_DURATION, mode=args[1] if len(args) > 1 else 'dynamic')

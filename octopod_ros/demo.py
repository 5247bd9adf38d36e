"""The octopod demo: the thesis walk (3 m straight line on the plane z = 0 in 40 s, 100 Hz) run
as a ROS graph on sim time — trajectory + gait -> IK -> dynamics — recorded to
``output/octopod/<run-name>/``, with a one-line summary of the torques and the foot forces and the
thesis figures of the walk (:mod:`octopod_ros.visuals.figures`) in ``output/octopod/figures/`` and an
animation of each run (rendered from its bag in a worker process) in ``output/octopod/animations/``.

First the thesis' own computation, without a plant (``line_plane_40s_dynamic``: trajectory + gait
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
(the whole walks, whatever ``duration``).

The default is the thesis walk itself (20–40 s of wall time per run on a 2-core machine); a shorter
``duration`` walks ``3 m · duration / 40 s`` of the same line with the same speed profile and gait.

Usage: ``python -m octopod_ros.demo [duration] [static|dynamic]``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.graph.robot_graph import node_values
from closed_chain_sim.runtime.runner import RunResult, run_spec
from closed_chain_sim.spec.execution import Output
from closed_chain_sim.visuals.animation import AnimationWorker

from .core import default_params, walk_kinematics
from .core.dynamics.contact_qp import DEFAULT_MU
from .live_demo import run_live_demo
from .nodes.common import plan_of
from .plant_demo import run_plant_demo
from .runspec import OctopodController, OctopodDynamics, OctopodGraph, OctopodRun, WalkPlan
from .terrain_demo import run_terrain_demo
from .topics import DYNAMICS, TORQUE_COMMAND
from .visuals.animation import write_animation
from .visuals.distribution import ContactCounts, contact_counts, distribution_figure
from .visuals.figures import load_walk, write_figures

ACTUATOR_TYPES = ('theta2', 'theta6', 'theta19')  # tau (8, 3) columns τ1, τ2, τ3 (Silva Rico 2009, §3.3)
THESIS_DURATION, THESIS_LENGTH = 40.0, 3.0
DEFAULT_DURATION = 40.0
DISTRIBUTIONS = ('min_norm', 'contact_qp')  # the demo's runs, the thesis first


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


def run_walk(output_dir: Path | str, duration: float, mode: str, force_distribution: str,
             animations: AnimationWorker | None = None, graph_kind: str = 'plant') -> RunResult:
    """Run one walk as a graph (``graph_kind``: ``'plant'`` or ``'dynamics'``) and print its summary
    line (see :func:`summarise`); its animation is queued on ``animations`` (rendered from the bag
    while the demo goes on)."""
    run = demo_run(duration, mode, force_distribution, graph_kind, output_dir)
    result = run_spec(run, overwrite=True,  # reruns replace the demo's own bag
                      progress=lambda line: print(line, flush=True))
    print(result.summary(), flush=True)
    if animations is not None:
        animations.submit(write_animation, result.bag, Path(output_dir) / 'animations' / f'{result.bag.name}.gif')
    s = summarise(result, run)
    print(f"{result.bag.name}: peak |tau| theta2 {s['peak_tau_theta2']:.4g} N m, theta6 "
          f"{s['peak_tau_theta6']:.4g} N m, theta19 {s['peak_tau_theta19']:.4g} N m; "
          f"max |sum F07 - W| = {s['max_sum_F07_minus_W']:.4g} N (W = {s['weight']:.4g} N, {mode}), "
          f"momentum balance error {s['max_momentum_error']:.2g} N; wall {result.wall_time:.1f} s", flush=True)
    return result


def format_counts(name: str, c: ContactCounts) -> str:
    """The demo's contact line of one run."""
    return (f'{name}: force distribution {c.distribution}: {c.pulling_ticks} of {c.ticks} ticks with a pulling '
            f'stance foot (min F07,z {c.min_normal:.3g} N); {c.violation_ticks} ticks outside the contact '
            f'conditions (mu = {DEFAULT_MU:g}; largest violation {c.max_violation:.3g} N)')


def run_demo(output_dir: Path | str = 'output/octopod', duration: float = DEFAULT_DURATION,
             mode: str = 'dynamic') -> list[RunResult]:
    """Run the thesis walk without a plant (its summary line, the thesis figures), then once per
    force distribution through the plant (:data:`DISTRIBUTIONS`), print one summary line and
    one contact line per run, write the side-by-side
    figure of both to ``<output_dir>/figures/`` and one animation per run to
    ``<output_dir>/animations/<run-name>.gif`` (printing their paths); then the plant report of
    both (the same gains) and the further plant runs (:func:`~octopod_ros.plant_demo.run_plant_demo`),
    each with its animation too. The plant runs' animations show the measured robot (the plant
    graph's visuals, ``source = measured``), the thesis run's the plan.
    """
    animations = AnimationWorker()
    thesis = run_walk(output_dir, duration, mode, 'min_norm', animations, graph_kind='dynamics')
    results = [run_walk(output_dir, duration, mode, d, animations) for d in DISTRIBUTIONS]
    walks = [(load_walk(r.bag), r) for r in results]
    figures = Path(output_dir) / 'figures'
    paths = write_figures(load_walk(thesis.bag), figures)
    compared = []
    for walk, result in walks:
        counts = contact_counts(walk, result.bag)
        print(format_counts(result.bag.name, counts), flush=True)
        compared.append((walk, counts))
    paths.append(distribution_figure(compared, figures / 'force_distribution.png'))
    for path in paths:
        print(path, flush=True)
    runs = [demo_run(duration, mode, d, output_dir=output_dir) for d in DISTRIBUTIONS]
    results += run_plant_demo(output_dir, duration, list(zip(results, runs, strict=True)), animations)
    results.append(run_live_demo(output_dir))  # driven by body-velocity commands (docs/live.md)
    run_terrain_demo(output_dir)  # the four curved and rough walks as plant graphs (docs/terrain.md)
    for path in animations.wait():
        print(path, flush=True)
    return [thesis, *results]


if __name__ == '__main__':
    args = sys.argv[1:]
    run_demo(duration=float(args[0]) if args else DEFAULT_DURATION, mode=args[1] if len(args) > 1 else 'dynamic')

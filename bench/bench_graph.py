"""The ROS graph against the library for the same work, and the graph's real-time factor
(docs/decisions/speed-graph-goals.md).

Side by side in one run, on this machine:

* **octopod thesis walk** (3 m line, 40 s at 100 Hz, 4,001 ticks, dynamics graph, everything
  recorded): the library pipeline ``plan_walk`` + ``walk_dynamics`` (plan, IK, rates, body
  kinematics, Newton–Euler, minimum norm for all ticks, batch), then the graph through
  :func:`~closed_chain_sim.runtime.runner.run_graph`;
  the octopod walk runs with the visuals node (markers, as every octopod graph ends) and, with
  ``--visuals both``, also without it (the goal was set before the visuals node existed);
* **diamond T2 closed loop** (3 s, joint PD): the library doing the graph's work tick by tick
  (reference samples and IK in batch; per tick the feedforward dynamics, the PD law, one plant step
  and the measured joint state, since the feedback makes the ticks sequential), then the graph;
* **octopod plant** (``--robots octopod_plant``: the thesis walk's first ``--plant-duration`` s
  through the MuJoCo plant, closed loop, as the demo's plant runs): the library plan, IK and
  dynamics in batch and one ``OctopodPlant.step`` per tick, then the plant graph.

Each graph runs in every mode asked (``events``: the nodes in the runner's process on rclpy's
EventsExecutor; ``processes``: one process per node) and with every clock window W asked (W = 1
is strict lockstep). Figures: graph wall time (the whole ``run_graph`` call: start-up, ticks,
drain, bag closed) with its start-up share, the cost ratio graph wall / library wall, and the
real-time factor RTF = sim time / graph wall, and the cost per tick while ticking ((wall −
start-up) / ticks, beside the library's wall / ticks). Goals (docs/decisions/speed-graph-goals.md): octopod wall
<= 8 s (RTF >= 5)
and ratio <= 5; diamond RTF >= 10. The load average is printed beside every figure (2 shared
cores: figures under load are noisy; the coordinator re-measures on a quiet machine).

With ``--max-batch 1 64`` the octopod graphs also run with one core call a tick (``max_batch`` 1:
the nodes as before they solved the queued ticks in batches, docs/decisions/speed-batching-nodes.md; the
same bags).

Run: ``. scripts/env.sh; bash scripts/netns.sh python bench/bench_graph.py``
(``--robots diamond``, ``--modes events``, ``--windows 1 8``, ``--octopod-duration 10`` for less;
``--robots octopod octopod_plant diamond --visuals both --max-batch 1 64`` for everything).
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import os
import shutil
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from closed_chain_sim.runtime.graph.graph import GraphSpec, NodeSpec
from closed_chain_sim.runtime.nodes.env import force_local_dds
from closed_chain_sim.runtime.runner import RunResult, run_graph
from closed_chain_sim.spec.execution import DEFAULT_WINDOW, Execution
from closed_chain_sim.spec.nodes import MAX_BATCH
from diamond_ros.core import (
    APPENDIX_B,
    JointPD,
    dynamics_terms,
    forward_dynamics,
    ik_position,
    ik_velocity,
    inverse_kinematics,
    semi_ellipse,
    step_fast,
)
from diamond_ros.graph import diamond_graph
from diamond_ros.runspec import DEFAULT_GAINS, DiamondRun
from octopod_ros import specs as octopod_specs
from octopod_ros import topics
from octopod_ros.core import ACTUATED_INDEX, WalkConfig, default_params, plan_walk, walk_dynamics, walk_joints
from octopod_ros.core.plant import OctopodPlant, PlantCommand
from octopod_ros.graph import octopod_graph
from octopod_ros.runspec import OctopodRun

GOALS = {'octopod': 'wall <= 8 s (RTF >= 5), graph/library <= 5', 'diamond': 'RTF >= 10',
         'octopod_plant': 'none (the plant alone: <= 2 ms per tick in the library)'}
MODES = ('events', 'processes')


def load() -> str:
    """The 1-minute load average, for the figures beside it."""
    return f'load {os.getloadavg()[0]:.2f}'


def best_time(fn: Callable[[], object], repeat: int) -> float:
    """Best wall time of ``fn()`` over ``repeat`` runs [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def octopod_library(duration: float) -> None:
    """Plan + IK + rates + body kinematics + Newton–Euler + minimum norm for every tick (batch)."""
    plan = plan_walk(WalkConfig(gamma_f=3.0 * duration / 40.0, duration=duration))
    walk_dynamics(default_params(), plan, static=False)


def octopod_plant_library(duration: float) -> None:
    """The plant graph's work: plan, IK, rates and dynamics in batch, then one plant step per tick
    (feedforward + joint PD tracking the IK, the plant graph's closed loop)."""
    p = default_params()
    plan = plan_walk(WalkConfig(gamma_f=3.0 * duration / 40.0, duration=duration))
    tau = walk_dynamics(p, plan, static=False).tau.reshape(plan.n, 24)
    ik, rates = walk_joints(p, plan)
    q, qd = (a[..., ACTUATED_INDEX].reshape(plan.n, 24) for a in (ik.theta, rates.theta_dot))
    plant = OctopodPlant.from_plan(p, plan)
    for k in range(plan.n):
        plant.step(PlantCommand(tau[k], q[k], qd[k]))


def without_visuals(graph: GraphSpec) -> GraphSpec:
    """``graph`` without the visuals node and its topics (markers, robot description)."""
    drawn = {topics.MARKERS, topics.ROBOT_DESCRIPTION}
    return dataclasses.replace(graph, run_name=f'{graph.run_name}_no_visuals',
                               nodes=tuple(n for n in graph.nodes if n.decl != octopod_specs.VISUALS),
                               record_topics=tuple(t for t in graph.record_topics if t not in drawn),
                               latched_topics=tuple(t for t in graph.latched_topics if t not in drawn))


def _batches(node: NodeSpec) -> bool:
    """The node declares ``max_batch``."""
    return MAX_BATCH in node.decl.all_params()


def with_max_batch(graph: GraphSpec, max_batch: int) -> GraphSpec:
    """``graph`` with ``max_batch`` set on every node that batches (1: one core call a tick, as
    before the batching nodes of docs/decisions/speed-batching-nodes.md)."""
    if max_batch == MAX_BATCH.default:
        return graph
    nodes = tuple(dataclasses.replace(n, parameters={**n.parameters, MAX_BATCH.name: max_batch})
                  if _batches(n) else n for n in graph.nodes)
    return dataclasses.replace(graph, run_name=f'{graph.run_name}_max_batch{max_batch}', nodes=nodes)


def diamond_library(duration: float) -> None:
    """The diamond closed-loop graph's work in the library: what each node computes, per tick
    where the feedback makes it sequential."""
    p = APPENDIX_B
    traj = semi_ellipse('T2', 'right_to_left')
    n = round(duration * 100) + 1
    t = np.arange(n, dtype=np.float64) * 0.01
    ref = traj.sample(t)                                  # trajectory node
    inverse_kinematics(p, ref.q, ref.qd, ref.qdd)         # IK node
    ctrl = JointPD(*DEFAULT_GAINS['pd'], p)
    state = np.concatenate((ref.q[0], np.zeros(2)))
    tau = np.zeros(2)
    for k in range(n):
        q, qd = state[:2], state[2:]
        ik = ik_position(p, q)                            # plant: measured joint state
        ik_velocity(p, ik, qd)
        forward_dynamics(p, q, qd, tau)
        if k == n - 1:
            break
        sample = traj.sample(float(t[k]))                 # dynamics node: feedforward + PD
        tau = dynamics_terms(p, sample.q, sample.qd, sample.qdd).tau + ctrl(float(t[k]), q, qd, sample)
        state = step_fast(p, state, tau, 0.01, rtol=1e-10, atol=1e-12)  # plant: one ZOH step (as the plant node)


class TickCpu:
    """CPU seconds of this process and of each node process while the graph ticks (from the first
    ``tick`` progress line to the end); node processes are sampled from ``/proc`` every 0.2 s
    (Linux) up to their end. The busiest process bounds the ticking wall time on a machine with a
    free core per process."""

    def __init__(self, processes: bool) -> None:
        self.hz = os.sysconf('SC_CLK_TCK')
        self.processes = processes
        self.base: dict[int, float] = {}
        self.last: dict[int, float] = {}
        self.names: dict[int, str] = {}
        self.self0 = 0.0
        self.runner = 0.0                  # this process (clock, recorder; in-process: every node)
        self.nodes: dict[str, float] = {}  # node process -> CPU [s]
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._sample, daemon=True)

    def _children(self) -> dict[int, float]:
        out = {}
        for stat in Path('/proc').glob('[0-9]*/stat'):
            try:
                fields = stat.read_text().rsplit(')', 1)[1].split()
                if int(fields[1]) != os.getpid():
                    continue
                pid = int(stat.parent.name)
                out[pid] = (int(fields[11]) + int(fields[12])) / self.hz
                cmd = (stat.parent / 'cmdline').read_bytes().split(b'\0')
                name = next((c.decode().rsplit('.', 1)[-1] for c in cmd if b'nodes.' in c), None)
                if name is not None:
                    self.names.setdefault(pid, name)
            except (OSError, IndexError, ValueError):
                continue  # a process that ended between listing and reading
        return out

    def _sample(self) -> None:
        while not self.stop.wait(0.2):
            self.last.update(self._children())

    def progress(self, line: str) -> None:
        """The runner's progress callback: ticking starts with the first ``tick`` line."""
        if ': tick ' in line and not self.self0:
            self.self0 = time.process_time()
            if self.processes:
                self.base = self._children()
                self.thread.start()

    def __enter__(self) -> TickCpu:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop.set()
        if self.thread.is_alive():
            self.thread.join()
        self.runner = time.process_time() - self.self0
        self.nodes = {self.names.get(pid, '?'): cpu - self.base.get(pid, 0.0) for pid, cpu in self.last.items()}

    def text(self) -> str:
        """``runner 1.2`` and, with node processes, each node's CPU."""
        parts = [f'runner {self.runner:.2f}'] + [f'{n} {c:.2f}' for n, c in sorted(self.nodes.items())]
        return 'ticking CPU [s]: ' + ', '.join(parts)


def run_once(graph: GraphSpec, mode: str, window: int, out: Path, domain_id: int) -> tuple[RunResult, TickCpu]:
    """One graph run in ``mode`` with clock window ``window``, and its CPU while ticking."""
    with TickCpu(mode == 'processes') as cpu:
        execution = Execution(processes=mode == 'processes', domain_id=domain_id, timeout=900.0, window=window)
        result = run_graph(graph, out, execution=execution, overwrite=True, progress=cpu.progress)
    return result, cpu


def compare(name: str, sim: float, library: Callable[[], None], graph: GraphSpec, args: argparse.Namespace,
            out: Path) -> None:
    """Print the library time, then every (mode, window) graph run against it."""
    ticks = round(sim * graph.rate_hz) + 1
    lib = best_time(library, args.repeat)
    print(f'\n{name}: {graph.run_name}, sim {sim:g} s, {ticks} ticks; goal {GOALS[name]}')
    print(f'  library  {lib:7.2f} s  (RTF {sim / lib:6.1f}; {lib / ticks * 1e3:.2f} ms/tick; {load()})')
    graphs = [graph]
    if name.startswith('octopod') and args.visuals == 'both':
        graphs.append(without_visuals(graph))
    for g0 in graphs:
        for mode, window, max_batch in itertools.product(args.modes, args.windows, args.max_batch):
            g = with_max_batch(g0, max_batch)
            r, cpu = run_once(g, mode, window, out, args.domain_id)
            total = r.wall_time
            what = ('' if g0 is graph else ', no visuals node') + (
                f', max_batch {max_batch}' if max_batch != MAX_BATCH.default else '')
            print(f'  graph    {total:7.2f} s  (RTF {sim / total:6.1f}; graph/library {total / lib:5.1f}; '
                  f'{mode}, W = {window}{what}; start-up {r.start_time:.2f} s, then '
                  f'{(total - r.start_time) / ticks * 1e3:.2f} ms/tick; {r.total} messages; {load()})',
                  flush=True)
            print(f'           {cpu.text()}', flush=True)
            shutil.rmtree(r.bag, ignore_errors=True)


def main() -> None:
    """Parse the options and print both robots' figures."""
    force_local_dds()  # before any node: discovery on loopback only
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--robots', nargs='+', default=['octopod', 'diamond'], choices=list(GOALS))
    parser.add_argument('--modes', nargs='+', default=list(MODES), choices=MODES)
    parser.add_argument('--windows', nargs='+', type=int, default=[DEFAULT_WINDOW], metavar='W')
    parser.add_argument('--max-batch', nargs='+', type=int, default=[MAX_BATCH.default], metavar='N',
                        help='max_batch of the batching nodes (1: one core call a tick, the per-tick baseline)')
    parser.add_argument('--octopod-duration', type=float, default=40.0, metavar='S')
    parser.add_argument('--plant-duration', type=float, default=10.0, metavar='S')
    parser.add_argument('--visuals', default='with', choices=['with', 'both'],
                        help='octopod graphs with the visuals node, or with and without it')
    parser.add_argument('--repeat', type=int, default=2, help='library runs (best is shown)')
    parser.add_argument('--domain-id', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '91')))
    args = parser.parse_args()
    print(f'bench_graph: {os.cpu_count()} cores, {load()} at start')
    out = Path(tempfile.mkdtemp(prefix='bench_graph_'))
    try:
        if 'octopod' in args.robots:
            d = args.octopod_duration
            compare('octopod', d, lambda: octopod_library(d),
                    octopod_graph(OctopodRun.of(duration=d, gamma_f=3.0 * d / 40.0)), args, out)
        if 'octopod_plant' in args.robots:
            d = args.plant_duration
            compare('octopod_plant', d, lambda: octopod_plant_library(d),
                    octopod_graph(OctopodRun.of(duration=d, gamma_f=3.0 * d / 40.0, graph='plant')), args, out)
        if 'diamond' in args.robots:
            compare('diamond', 3.0, lambda: diamond_library(3.0), diamond_graph(DiamondRun.of(controller='pd')),
                    args, out)
    finally:
        shutil.rmtree(out, ignore_errors=True)
    print(f'\n{load()} at the end')


if __name__ == '__main__':
    main()

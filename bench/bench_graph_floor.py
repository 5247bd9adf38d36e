"""What the ROS graph costs without its numerics: each robot's graph run as usual, then again with
every core call of its nodes replayed from the first run (the floor under the goals of
docs/decisions/speed-graph-goals.md).

A graph run's core calls (the octopod's IK, rates, body kinematics, Newton–Euler blocks, force
distribution and the visuals' FK; the diamond's IK, dynamics terms, joint PD, plant step, plant
measurement, reference sampling and the visuals' geometry) are recorded in call order, then the
same graph runs again with those functions returning the recorded results: the messages, the
executor, the recorder and the clock do the same work, the numerics cost nothing. Both runs use
``max_batch`` 1 (one core call a tick), so that the calls come in the same order. The in-process
runner, window 32; the figure is ROS's own cost a tick for this message pattern on this machine.

Run: ``. scripts/env.sh; bash scripts/netns.sh python bench/bench_graph_floor.py``
(``--robots diamond``, ``--octopod-duration 10`` for less).
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
from collections import defaultdict
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from bench_graph import load, run_once, with_max_batch  # beside this script

from closed_chain_sim.runtime.graph.graph import GraphSpec
from closed_chain_sim.runtime.nodes.env import force_local_dds
from closed_chain_sim.spec.execution import DEFAULT_WINDOW
from diamond_ros.core import JointPD
from diamond_ros.core.trajectory import SemiEllipse
from diamond_ros.graph import diamond_graph
from diamond_ros.nodes import dynamics_node as d_dyn
from diamond_ros.nodes import ik_node as d_ik
from diamond_ros.nodes import plant_node as d_plant
from diamond_ros.runspec import DiamondRun
from diamond_ros.visuals import node as d_vis
from octopod_ros.graph import octopod_graph
from octopod_ros.nodes import dynamics_node as o_dyn
from octopod_ros.nodes import ik_node as o_ik
from octopod_ros.runspec import OctopodRun
from octopod_ros.visuals import node as o_vis

#: the core calls of each robot's nodes: (module or class, attribute)
CORE_CALLS: dict[str, tuple[tuple[Any, str], ...]] = {
    'octopod': ((o_ik, 'leg_ik'), (o_ik, 'leg_rates_accelerations'), (o_dyn, 'body_kinematics_from_joints'),
                (o_dyn, 'assemble_blocks'), (o_dyn, 'solve_force_distribution'), (o_vis, 'octopod_scene'),
                (o_vis, 'arrow_segments')),
    'diamond': ((d_ik, 'ik_position'), (d_ik, 'ik_velocity'), (d_ik, 'ik_acceleration'), (d_dyn, 'dynamics_terms'),
                (JointPD, '__call__'), (d_plant, 'step'), (d_plant, 'forward_dynamics'), (d_plant, 'ik_position'),
                (d_plant, 'ik_velocity'), (SemiEllipse, 'sample'), (d_vis, 'diamond_scene'),
                (d_vis, 'torque_arrows'), (d_vis, 'arrow_segments')),
}


@contextmanager
def core_calls(calls: tuple[tuple[Any, str], ...], results: dict[tuple[int, str], list[Any]],
               replay: bool) -> Iterator[None]:
    """Record every call's result into ``results`` (in call order), or return them in that order
    (``replay``); the functions are restored afterwards."""
    saved = [(owner, name, owner.__dict__[name]) for owner, name in calls]
    taken: dict[tuple[int, str], int] = defaultdict(int)

    def patched(key: tuple[int, str], fn: Callable[..., Any]) -> Callable[..., Any]:
        def call(*args: Any, **kwargs: Any) -> Any:
            if replay:
                taken[key] += 1
                return results[key][taken[key] - 1]
            out = fn(*args, **kwargs)
            results[key].append(out)
            return out

        return call

    try:
        for owner, name, fn in saved:
            setattr(owner, name, patched((id(owner), name), fn))
        yield
    finally:
        for owner, name, fn in saved:
            setattr(owner, name, fn)


def floor(name: str, graph: GraphSpec, out: Path, domain_id: int) -> None:
    """The graph with its numerics, then with them replayed."""
    graph = with_max_batch(graph, 1)
    ticks = round(graph.duration * graph.rate_hz) + 1
    results: dict[tuple[int, str], list[Any]] = defaultdict(list)
    print(f'\n{name}: {graph.run_name}, {ticks} ticks, W = {DEFAULT_WINDOW}, max_batch 1')
    for replay in (False, True):
        with core_calls(CORE_CALLS[name], results, replay):
            r, _ = run_once(graph, 'events', DEFAULT_WINDOW, out, domain_id)
        per_tick = (r.wall_time - r.start_time) / ticks * 1e3
        what = 'core replayed (ROS alone)' if replay else 'as usual'
        print(f'  graph {what:26s} {r.wall_time:6.2f} s (start-up {r.start_time:.2f} s, then {per_tick:.2f} ms/tick; '
              f'{r.total} messages, {r.total / ticks:.1f} a tick; {load()})', flush=True)
        shutil.rmtree(r.bag, ignore_errors=True)


def main() -> None:
    """Parse the options and print each robot's two runs."""
    force_local_dds()  # before any node: discovery on loopback only
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--robots', nargs='+', default=list(CORE_CALLS), choices=list(CORE_CALLS))
    parser.add_argument('--octopod-duration', type=float, default=40.0, metavar='S')
    parser.add_argument('--domain-id', type=int, default=int(os.environ.get('ROS_DOMAIN_ID', '92')))
    args = parser.parse_args()
    print(f'bench_graph_floor: {os.cpu_count()} cores, {load()} at start')
    out = Path(tempfile.mkdtemp(prefix='bench_graph_floor_'))
    d = args.octopod_duration
    graphs = {'octopod': lambda: octopod_graph(OctopodRun.of(duration=d, gamma_f=3.0 * d / 40.0)),
              'diamond': lambda: diamond_graph(DiamondRun.of(controller='pd'))}
    try:
        for name in args.robots:
            floor(name, graphs[name](), out, args.domain_id)
    finally:
        shutil.rmtree(out, ignore_errors=True)
    print(f'\n{load()} at the end')


if __name__ == '__main__':
    main()

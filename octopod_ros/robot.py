"""The octopod's entry in the suite's robot registry (entry point ``closed_chain_sim.robots``)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from closed_chain_sim.runtime.graph.registry import Robot

from . import specs
from .driven import driven_options
from .graph import octopod_graph
from .runspec import OctopodRun
from .sweep import SWEEP

if TYPE_CHECKING:
    from closed_chain_sim.runtime.runner import RunResult

DEFAULT_DEMO_DURATION = 40.0  # [s] the whole thesis walk
#: ``python -m closed_chain_sim.live --robot octopod``: the plant on flat ground driven by
#: ``/octopod/cmd_vel``, paced at real time, the live server on, for an hour at most (Ctrl-C ends
#: it; the bag of the last live run is replaced: docs/live.md), a process per node (it paces
#: closer to real time than one process: docs/decisions/live-driven-pace.md)
LIVE_OPTIONS = (*driven_options(), '--surface', 'z', '--duration', '3600', '--pace', '1', '--live', '--processes')


def _add_demo_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--octopod-duration', type=float, default=DEFAULT_DEMO_DURATION, metavar='S',
                        help='octopod walk duration [s] (40 = the whole thesis walk; shorter: the same '
                             f'line at the same speed) (default: {DEFAULT_DEMO_DURATION:g})')


def _run_demo(output_dir: Path, args: argparse.Namespace) -> list[RunResult]:
    from .demo import run_demo

    return run_demo(output_dir, args.octopod_duration)


def _urdf() -> str:
    from .visuals.urdf import octopod_urdf

    return octopod_urdf()


ROBOT = Robot(
    name='octopod',
    summary='Octopod walker (Silva Rico 2009): walk plan + wave gait -> IK -> Newton–Euler dynamics '
            '[-> MuJoCo plant]',
    spec=OctopodRun,
    graph_of=octopod_graph,
    nodes=specs.NODES,
    run_demo=_run_demo,
    add_demo_arguments=_add_demo_arguments,
    params_file='octopod_params.yaml',
    urdf=_urdf,
    sweep=SWEEP,
    live=LIVE_OPTIONS,
)

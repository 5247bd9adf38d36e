"""The octopod's entry in the suite's robot registry (entry point ``closed_chain_sim.robots``)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from closed_chain_sim.runtime.registry import Robot

from .graph import add_arguments, graph_of_options


def _add_demo_arguments(parser: argparse.ArgumentParser) -> None:
    from .demo import DEFAULT_DURATION

    parser.add_argument('--octopod-duration', type=float, default=DEFAULT_DURATION,
                        help='octopod walk duration [s] (40 = the whole thesis walk; shorter: the same '
                             'line at the same speed)')


def _run_demo(output_dir: Path, args: argparse.Namespace) -> list[Any]:
    from .demo import run_demo

    return run_demo(output_dir, args.octopod_duration)


def _urdf() -> str:
    from .visuals.urdf import octopod_urdf

    return octopod_urdf()


ROBOT = Robot(
    name='octopod',
    summary='Octopod walker (Silva Rico 2009): walk plan + wave gait -> IK -> Newton–Euler dynamics '
            '[-> MuJoCo plant]',
    add_arguments=add_arguments,
    graph_from_args=graph_of_options,
    run_demo=_run_demo,
    add_demo_arguments=_add_demo_arguments,
    params_file='octopod_params.yaml',
    urdf=_urdf,
)

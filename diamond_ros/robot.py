"""The diamond robot's entry in the suite's robot registry (entry point ``closed_chain_sim.robots``)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from closed_chain_sim.runtime.graph.registry import Robot

from . import specs
from .graph import diamond_graph
from .runspec import DiamondRun
from .sweep import SWEEP

if TYPE_CHECKING:
    from closed_chain_sim.runtime.runner import RunResult


def _run_demo(output_dir: Path, args: argparse.Namespace) -> list[RunResult]:  # noqa: ARG001
    from .demo import run_demo

    return run_demo(output_dir)


def _urdf() -> str:
    from .visuals.urdf import diamond_urdf

    return diamond_urdf()


ROBOT = Robot(
    name='diamond',
    summary='Diamond pick-and-place robot (García Gálvez 2008): semi-ellipse trajectory -> IK -> '
            'dynamics -> simulated plant',
    spec=DiamondRun,
    graph_of=diamond_graph,
    nodes=specs.NODES,
    run_demo=_run_demo,
    params_file='diamond_params.yaml',
    urdf=_urdf,
    sweep=SWEEP,
)

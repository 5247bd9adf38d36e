"""``python -m closed_chain_sim.sweep.graph_child PARENT_PID [run_graph options]``: one ROS graph
of a sweep (``--graph``) in a process of its own, the ``run_graph`` command line
(:func:`closed_chain_sim.runtime.runner.main`) in a process that dies with the sweep worker that
started it (the parent-death signal of :func:`~closed_chain_sim.runtime.nodes.node_main.die_with_parent`),
so a sweep killed at any moment leaves no graph running.
"""

from __future__ import annotations

import sys

from closed_chain_sim.runtime.nodes.node_main import die_with


def main(argv: list[str]) -> int:
    """Arm the parent-death signal, then run ``run_graph`` with ``argv[1:]``."""
    die_with(argv[0])
    from closed_chain_sim.runtime.runner import main as run_graph

    return run_graph(argv[1:])


if __name__ == '__main__':
    raise SystemExit(main(sys.argv[1:]))

"""Run a robot graph to its end (sim clock, nodes, recorder) and the ``run_graph`` command line.

- :func:`run_spec`: a robot's run spec, recorded with the spec beside the bag;
  :func:`run_graph`: a graph described directly; :func:`check_graph`: every parameter, before
  anything is created; :class:`RunResult`: what a run recorded (:mod:`.run`).
- :class:`GraphRun`: one run in flight (:mod:`.graph_run`).
- :func:`main`: ``run_graph <robot> [options]`` / ``run_graph --from-bag <bag>`` (:mod:`.cli`;
  ``python -m closed_chain_sim.runtime.runner``).
"""

from .cli import EXIT_FAILED, EXIT_FAILED_TICKS, EXIT_OK, EXIT_USAGE, main, parse_command
from .graph_run import GraphRun, GraphStalledError, Interrupted, RunResult
from .run import check_graph, run_graph, run_spec

__all__ = ['EXIT_FAILED', 'EXIT_FAILED_TICKS', 'EXIT_OK', 'EXIT_USAGE', 'GraphRun', 'GraphStalledError',
           'Interrupted', 'RunResult', 'check_graph', 'main', 'parse_command', 'run_graph', 'run_spec']

"""Run a graph to its end: check everything, start the nodes, the sim clock and the recorder,
tick, close the bag, and say what was recorded.

:func:`run_spec` runs a robot's run spec (the graph of the spec, executed and recorded as the spec
says, the spec written into the bag as ``run_spec.yaml``); :func:`run_graph` runs a graph
described directly. Exit codes of the command line (:mod:`.cli`,
docs/decisions/reliability-exit-codes.md): 0 done, 2 user error, 3 done with failed ticks, 1
internal failure, 128 + signal when interrupted.
"""

from __future__ import annotations

import re
import shutil
from collections.abc import Callable
from pathlib import Path

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.validate import check_choice
from closed_chain_sim.spec.execution import STORAGES, Execution
from closed_chain_sim.spec.files import spec_text
from closed_chain_sim.spec.run import RunSpec, changed, fields_of

from ..bags.output import OutputPathError, check_output
from ..clock.ticks import period_ns, tick_count
from ..graph.graph import GraphSpec
from ..graph.registry import robot
from ..nodes.env import ensure_local_dds
from ..nodes.node_main import StopSignals
from .graph_run import GraphRun, GraphStalledError, Interrupted, RunResult
from .isolation import DomainBusyError, probe_domain, run_domain

__all__ = ['GraphStalledError', 'Interrupted', 'OutputPathError', 'RunResult', 'check_graph', 'check_spec', 'run_graph',
           'run_spec']


def check_graph(graph: GraphSpec) -> None:
    """Validate every parameter of a run without creating anything (nodes, files, processes):
    each node's parameters and core (its ``build_core``) and the tick grid (the execution
    options are checked by their section).

    Raises:
        ParameterError (a ValueError): naming the parameter and its bound.
    """
    for spec in graph.nodes:
        spec.node_class().check_parameters(spec.parameters)  # type: ignore[attr-defined]  # a SimNode
    tick_count(graph.duration, period_ns(graph.rate_hz))


def check_spec(spec: RunSpec, graph: GraphSpec) -> None:
    """:func:`check_graph` of ``spec``'s graph; a node that refuses its parameters is named with
    the options of the run that reach it and differ from their defaults (what the user typed).

    Raises:
        ParameterError: e.g. ``--internal-rate-hz = 10 Hz is too low: ... valid range:
            --internal-rate-hz >= 500 Hz ... (the options given to octopod_plant: --internal-rate-hz 10.0)``:
            the node parameters set by an option are named by that option.
    """
    given = changed(spec)
    for node in graph.nodes:
        try:
            node.node_class().check_parameters(node.parameters)  # type: ignore[attr-defined]  # a SimNode
        except ParameterError as err:
            reaching = [f for f in fields_of(type(spec)) if f.name in given and f.name in node.decl.param_names()]
            if not reaching:
                raise
            text = str(err)
            for f in reaching:  # the parameters the user set by an option are named by that option
                text = re.sub(rf'\b{re.escape(f.name)}\b', f.info.flag, text)
            options = [f'{f.info.flag} {_text(given[f.name])}' for f in reaching]
            msg = f'{text} (the options given to {node.name}: {", ".join(options)})'
            raise ParameterError(msg) from err
    tick_count(graph.duration, period_ns(graph.rate_hz))


def check_process_nodes(graph: GraphSpec, execution: Execution) -> None:
    """Every name of ``execution.process_nodes`` is a node of ``graph``.

    Raises:
        ParameterError: naming ``--process-nodes``, the unknown names and the graph's nodes.
    """
    names = [spec.name for spec in graph.nodes]
    unknown = [n for n in execution.process_nodes if n and n not in names]
    if unknown:
        msg = f'--process-nodes {" ".join(unknown)}: not a node of this graph; its nodes: {", ".join(names)}'
        raise ParameterError(msg)


def _layout(graph: GraphSpec, execution: Execution) -> str:
    """' (one process each)', ' (octopod_visuals in a process of its own)' or ''."""
    if execution.processes:
        return ' (one process each)'
    own = [spec.name for spec in graph.nodes if execution.own_process(spec.name)]
    return f' ({", ".join(own)} in a process of its own)' if own else ''


def _text(value: object) -> str:
    return ' '.join(map(str, value)) if isinstance(value, tuple) else str(value)


def run_spec(spec: RunSpec, *, overwrite: bool = False, progress: Callable[[str], None] | None = None) -> RunResult:
    """Run ``spec``: its robot's graph of it, executed as ``spec.execution`` says, recorded to
    ``spec.bag_path()`` with the spec beside the bag (``run_spec.yaml``: ``run_graph --from-bag``
    re-runs it). Every parameter is checked first (:func:`check_spec`).

    Raises:
        as :func:`run_graph`.
    """
    graph = robot(spec.ROBOT).graph_of(spec)
    output = spec.output
    return run_graph(graph, spec.bag_path().parent, execution=spec.execution, storage=output.storage,
                     overwrite=overwrite, progress=progress, spec=spec_text(spec),
                     check=lambda g: check_spec(spec, g), split=(output.max_bag_size, output.max_bag_duration))


def run_graph(graph: GraphSpec, output_dir: Path | str, *, execution: Execution | None = None, storage: str = 'mcap',
              overwrite: bool = False, progress: Callable[[str], None] | None = None, spec: str = '',
              check: Callable[[GraphSpec], None] = check_graph, split: tuple[int, float] = (0, 0.0)) -> RunResult:
    """Run ``graph`` to its end and return what was recorded (failed ticks included: see
    :attr:`RunResult.failures`).

    Every parameter is checked first (:func:`check_graph`), then the output path
    (:mod:`closed_chain_sim.runtime.bags.output`): nothing on disk is touched before both pass, and an
    existing bag at ``<output_dir>/<run_name>`` is replaced only with ``overwrite``.

    In-process nodes start without their parameter services unless ``execution.parameter_services``:
    the parameters are fixed for a run, and rclpy rebuilds its wait set over every entity of every
    node at each callback, so six services per node cost wall time (separate processes keep them,
    for ``ros2 param``). Node processes run in a session of their own and die with the runner
    (parent-death signal), whatever stops it.

    Args:
        execution: how to run it (processes, executor, window, timeouts, observers, domain);
            the recorded payloads are the same for every window (docs/decisions/runtime-lockstep-window.md).
        storage: the bag's storage plugin.
        overwrite: replace an existing bag of the same run.
        spec: the run spec's YAML text, written beside the bag (``run_spec.yaml``); '' for none.
        check: the check of every parameter before anything is created (:func:`check_spec` for
            a run spec's graph).
        split: MCAP: a new bag file once the current one holds this many bytes or spans this many
            sim seconds (0: no bound; ``--max-bag-size``, ``--max-bag-duration``).

    The run holds a ROS domain of its own (:mod:`.isolation`): a free id of
    ``execution.domain_pool`` leased for the run unless ``execution.domain_id`` forces one, which is
    refused if another graph publishes there (docs/decisions/reliability-run-isolation.md).

    Raises:
        ParameterError / ValueError: a bad parameter (before anything is created); DomainBusyError:
            the forced domain carries another graph.
        OutputPathError: the output path cannot take the bag (before anything is created).
        GraphStalledError: a tick stalled (the bag so far is closed).
        TimeoutError: the graph did not start within ``execution.startup_timeout`` wall seconds
            (the message names what discovery never delivered) or did not finish within
            ``execution.timeout``.
        RuntimeError: a node process exited early.
        Interrupted (a KeyboardInterrupt): SIGINT or SIGTERM; the bag so far is closed.
    """
    execution = execution or Execution()
    check(graph)
    check_process_nodes(graph, execution)
    check_choice('storage', storage, STORAGES)
    bag = Path(output_dir) / graph.run_name
    check_output(bag, overwrite=overwrite)
    ensure_local_dds()
    with StopSignals() as stop, run_domain(execution, timeout=execution.startup_timeout) as domain:
        if progress:
            progress(f'[run] {graph.run_name}: starting {len(graph.nodes)} nodes'
                     f'{_layout(graph, execution)} on {domain.describe()}, bag {bag}')
        if stop.signum is not None:
            raise Interrupted(stop.signum)
        run = GraphRun(graph, bag, stop, execution, domain)
        started = False
        try:
            if domain.probe:  # before anything is created: a refused run touches nothing
                # the graph's inputs (velocity commands) are published from outside by design
                probe_domain(run.ctx, domain, [t for t in graph.record_topics if t not in graph.inputs])
            started = True
            run.start(storage, spec, split)
            run.wait_ready(progress)
            run.run(progress)
            result = run.finish()
        except DomainBusyError:
            run.close()
            if started:  # seen only during start-up: the bag begun is this run's alone
                shutil.rmtree(bag, ignore_errors=True)
            raise
        finally:
            run.close()
        if stop.signum is not None:  # arrived while the finished run was being closed
            raise Interrupted(stop.signum)
    return result

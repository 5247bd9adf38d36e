"""Runner: start a whole graph (robot nodes + sim clock + recorder) on sim time, run it to the
end, close the bag and print a one-line summary.

The robot nodes run in this process under a ``MultiThreadedExecutor`` (default) or each in a
process of its own (``--processes``); the clock and the recorder always run here, so the runner
sees the end of the run and the recorded counts.  Usage::

    python -m closed_chain_sim.runtime.runner diamond --set T2 --direction right_to_left
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from closed_chain_sim.core.errors import ClosedChainError

from .env import ensure_local_dds
from .graph import GraphSpec, NodeSpec
from .registry import RegistryError, robot_command_parser


@dataclass
class RunResult:
    """What a run produced."""

    bag: Path
    counts: dict[str, int]        # recorded messages per topic
    published: dict[str, int]     # published messages per topic (in-process nodes only)
    sim_duration: float
    wall_time: float
    ticks: int
    errors: int                   # error reports of the robot nodes (in-process only)

    @property
    def total(self) -> int:
        """Messages recorded in all."""
        return sum(self.counts.values())

    def summary(self) -> str:
        """One line: sim duration, wall time, messages recorded, bag path."""
        return (f'{self.bag.name}: sim {self.sim_duration:.3f} s ({self.ticks} ticks), '
                f'wall {self.wall_time:.2f} s, {self.total} messages recorded, bag {self.bag}')


def _prepare_output(bag: Path) -> None:
    """Remove an earlier bag of the same run (only if it is a bag), so reruns are idempotent."""
    if bag.exists():
        if not (bag / 'metadata.yaml').exists() and any(bag.iterdir()):
            msg = f'{bag} exists and is not a bag: not overwriting'
            raise FileExistsError(msg)
        shutil.rmtree(bag)
    bag.parent.mkdir(parents=True, exist_ok=True)


def _spawn(spec: NodeSpec, workdir: Path, index: int, domain_id: int | None) -> subprocess.Popen:
    cls = spec.node_class()
    params_file = workdir / f'params_{index}.yaml'
    node_name = cls.NODE_NAME
    params = {'use_sim_time': True, **spec.parameters}
    params_file.write_text(yaml.safe_dump({f'/{node_name}': {'ros__parameters': params}}))
    cmd = [sys.executable, '-m', spec.module, '--ros-args', '--params-file', str(params_file)]
    env = os.environ.copy()
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(domain_id)
    return subprocess.Popen(cmd, env=env)


def run_graph(graph: GraphSpec, output_dir: Path | str, *, processes: bool = False,
              storage: str = 'mcap', domain_id: int | None = None, timeout: float = 600.0,
              threads: int = 1, parameter_services: bool = False, executor_kind: str = 'events',
              startup_timeout: float = 120.0,
              progress: Callable[[str], None] | None = None) -> RunResult:
    """Run ``graph`` to its end and return what was recorded.

    In-process nodes start without their parameter services unless ``parameter_services``: the
    parameters are fixed for a run, and rclpy rebuilds its wait set over every entity of every
    node at each callback, so six services per node cost wall time (separate processes keep them,
    for ``ros2 param``).

    Raises:
        ClosedChainError / ValueError: a node refused its parameters (nothing is left running).
        TimeoutError: the graph did not start within ``startup_timeout`` wall seconds (discovery
            never completed: the message names what is missing) or did not finish within ``timeout``.
    """
    import rclpy
    from rclpy.context import Context
    from rclpy.parameter import Parameter

    from .clock_node import SimClockNode
    from .recorder_node import BagRecorderNode

    ensure_local_dds()
    bag = Path(output_dir) / graph.run_name
    _prepare_output(bag)
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    nodes: list[Any] = []              # the robot's nodes (in-process mode)
    infra: list[Any] = []              # recorder and clock: destroyed with the robot's nodes
    children: list[subprocess.Popen] = []
    workdir = Path(tempfile.mkdtemp(prefix='ccs_run_'))
    executor = _make_executor(executor_kind, threads, ctx)
    wall0 = time.monotonic()
    try:
        for spec in graph.nodes:   # refuse bad parameters here, before starting anything
            spec.node_class().check_parameters(spec.parameters)
        if processes:
            children = [_spawn(spec, workdir, i, domain_id) for i, spec in enumerate(graph.nodes)]
        else:
            for spec in graph.nodes:
                overrides = [Parameter(k, value=v) for k, v in spec.parameters.items()]
                nodes.append(spec.node_class()(context=ctx, parameter_overrides=overrides,
                                               start_parameter_services=parameter_services))
        recorder = BagRecorderNode(context=ctx, start_parameter_services=parameter_services, parameter_overrides=[
            Parameter('output', value=str(bag)), Parameter('storage', value=storage),
            Parameter('topics', value=[*graph.record_topics, '/diagnostics'])])
        infra.append(recorder)
        clock = SimClockNode(context=ctx, start_parameter_services=parameter_services, parameter_overrides=[
            Parameter('rate_hz', value=float(graph.rate_hz)),
            Parameter('duration', value=float(graph.duration)),
            Parameter('lockstep', value=True),
            Parameter('lockstep_topics', value=list(graph.lockstep_topics)),
            Parameter('wait_for_subscribers', value=1 + len(graph.nodes))])
        clock.hold = True  # released once the recorder listens to every graph topic
        infra.append(clock)
        for node in [*nodes, *infra]:
            executor.add_node(node)
        # The multi-threaded executor spins in a thread of its own (its spin_once from this thread
        # busy-waits on its pool); the others are stepped here, between supervision checks.
        spinner = threading.Thread(target=executor.spin, daemon=True) if executor_kind == 'multi' else None
        if spinner is not None:
            spinner.start()

        def step() -> None:
            if spinner is None:
                executor.spin_once(timeout_sec=0.01)
            _supervise(children, wall0, timeout, sleep=spinner is not None)

        last_report = time.monotonic()
        # Hold the clock until the recorder listens to every graph topic.
        while set(graph.record_topics) - recorder.subscribed():  # /diagnostics appears on a report
            step()
            _check_started(time.monotonic() - wall0, startup_timeout,
                           f'the recorder never saw {sorted(set(graph.record_topics) - recorder.subscribed())}')
        while any(recorder.counts.get(t, 0) == 0 for t in graph.latched_topics):  # recorded at sim time 0
            step()
            missing = [t for t in graph.latched_topics if not recorder.counts.get(t)]
            _check_started(time.monotonic() - wall0, startup_timeout, f'the recorder never received {missing}')
        clock.hold = False
        while not clock.done:
            step()
            if not clock.started:
                _check_started(time.monotonic() - wall0, startup_timeout,
                               f'the clock never started (gates {list(graph.lockstep_topics)})')
            if progress and time.monotonic() - last_report > 2.0:
                last_report = time.monotonic()
                progress(f'[run] {graph.run_name}: tick {max(clock.tick, 0)}/{clock.n_ticks - 1}')
        # Drain: the recorder has the last tick of every gate topic and nothing more arrives.
        final_ns = (clock.n_ticks - 1) * clock.period_ns
        quiet_since, seen = time.monotonic(), -1
        while True:
            step()
            total = sum(recorder.counts.values())
            if total != seen:
                seen, quiet_since = total, time.monotonic()
            have_all = clock.reported_ns >= final_ns or all(  # a failed node reports the last tick
                recorder.latest.get(t, -1) >= final_ns for t in graph.lockstep_topics)
            if have_all and time.monotonic() - quiet_since > 0.3:
                break
        executor.shutdown()
        if spinner is not None:
            spinner.join(timeout=10)
        counts = recorder.close()
        published: dict[str, int] = {}
        for node in nodes:
            for topic, n in getattr(node, 'published', {}).items():
                published[topic] = published.get(topic, 0) + n
        errors = sum(getattr(getattr(n, 'diagnostics', None), 'errors', 0) for n in nodes)
        return RunResult(bag, counts, published, (clock.n_ticks - 1) * clock.period_ns * 1e-9,
                         time.monotonic() - wall0, clock.n_ticks, errors)
    finally:
        for child in children:
            if child.poll() is None:
                child.send_signal(signal.SIGINT)
        for child in children:
            try:
                child.wait(timeout=10)
            except subprocess.TimeoutExpired:
                child.kill()
        executor.shutdown()
        if infra:
            infra[0].close()            # the recorder: a valid bag even after an interruption
        for node in [*nodes, *infra]:  # every endpoint goes: transient-local history must not outlive
            node.destroy_node()         # the run (a next run on the same domain would receive it)
        rclpy.try_shutdown(context=ctx)
        shutil.rmtree(workdir, ignore_errors=True)


EXECUTORS = ('events', 'single', 'multi')


def _check_started(elapsed: float, limit: float, what: str) -> None:
    if elapsed > limit:
        msg = f'graph did not start within {limit} s of wall time: {what}'
        raise TimeoutError(msg)


def _interrupt(signum: int, frame: Any) -> None:  # noqa: ARG001
    raise KeyboardInterrupt


def _make_executor(kind: str, threads: int, ctx: Any) -> Any:
    """``'events'``: rclpy's C++ EventsExecutor (experimental in Jazzy, much the fastest here);
    ``'single'``: SingleThreadedExecutor; ``'multi'``: MultiThreadedExecutor with ``threads``."""
    from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor

    if kind == 'events':
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=ctx)
    if kind == 'multi':
        return MultiThreadedExecutor(num_threads=max(threads, 2), context=ctx)
    if kind == 'single':
        return SingleThreadedExecutor(context=ctx)
    msg = f'executor = {kind!r}: expected one of {list(EXECUTORS)}'
    raise ValueError(msg)


def _supervise(children: list[subprocess.Popen], wall0: float, timeout: float, *, sleep: bool) -> None:
    """Wall-clock supervision only (never the graph's logic): child exits, timeout."""
    if sleep:
        time.sleep(0.01)
    for child in children:
        code = child.poll()
        if code is not None:
            msg = f'node process {child.args[2]} exited early with code {code}'
            raise RuntimeError(msg)
    if time.monotonic() - wall0 > timeout:
        msg = f'graph did not finish within {timeout} s of wall time'
        raise TimeoutError(msg)


def main(argv: list[str] | None = None) -> int:
    """Command line: ``run_graph <robot> [robot options] [--output-dir DIR] [--processes]``;
    ``run_graph --help`` lists the registered robots, ``run_graph <robot> --help`` their options."""
    parser = argparse.ArgumentParser(add_help=False)  # the options every robot's command takes
    parser.add_argument('--output-dir', default=None, help='default: output/<robot>')
    parser.add_argument('--processes', action='store_true', help='one process per robot node')
    parser.add_argument('--storage', default='mcap', choices=['mcap', 'sqlite3'])
    parser.add_argument('--domain-id', type=int, default=None)
    parser.add_argument('--executor', default='events', choices=EXECUTORS,
                        help='executor of the in-process nodes (events: rclpy EventsExecutor)')
    parser.add_argument('--threads', type=int, default=4, help='threads of the multi executor')
    try:
        command = robot_command_parser(parser, prog='run_graph', description=__doc__.split('\n\n')[0])
        args = command.parse_args(argv)
    except RegistryError as err:
        print(f'run_graph: error: {err}', file=sys.stderr)
        return 2
    signal.signal(signal.SIGTERM, _interrupt)  # close the bag on SIGTERM as on Ctrl-C
    try:
        graph = args.robot.graph_from_args(args)
        result = run_graph(graph, args.output_dir or f'output/{args.robot.name}', processes=args.processes,
                           storage=args.storage, domain_id=args.domain_id, threads=args.threads, executor_kind=args.executor,
                           progress=lambda line: print(line, flush=True))
    except (ClosedChainError, ValueError) as err:
        print(f'run_graph: error: {err}', file=sys.stderr)
        return 2
    except (TimeoutError, RuntimeError) as err:
        print(f'run_graph: failed: {err}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print('run_graph: interrupted (the bag so far is closed)', file=sys.stderr)
        return 130
    print(result.summary(), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())

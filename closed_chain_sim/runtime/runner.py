"""Runner: start a whole graph (robot nodes + sim clock + recorder) on sim time, run it to the
end, close the bag and print a one-line summary.

The robot nodes run in this process (default) or each in a process of its own (``--processes``);
the clock and the recorder always run here, so the runner sees the end of the run and the recorded
counts.  Exit codes (docs/decisions/reliability-exit-codes.md): 0 done, 2 user error (one line naming the
parameter or path), 3 done with failed ticks (``--allow-failures``: 0), 1 internal failure
(stalled graph, timeout, a node process died), 128 + signal when interrupted (130 for Ctrl-C,
143 for SIGTERM; the bag so far is closed).  Usage::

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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from closed_chain_sim.core.errors import ClosedChainError, ParameterError
from closed_chain_sim.core.validate import check_choice

from .clock_params import CLOCK_PARAMS, DEFAULT_WINDOW
from .env import ensure_local_dds
from .graph import GraphSpec, NodeSpec
from .node_main import PARENT_PID_ENV, StopSignals
from .output import OutputPathError, check_output, prepare_output
from .params import validate_values
from .registry import RegistryError, robot_command_parser
from .ticks import NS_PER_S, period_ns, tick_count

EXECUTORS = ('events', 'single', 'multi')
EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_FAILED_TICKS = 0, 1, 2, 3
INFRA_NODES = ('bag_recorder', 'sim_clock')  # the runner's own nodes
DRAIN_QUIET, DRAIN_QUIET_PROCESSES = 0.05, 0.3  # wall s without a new recorded message that end a run
DRAIN_QUIET_INCOMPLETE = 1.0  # ... while a per-tick topic lacks the last tick after failed ticks


class GraphStalledError(RuntimeError):
    """A lockstep tick neither completed nor was reported failed within the stall timeout."""


class Interrupted(KeyboardInterrupt):
    """The run was stopped by a signal (after the bag was closed); ``signum`` says which."""

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(signal.Signals(signum).name)


@dataclass
class RunResult:
    """What a run produced."""

    bag: Path
    counts: dict[str, int]        # recorded messages per topic
    published: dict[str, int]     # published messages per topic (in-process nodes only)
    sim_duration: float
    wall_time: float
    ticks: int
    errors: int                   # ERROR statuses reported on /diagnostics (both modes)
    failures: dict[int, str] = field(default_factory=dict)  # failed tick -> first error reported for it
    period_ns: int = 10_000_000
    start_time: float = 0.0       # wall seconds before tick 0 (node start-up, discovery, observers)

    @property
    def total(self) -> int:
        """Messages recorded in all."""
        return sum(self.counts.values())

    @property
    def ok(self) -> bool:
        """No tick failed."""
        return not self.failures

    def failure_summary(self) -> str:
        """'' or e.g. ``'406 failed ticks, first at t = 0.950 s: /octopod_ik: ...'``."""
        if not self.failures:
            return ''
        first = min(self.failures)
        n = len(self.failures)
        return (f'{n} failed tick{"s" if n > 1 else ""}, first at t = {first * self.period_ns / NS_PER_S:.3f} s: '
                f'{self.failures[first]}')

    def summary(self) -> str:
        """One line: sim duration, wall time, messages recorded, bag path (and the failed ticks)."""
        line = (f'{self.bag.name}: sim {self.sim_duration:.3f} s ({self.ticks} ticks), '
                f'wall {self.wall_time:.2f} s, {self.total} messages recorded, bag {self.bag}')
        return f'{line}; {self.failure_summary()}' if self.failures else line


def check_graph(graph: GraphSpec, *, storage: str = 'mcap', executor_kind: str = 'events',
                window: int = DEFAULT_WINDOW) -> None:
    """Validate every parameter of a run without creating anything (nodes, files, processes).

    Raises:
        ParameterError (a ValueError): naming the parameter and its bound.
    """
    from .bag_writer import STORAGES

    for spec in graph.nodes:
        _node_class(spec).check_parameters(spec.parameters)
    tick_count(graph.duration, period_ns(graph.rate_hz))
    validate_values(CLOCK_PARAMS, {'window': window}, who='sim_clock')
    check_choice('storage', storage, sorted(STORAGES))
    check_choice('executor', executor_kind, EXECUTORS)


def run_graph(graph: GraphSpec, output_dir: Path | str, *, processes: bool = False,
              storage: str = 'mcap', domain_id: int | None = None, timeout: float = 600.0,
              threads: int = 1, parameter_services: bool = False, executor_kind: str = 'events',
              startup_timeout: float = 120.0, progress: Callable[[str], None] | None = None,
              overwrite: bool = False, stall_timeout: float = 10.0, observers: int = 0,
              observer_topic: str = '/clock', start_delay: float = 0.0, window: int = DEFAULT_WINDOW) -> RunResult:
    """Run ``graph`` to its end and return what was recorded (failed ticks included: see
    :attr:`RunResult.failures`).

    Every parameter is checked first (:func:`check_graph`), then the output path
    (:mod:`closed_chain_sim.runtime.output`): nothing on disk is touched before both pass, and an
    existing bag at ``<output_dir>/<run_name>`` is replaced only with ``overwrite``.

    In-process nodes start without their parameter services unless ``parameter_services``: the
    parameters are fixed for a run, and rclpy rebuilds its wait set over every entity of every
    node at each callback, so six services per node cost wall time (separate processes keep them,
    for ``ros2 param``).  Node processes run in a session of their own and die with the runner
    (parent-death signal), whatever stops it.

    Args:
        overwrite: replace an existing bag of the same run.
        stall_timeout: wall seconds a lockstep tick may take before the run is declared stalled.
        observers: before tick 0, wait until this many subscribers outside the graph have matched
            ``observer_topic`` (a visualiser or recorder started beside the graph then sees the
            whole run).
        start_delay: then wait this many more wall seconds before tick 0.
        window: ticks the clock may publish ahead of the oldest incomplete one (1: strict lockstep;
            the recorded payloads are the same for every window, docs/decisions/runtime-lockstep-window.md).

    Raises:
        ParameterError / ValueError: a bad parameter (before anything is created).
        OutputPathError: the output path cannot take the bag (before anything is created).
        GraphStalledError: a tick stalled (the bag so far is closed).
        TimeoutError: the graph did not start within ``startup_timeout`` wall seconds (the message
            names what discovery never delivered) or did not finish within ``timeout``.
        RuntimeError: a node process exited early.
        Interrupted (a KeyboardInterrupt): SIGINT or SIGTERM; the bag so far is closed.
    """
    check_graph(graph, storage=storage, executor_kind=executor_kind, window=window)
    if not start_delay >= 0.0:
        msg = f'start_delay = {start_delay!r} s: must be >= 0'
        raise ParameterError(msg)
    if observers < 0:
        msg = f'observers = {observers!r}: must be >= 0'
        raise ParameterError(msg)
    bag = Path(output_dir) / graph.run_name
    check_output(bag, overwrite=overwrite)
    ensure_local_dds()
    if progress:
        progress(f'[run] {graph.run_name}: starting {len(graph.nodes)} nodes'
                 f'{" (one process each)" if processes else ""}, bag {bag}')
    with StopSignals() as stop:
        if stop.signum is not None:
            raise Interrupted(stop.signum)
        run = _GraphRun(graph, bag, stop, processes=processes, domain_id=domain_id, timeout=timeout,
                        executor_kind=executor_kind, threads=threads, parameter_services=parameter_services,
                        startup_timeout=startup_timeout)
        try:
            run.start(storage, stall_timeout, window)
            run.wait_ready(observers, observer_topic, start_delay, progress)
            run.run(progress)
            result = run.finish()
        finally:
            run.close()
        if stop.signum is not None:  # arrived while the finished run was being closed
            raise Interrupted(stop.signum)
    return result


class _GraphRun:
    """One run of a graph: the runner's context, executor, nodes and node processes."""

    def __init__(self, graph: GraphSpec, bag: Path, stop: StopSignals, *, processes: bool,
                 domain_id: int | None, timeout: float, executor_kind: str, threads: int,
                 parameter_services: bool, startup_timeout: float) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.signals import SignalHandlerOptions

        self.graph, self.bag, self.stop = graph, bag, stop
        self.processes, self.domain_id = processes, domain_id
        self.timeout, self.startup_timeout = timeout, startup_timeout
        self.parameter_services = parameter_services
        self.executor_kind = executor_kind
        self.ctx = Context()
        rclpy.init(context=self.ctx, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
        self.nodes: list[Any] = []              # the robot's nodes (in-process mode)
        self.children: list[tuple[str, subprocess.Popen[bytes]]] = []  # (module, process)
        self.recorder: Any = None
        self.clock: Any = None
        self.workdir = Path(tempfile.mkdtemp(prefix='ccs_run_'))
        self.executor = _make_executor(executor_kind, threads, self.ctx)
        self.spinner: threading.Thread | None = None
        self.wall0 = time.monotonic()
        self.names = {_node_class(spec).NODE_NAME for spec in graph.nodes} | set(INFRA_NODES)
        self.start_time = 0.0

    # -- start-up ------------------------------------------------------------------------
    def start(self, storage: str, stall_timeout: float, window: int) -> None:
        """Start the robot's nodes, the recorder (the bag is created here) and the held clock."""
        self.stall_timeout = stall_timeout
        from rclpy.parameter import Parameter

        from .clock_node import SimClockNode
        from .recorder_node import BagRecorderNode

        graph, services = self.graph, self.parameter_services
        if self.processes:
            self.children = [(spec.module, self._spawn(spec, i)) for i, spec in enumerate(graph.nodes)]
        else:
            for spec in graph.nodes:
                overrides = [Parameter(k, value=v) for k, v in spec.parameters.items()]
                self.nodes.append(spec.node_class()(context=self.ctx, parameter_overrides=overrides,
                                                    start_parameter_services=services))
        prepare_output(self.bag)
        try:
            self.recorder = BagRecorderNode(context=self.ctx, start_parameter_services=services, parameter_overrides=[
                Parameter('output', value=str(self.bag)), Parameter('storage', value=storage),
                Parameter('topics', value=[*graph.record_topics, '/diagnostics'])])
        except OSError as err:
            msg = f'output path {self.bag}: cannot write the bag: {err.strerror or err}'
            raise OutputPathError(msg) from err
        self.clock = SimClockNode(context=self.ctx, start_parameter_services=services, parameter_overrides=[
            Parameter('rate_hz', value=float(graph.rate_hz)),
            Parameter('duration', value=float(graph.duration)),
            Parameter('lockstep', value=True),
            Parameter('lockstep_topics', value=list(graph.lockstep_topics)),
            Parameter('wait_for_subscribers', value=0),   # the runner checks the subscribers by name
            Parameter('stall_timeout', value=float(stall_timeout)),
            Parameter('window', value=int(window))])
        self.clock.hold = True  # released in wait_ready
        for node in [*self.nodes, self.recorder, self.clock]:
            self.executor.add_node(node)
        # The multi-threaded executor spins in a thread of its own (its spin_once from this thread
        # busy-waits on its pool); the others are stepped here, between supervision checks.
        if self.executor_kind == 'multi':
            self.spinner = threading.Thread(target=self.executor.spin, daemon=True)
            self.spinner.start()

    def _spawn(self, spec: NodeSpec, index: int) -> subprocess.Popen[bytes]:
        from .ticked_node import TRANSIENT_LOCAL_INPUTS

        cls: Any = spec.node_class()
        params_file = self.workdir / f'params_{index}.yaml'
        params = {'use_sim_time': True, TRANSIENT_LOCAL_INPUTS: True, **spec.parameters}
        params_file.write_text(yaml.safe_dump({f'/{cls.NODE_NAME}': {'ros__parameters': params}}))
        cmd = [sys.executable, '-m', spec.module, '--ros-args', '--params-file', str(params_file)]
        env = os.environ.copy()
        env[PARENT_PID_ENV] = str(os.getpid())
        if self.domain_id is not None:
            env['ROS_DOMAIN_ID'] = str(self.domain_id)
        # A session of its own: a terminal's Ctrl-C reaches the runner only, which stops the nodes
        # in order; die_with_parent() in the node makes it die with the runner in every other case.
        return subprocess.Popen(cmd, env=env, start_new_session=True)

    def wait_ready(self, observers: int, observer_topic: str, start_delay: float,
                   progress: Callable[[str], None] | None) -> None:
        """Hold tick 0 until the recorder and every node listen, the observers have matched and
        ``start_delay`` has passed."""
        graph, recorder = self.graph, self.recorder
        self._wait(lambda: set(graph.record_topics) <= recorder.subscribed(),
                   lambda: f'the recorder never saw {sorted(set(graph.record_topics) - recorder.subscribed())}')
        self._wait(lambda: all(recorder.counts.get(t) for t in graph.latched_topics),  # recorded at sim time 0
                   lambda: 'the recorder never received '
                           f'{[t for t in graph.latched_topics if not recorder.counts.get(t)]}')
        self._wait(lambda: self._clock_missing() is None, lambda: str(self._clock_missing()))
        if observers:
            if progress:
                progress(f'[run] {graph.run_name}: waiting for {observers} outside subscriber(s) of {observer_topic}')
            self._wait(lambda: self._outside_subscribers(observer_topic) >= observers,
                       lambda: f'{self._outside_subscribers(observer_topic)} of {observers} outside '
                               f'subscriber(s) of {observer_topic} matched')
        end = time.monotonic() + start_delay
        while time.monotonic() < end:
            self._step()
        self.clock.hold = False
        self._wait(lambda: self.clock.started,
                   lambda: f'the clock never started (gates {list(graph.lockstep_topics)})')
        self.start_time = time.monotonic() - self.wall0

    def _clock_missing(self) -> str | None:
        """What keeps tick 0 from reaching every node of the graph, or None."""
        infos = [i for i in self.clock.get_subscriptions_info_by_topic('/clock') if i.node_name in self.names]
        missing = self.names - {i.node_name for i in infos} - {'sim_clock'}
        if missing:
            return f'/clock subscriptions of {sorted(missing)} not discovered'
        matched = self.clock.pub.get_subscription_count()
        if matched < len(infos):
            return f'the clock matched {matched} of {len(infos)} /clock subscriptions'
        return None

    def _outside_subscribers(self, topic: str) -> int:
        return sum(i.node_name not in self.names for i in self.clock.get_subscriptions_info_by_topic(topic))

    def _wait(self, done: Callable[[], bool], what: Callable[[], str]) -> None:
        while not done():
            self._step()
            if time.monotonic() - self.wall0 > self.startup_timeout:
                msg = f'graph did not start within {self.startup_timeout} s of wall time: {what()}'
                raise TimeoutError(msg)

    # -- the run -------------------------------------------------------------------------
    def _step(self) -> None:
        """One executor step, then wall-clock supervision (never the graph's logic)."""
        if self.spinner is None:
            self.executor.spin_once(timeout_sec=0.01)
        else:
            time.sleep(0.01)
        if self.stop.signum is not None:
            raise Interrupted(self.stop.signum)
        for module, child in self.children:
            code = child.poll()
            if code is not None:
                msg = f'node process {module} exited early with code {code}'
                raise RuntimeError(msg)
        if time.monotonic() - self.wall0 > self.timeout:
            msg = f'graph did not finish within {self.timeout} s of wall time'
            raise TimeoutError(msg)

    def run(self, progress: Callable[[str], None] | None) -> None:
        """Tick to the end, then drain: the recorder has the last tick of every gate topic (or
        its failure report) and nothing more arrives."""
        clock, recorder = self.clock, self.recorder
        last_report = -float('inf')  # a first progress line at tick 0, then one every 2 s
        while not clock.done:
            self._step()
            if progress and time.monotonic() - last_report > 2.0:
                last_report = time.monotonic()
                progress(f'[run] {self.graph.run_name}: tick {max(clock.completed, 0)}/{clock.n_ticks - 1}')
        if clock.stalled is not None:
            msg = clock.stalled
            if clock.failures:
                first = min(clock.failures)
                msg += (f' ({len(clock.failures)} failed ticks before, the first at tick {first}: '
                        f'{clock.failures[first]})')
            raise GraphStalledError(msg)
        final = clock.n_ticks - 1
        final_ns = final * clock.period_ns
        # In one process DDS hands a sample to the local readers while it is published, so once the
        # executor has run dry (a few empty steps) nothing is in flight; node processes send
        # through the loopback transport and get longer.
        # Nodes off the gate path (the visuals) may still lag behind the gates: the short quiet
        # ends a run only once every per-tick topic has the last tick too. After failed ticks a
        # topic may have stopped early (a plant that stopped): 1 s of quiet ends the run; without
        # any, a lagging node is still working (a starved thread of the multi-threaded executor):
        # it gets the stall timeout.
        quiet = DRAIN_QUIET_PROCESSES if self.children else DRAIN_QUIET
        per_tick = [t for t in self.graph.record_topics if t not in self.graph.latched_topics]
        quiet_since, seen = time.monotonic(), -1
        while True:
            self._step()
            total = sum(recorder.counts.values())
            if total != seen:
                seen, quiet_since = total, time.monotonic()
            have_all = all(recorder.latest.get(t, -1) >= final_ns for t in self.graph.lockstep_topics) or (
                final in clock.failures and recorder.latest.get('/diagnostics', -1) >= final_ns)
            complete = all(recorder.latest.get(t, -1) >= final_ns for t in per_tick)
            incomplete = DRAIN_QUIET_INCOMPLETE if clock.failures else self.stall_timeout
            if have_all and time.monotonic() - quiet_since > (quiet if complete else incomplete):
                break

    def finish(self) -> RunResult:
        """Stop the executor, close the bag and collect the result."""
        self.executor.shutdown()
        if self.spinner is not None:
            self.spinner.join(timeout=10)
        counts = self.recorder.close()
        published: dict[str, int] = {}
        for node in self.nodes:
            for topic, n in getattr(node, 'published', {}).items():
                published[topic] = published.get(topic, 0) + n
        clock = self.clock
        return RunResult(self.bag, counts, published, (clock.n_ticks - 1) * clock.period_ns / NS_PER_S,
                         time.monotonic() - self.wall0, clock.n_ticks, clock.error_reports,
                         dict(sorted(clock.failures.items())), clock.period_ns, self.start_time)

    def close(self) -> None:
        """Stop the node processes, close the bag, destroy every endpoint (also after an error)."""
        for _, child in self.children:
            if child.poll() is None:
                child.send_signal(signal.SIGTERM)
        for _, child in self.children:
            try:
                child.wait(timeout=10)
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()
        self.executor.shutdown()
        if self.recorder is not None:
            self.recorder.close()      # a valid bag even after an interruption
        for node in [*self.nodes, self.recorder, self.clock]:  # transient-local history must not
            if node is not None:                                # outlive the run (a next run on the
                node.destroy_node()                             # same domain would receive it)
        import rclpy

        rclpy.try_shutdown(context=self.ctx)
        shutil.rmtree(self.workdir, ignore_errors=True)


def _node_class(spec: NodeSpec) -> Any:
    return spec.node_class()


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


def main(argv: list[str] | None = None) -> int:
    """Command line: ``run_graph <robot> [robot options] [--output-dir DIR] [--processes]``;
    ``run_graph --help`` lists the registered robots, ``run_graph <robot> --help`` their options."""
    parser = argparse.ArgumentParser(add_help=False)  # the options every robot's command takes
    parser.add_argument('--output-dir', default=None, help='default: output/<robot>')
    parser.add_argument('--overwrite', action='store_true', help='replace an existing bag of the same run')
    parser.add_argument('--allow-failures', action='store_true',
                        help='exit 0 when ticks failed (default: exit 3)')
    parser.add_argument('--processes', action='store_true', help='one process per robot node')
    parser.add_argument('--storage', default='mcap', choices=['mcap', 'sqlite3'])
    parser.add_argument('--domain-id', type=int, default=None)
    parser.add_argument('--executor', default='events', choices=EXECUTORS,
                        help='executor of the in-process nodes (events: rclpy EventsExecutor)')
    parser.add_argument('--threads', type=int, default=4, help='threads of the multi executor')
    parser.add_argument('--observers', type=int, default=0, metavar='N',
                        help='before tick 0, wait for N subscribers outside the graph on --observer-topic')
    parser.add_argument('--observer-topic', default='/clock', help='topic the observers subscribe (default /clock)')
    parser.add_argument('--start-delay', type=float, default=0.0, metavar='SECONDS',
                        help='wall seconds to wait before tick 0 (after the observers)')
    parser.add_argument('--window', type=int, default=DEFAULT_WINDOW, metavar='W',
                        help='lockstep window: ticks the clock may run ahead of the oldest incomplete one '
                             f'(1: strict lockstep; same bag for every W; default: {DEFAULT_WINDOW})')
    parser.add_argument('--stall-timeout', type=float, default=10.0, metavar='SECONDS',
                        help='wall seconds a tick may take before the run is declared stalled (exit 1)')
    try:
        command = robot_command_parser(parser, prog='run_graph', description=__doc__.split('\n\n')[0])
        args = command.parse_args(argv)
    except RegistryError as err:
        print(f'run_graph: error: {err}', file=sys.stderr)
        return EXIT_USAGE
    with StopSignals() as stop:  # a signal before run_graph (imports, graph set-up): exit quietly too
        return _main(args, stop)


def _main(args: argparse.Namespace, stop: StopSignals) -> int:
    try:
        graph = args.robot.graph_from_args(args)
        if stop.signum is not None:
            raise Interrupted(stop.signum)
        result = run_graph(graph, args.output_dir or f'output/{args.robot.name}', processes=args.processes,
                           storage=args.storage, domain_id=args.domain_id, threads=args.threads,
                           executor_kind=args.executor, progress=lambda line: print(line, flush=True),
                           overwrite=args.overwrite, stall_timeout=args.stall_timeout,
                           observers=args.observers, observer_topic=args.observer_topic,
                           start_delay=args.start_delay, window=args.window)
        if stop.signum is not None:
            raise Interrupted(stop.signum)
        print(result.summary(), flush=True)
        if result.ok or args.allow_failures:
            return EXIT_OK
        print(f'run_graph: {len(result.failures)} failed tick(s): exit {EXIT_FAILED_TICKS} '
              '(--allow-failures accepts them)', file=sys.stderr)
        return EXIT_FAILED_TICKS
    except (ClosedChainError, ValueError) as err:
        print(f'run_graph: error: {err}', file=sys.stderr)
        return EXIT_USAGE
    except (TimeoutError, RuntimeError) as err:
        print(f'run_graph: failed: {err}', file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt as err:
        print('run_graph: interrupted (the bag so far is closed)', file=sys.stderr)
        return 128 + getattr(err, 'signum', signal.SIGINT)

if __name__ == '__main__':
    sys.exit(main())

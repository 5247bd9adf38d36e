"""One run of a graph in flight: the runner's rclpy context and executor, the robot's nodes (in
this process or one process each), the sim clock and the bag recorder; started, held at tick 0
until everything listens, ticked to the end, drained and closed (:func:`~.run.run_graph` drives it).
"""

from __future__ import annotations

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

import rclpy
import yaml
from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.context import Context
from rclpy.executors import Executor, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from closed_chain_sim.spec.execution import EXECUTORS, Execution

from ..bags.output import OutputPathError, prepare_output
from ..bags.recorder_node import BagRecorderNode, Outcome, WriteFailure
from ..clock.clock_node import SimClockNode
from ..clock.ticks import NS_PER_S
from ..graph.graph import GraphSpec, NodeSpec
from ..nodes.node_main import PARENT_PID_ENV, StopSignals
from ..nodes.ticked_node import TRANSIENT_LOCAL_INPUTS
from .isolation import RunDomain, busy_error

__all__ = ['BagWriteFailedError', 'GraphRun', 'GraphStalledError', 'Interrupted', 'RunResult', 'make_executor']

INFRA_NODES = ('bag_recorder', 'sim_clock')  # the runner's own nodes
DRAIN_QUIET, DRAIN_QUIET_PROCESSES = 0.05, 0.3  # wall s without a new recorded message that end a run
#: wall s the EventsExecutor dispatches in C++ between two supervision checks while the graph ticks
#: (one ``spin_once`` per event cost a Python round trip per event, ~54 a tick in the octopod plant
#: graph: docs/decisions/speed-plant-tick.md)
TICK_SLICE = 0.01
DRAIN_QUIET_INCOMPLETE = 1.0  # ... while a per-tick topic lacks the last tick after failed ticks


class GraphStalledError(RuntimeError):
    """A lockstep tick neither completed nor was reported failed within the stall timeout."""


class BagWriteFailedError(RuntimeError):
    """The recorder could not write the bag (a full disk): the graph was stopped, the bag so far
    finished (``failure.line()`` says where, when and what the bag holds)."""

    def __init__(self, failure: WriteFailure) -> None:
        self.failure = failure
        super().__init__(failure.line())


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
    pace: float = 0.0             # paced at this many sim s per wall s (0: as fast as possible)
    lag: float = 0.0              # paced: how late the last tick went out behind the wall clock [s]
    max_lag: float = 0.0          # paced: the largest such lag [s]
    domain_id: int | None = None  # the ROS domain the run held
    outcome: Outcome | None = None  # a node's report that ended the run early (a plant that fell)

    @property
    def total(self) -> int:
        """Messages recorded in all."""
        return sum(self.counts.values())

    @property
    def ok(self) -> bool:
        """No tick failed and the run completed."""
        return not self.failures and self.outcome is None

    def outcome_summary(self) -> str:
        """'' or the node's report, e.g. ``'fell at t = 1.230 s: module 1 tilted 48.2 deg ...'``."""
        return '' if self.outcome is None else self.outcome.message

    def failure_summary(self) -> str:
        """'' or e.g. ``'406 failed ticks, first at t = 0.950 s: /octopod_ik: ...'``."""
        if not self.failures:
            return ''
        first = min(self.failures)
        n = len(self.failures)
        return (f'{n} failed tick{"s" if n > 1 else ""}, first at t = {first * self.period_ns / NS_PER_S:.3f} s: '
                f'{self.failures[first]}')

    def summary(self) -> str:
        """One line: sim duration, wall time, messages recorded, bag path (and the outcome, the failed ticks)."""
        domain = '' if self.domain_id is None else f', ROS domain {self.domain_id}'
        line = (f'{self.bag.name}: sim {self.sim_duration:.3f} s ({self.ticks} ticks), '
                f'wall {self.wall_time:.2f} s, {self.total} messages recorded{domain}, bag {self.bag}')
        if self.pace > 0.0:
            line += (f'; paced at rate {self.pace:g}: the last tick {self.lag * 1e3:.1f} ms behind the wall clock '
                     f'(max {self.max_lag * 1e3:.1f} ms)')
        parts = [line]
        if self.outcome is not None:
            parts.append(self.outcome_summary())
        if self.failures:  # with an outcome too: the failed ticks before it are often its cause
            parts.append(self.failure_summary())
        return '; '.join(parts)


class GraphRun:
    """One run of a graph: the runner's context, executor, nodes and node processes."""

    def __init__(self, graph: GraphSpec, bag: Path, stop: StopSignals, execution: Execution,
                 domain: RunDomain) -> None:
        self.graph, self.bag, self.stop, self.execution = graph, bag, stop, execution
        self.processes, self.domain, self.domain_id = execution.processes, domain, domain.domain_id
        self.timeout, self.startup_timeout = execution.timeout, execution.startup_timeout
        self.parameter_services = execution.parameter_services
        self.executor_kind = execution.executor
        self.stall_timeout = execution.stall_timeout
        self.ctx = Context()
        rclpy.init(context=self.ctx, domain_id=self.domain_id, signal_handler_options=SignalHandlerOptions.NO)
        self.nodes: list[Node] = []              # the robot's in-process nodes
        self.children: list[tuple[str, subprocess.Popen[bytes]]] = []  # (module, process)
        self._recorder: BagRecorderNode | None = None
        self._clock: SimClockNode | None = None
        self.live: Any = None  # the live view's bridge node (closed_chain_sim.live.bridge), with --live
        self.workdir = Path(tempfile.mkdtemp(prefix='ccs_run_'))
        self.executor = make_executor(execution.executor, execution.threads, self.ctx)
        self.spinner: threading.Thread | None = None
        self.wall0 = time.monotonic()
        self.names = {spec.name for spec in graph.nodes} | set(INFRA_NODES)
        self.start_time = 0.0
        self._closed = False
        self._slice: Future | None = None  # the EventsExecutor's current slice of wall time (ends when done)

    @property
    def recorder(self) -> BagRecorderNode:
        """The run's bag recorder (once started)."""
        if self._recorder is None:
            msg = 'the run has not started'
            raise RuntimeError(msg)
        return self._recorder

    @property
    def clock(self) -> SimClockNode:
        """The run's sim clock (once started)."""
        if self._clock is None:
            msg = 'the run has not started'
            raise RuntimeError(msg)
        return self._clock

    # -- start-up ------------------------------------------------------------------------
    def start(self, storage: str, spec_text: str = '', split: tuple[int, float] = (0, 0.0)) -> None:
        """Start the robot's nodes, the recorder (the bag is created here, with the run spec
        ``spec_text`` beside it; ``split``: its bound per file in bytes and sim seconds) and the
        held clock."""
        graph, services = self.graph, self.parameter_services
        for i, spec in enumerate(graph.nodes):
            if self.execution.own_process(spec.name):
                self.children.append((spec.module, self._spawn(spec, i)))
            else:
                overrides = [Parameter(k, value=v) for k, v in spec.parameters.items()]
                self.nodes.append(spec.node_class()(context=self.ctx, parameter_overrides=overrides,
                                                    start_parameter_services=services))
        prepare_output(self.bag)
        try:
            self._recorder = BagRecorderNode(context=self.ctx, start_parameter_services=services, parameter_overrides=[
                Parameter('output', value=str(self.bag)), Parameter('storage', value=storage),
                Parameter('topics', value=[*graph.record_topics, '/diagnostics']),
                Parameter('run_spec', value=spec_text),
                Parameter('inputs', value=[*graph.inputs] or ['']),
                Parameter('max_bag_size', value=int(split[0])),
                Parameter('max_bag_duration', value=float(split[1]))])
        except OSError as err:
            msg = f'output path {self.bag}: cannot write the bag: {err.strerror or err}'
            raise OutputPathError(msg) from err
        self._clock = SimClockNode(context=self.ctx, start_parameter_services=services, parameter_overrides=[
            Parameter('rate_hz', value=float(graph.rate_hz)),
            Parameter('duration', value=float(graph.duration)),
            Parameter('lockstep', value=True),
            Parameter('lockstep_topics', value=list(graph.lockstep_topics)),
            Parameter('wait_for_subscribers', value=0),   # the runner checks the subscribers by name
            Parameter('stall_timeout', value=float(self.stall_timeout)),
            Parameter('window', value=int(self.execution.window)),
            Parameter('refill', value=int(self.execution.refill)),
            Parameter('rate', value=float(self.execution.pace))])
        self.clock.hold = True  # released in wait_ready
        if self.execution.live:
            from closed_chain_sim.live.bridge import start_live  # foxglove-sdk only for a live run

            self.live = start_live(graph.inputs, graph.latched_topics, port=self.execution.live_port,
                                   host=self.execution.live_host, name=graph.run_name, context=self.ctx)
            self.recorder.taps.append(self.live.tap)
            print(f'[live] {graph.run_name}: Foxglove WebSocket server on {self.live.server.url} '
                  f'(inputs: {sorted(graph.inputs) or "none"}; docs/live.md)', flush=True)
        for node in [*self.nodes, self.recorder, self.clock, *([self.live] if self.live else [])]:
            self.executor.add_node(node)
        # The multi-threaded executor spins in a thread of its own (its spin_once from this thread
        # busy-waits on its pool); the others are stepped here, between supervision checks.
        if self.executor_kind == 'multi':
            self.spinner = threading.Thread(target=self.executor.spin, daemon=True)
            self.spinner.start()

    def _spawn(self, spec: NodeSpec, index: int) -> subprocess.Popen[bytes]:
        params_file = self.workdir / f'params_{index}.yaml'
        params = {'use_sim_time': True, TRANSIENT_LOCAL_INPUTS: True, **spec.parameters}
        params_file.write_text(yaml.safe_dump({f'/{spec.name}': {'ros__parameters': params}}))
        cmd = [sys.executable, '-m', spec.module, '--ros-args', '--params-file', str(params_file)]
        env = os.environ.copy()
        env[PARENT_PID_ENV] = str(os.getpid())
        env['ROS_DOMAIN_ID'] = str(self.domain_id)
        # A session of its own: a terminal's Ctrl-C reaches the runner only, which stops the nodes
        # in order; die_with_parent() in the node makes it die with the runner in every other case.
        return subprocess.Popen(cmd, env=env, start_new_session=True)

    def wait_ready(self, progress: Callable[[str], None] | None) -> None:
        """Hold tick 0 until the recorder and every node listen, the observers have matched and
        the start delay has passed."""
        graph, recorder = self.graph, self.recorder
        observers, observer_topic = self.execution.observers, self.execution.observer_topic
        self._wait(lambda: set(graph.record_topics) <= recorder.subscribed(),
                   lambda: f'the recorder never saw {sorted(set(graph.record_topics) - recorder.subscribed())}')
        self._wait(lambda: all(recorder.counts.get(t) for t in graph.latched_topics),  # recorded at sim time 0
                   lambda: 'the recorder never received '
                           f'{[t for t in graph.latched_topics if not recorder.counts.get(t)]}')
        self._wait(lambda: self._clock_missing() is None, lambda: str(self._clock_missing()))
        if self.live is not None:  # every recorded topic offered before tick 0
            for topic, typename in recorder.types.items():
                self.live.advertise(topic, typename)
        if observers:
            if progress:
                progress(f'[run] {graph.run_name}: waiting for {observers} outside subscriber(s) of {observer_topic}')
            self._wait(lambda: self._outside_subscribers(observer_topic) >= observers,
                       lambda: f'{self._outside_subscribers(observer_topic)} of {observers} outside '
                               f'subscriber(s) of {observer_topic} matched')
        end = time.monotonic() + self.execution.start_delay
        while time.monotonic() < end:
            self._step()
        self.clock.hold = False
        self._wait(lambda: self.clock.started,
                   lambda: f'the clock never started (gates {list(graph.lockstep_topics)})')
        self.start_time = time.monotonic() - self.wall0

    def _check_domain(self) -> None:
        """Before tick 0 on a forced domain: a second ``/clock`` publisher is another graph's.

        Raises:
            DomainBusyError: naming it (the run's bag is removed by :func:`~.run.run_graph`).
        """
        if self._clock is None or self.domain is None:
            return
        infos = self._clock.get_publishers_info_by_topic('/clock')
        if len(infos) > 1:
            raise busy_error(self.domain, {'/clock': sorted({i.node_name for i in infos})})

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
            if self.domain is not None and self.domain.probe:
                self._check_domain()
            if time.monotonic() - self.wall0 > self.startup_timeout:
                msg = f'graph did not start within {self.startup_timeout} s of wall time: {what()}'
                raise TimeoutError(msg)

    # -- the run -------------------------------------------------------------------------
    def _step(self, slice_s: float = 0.0) -> None:
        """One executor step (with ``slice_s`` and the EventsExecutor: every event for that many
        wall seconds, dispatched in C++), then wall-clock supervision (never the graph's logic)."""
        if self.spinner is not None:
            time.sleep(0.01)
        elif slice_s and self.executor_kind == 'events':
            # the executor returns once the slice's future is done: a steady timer ends it (its
            # timeout alone is not a bound while events keep coming)
            self._slice = Future()
            self.executor.spin_until_future_complete(self._slice, timeout_sec=slice_s)
        else:
            self.executor.spin_once(timeout_sec=0.01)
        if self.stop.signum is not None:
            raise Interrupted(self.stop.signum)
        if self._recorder is not None and self._recorder.write_failure is not None:
            if self._clock is not None:
                self._clock.done = True  # no more ticks: the graph stops
            raise BagWriteFailedError(self._recorder.write_failure)
        for module, child in self.children:
            code = child.poll()
            if code is not None:
                msg = f'node process {module} exited early with code {code}'
                raise RuntimeError(msg)
        if time.monotonic() - self.wall0 > self.timeout:
            msg = f'graph did not finish within {self.timeout} s of wall time'
            raise TimeoutError(msg)

    def _end_slice(self) -> None:
        """The steady timer of the ticking loop: the executor's slice is over."""
        if self._slice is not None and not self._slice.done():
            self._slice.set_result(None)

    def run(self, progress: Callable[[str], None] | None) -> None:
        """Tick to the end, then drain: the recorder has the last tick of every gate topic (or
        its failure report) and nothing more arrives."""
        clock, recorder = self.clock, self.recorder
        def report() -> float:
            if progress:
                progress(f'[run] {self.graph.run_name}: tick {max(clock.completed, 0)}/{clock.n_ticks - 1}')
            return time.monotonic()

        last_report = report()  # a first progress line at tick 0 (before a slice ticks on), then one every 2 s
        slicer = clock.create_timer(TICK_SLICE, self._end_slice, clock=RclClock(clock_type=ClockType.STEADY_TIME))
        try:
            while not clock.done:
                self._step(TICK_SLICE)
                if recorder.outcome is not None:  # a plant that fell: no more ticks, keep what is recorded
                    clock.done = True
                    self._drain_outcome()
                    return
                if time.monotonic() - last_report > 2.0:
                    last_report = report()
        finally:
            clock.destroy_timer(slicer)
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
        per_tick = [t for t in self.graph.record_topics
                    if t not in self.graph.latched_topics and t not in self.graph.sporadic_topics]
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

    def _drain_outcome(self) -> None:
        """After an outcome report: the messages in flight, until nothing arrives for a short quiet."""
        quiet = DRAIN_QUIET_PROCESSES if self.children else DRAIN_QUIET
        quiet_since, seen = time.monotonic(), -1
        while time.monotonic() - quiet_since < quiet:
            self._step()
            total = sum(self.recorder.counts.values())
            if total != seen:
                seen, quiet_since = total, time.monotonic()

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
        clock, outcome = self.clock, self.recorder.outcome
        ticks = clock.n_ticks if outcome is None else outcome.t_ns // clock.period_ns + 1  # up to the last judged
        return RunResult(self.bag, counts, published, (ticks - 1) * clock.period_ns / NS_PER_S,
                         time.monotonic() - self.wall0, ticks, clock.error_reports,
                         dict(sorted(clock.failures.items())), clock.period_ns, self.start_time, clock.rate,
                         clock.lag, clock.max_lag, self.domain_id, outcome)

    def close(self) -> None:
        """Stop the node processes, close the bag, destroy every endpoint (also after an error; once)."""
        if self._closed:
            return
        self._closed = True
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
        if self._recorder is not None:
            self._recorder.close()      # a valid bag even after an interruption
        if self.live is not None:
            self.live.server.stop()
        for node in [*self.nodes, self._recorder, self._clock, self.live]:  # transient-local history must not
            if node is not None:                                # outlive the run (a next run on the
                node.destroy_node()                             # same domain would receive it)
        rclpy.try_shutdown(context=self.ctx)
        shutil.rmtree(self.workdir, ignore_errors=True)


def make_executor(kind: str, threads: int, ctx: Any) -> Executor:
    """``'events'``: rclpy's C++ EventsExecutor (experimental in Jazzy, much the fastest here);
    ``'single'``: SingleThreadedExecutor; ``'multi'``: MultiThreadedExecutor with ``threads``."""
    if kind == 'events':
        return EventsExecutor(context=ctx)
    if kind == 'multi':
        return MultiThreadedExecutor(num_threads=max(threads, 2), context=ctx)
    if kind == 'single':
        return SingleThreadedExecutor(context=ctx)
    msg = f'executor = {kind!r}: expected one of {list(EXECUTORS)}'
    raise ValueError(msg)

"""Sim clock: publishes ``/clock`` in fixed integer ticks, optionally in lockstep with the graph.

Lockstep: tick k is *complete* once every topic in ``lockstep_topics`` has delivered a message
stamped at or after tick k, or a node reported tick k as failed (an ERROR-level status on
``/diagnostics`` stamped in tick k). The clock publishes tick k + 1 while fewer than ``window``
published ticks are incomplete: ``window = 1`` is strict lockstep (tick k + 1 after tick k is
complete); once the window was full, it takes new ticks only after ``refill`` of them completed,
then as many as fit at once (``refill = 1``: one as each completes; bursts give the batching nodes
batches, docs/decisions/speed-plant-tick.md); a larger window lets the graph pipeline its
independent work (the trajectory of tick k + 1 while the dynamics of tick k runs). Every node
computes from stamped inputs, paired by stamp, so the outputs do not depend on the window nor on
thread or process timing, and a feedback edge stays exact: a node waits for the stamped inputs it
needs (docs/decisions/runtime-lockstep-window.md). Only ERROR statuses release a tick: OK and WARN
statuses (periodic health reports) never do. Failed ticks are counted with their first message
(:attr:`failures`).

The gate topics are taken as serialized bytes and only their stamp is read (a leading
``std_msgs/Header``), so gating costs no message decoding.

A tick that completes neither way within ``stall_timeout`` wall seconds means the graph stalled
(a node died or dropped an input without a report): the clock reports it on ``/diagnostics``,
stops (``done``) and sets :attr:`stalled` to the reason; the runner ends the run with that message.

Pacing (``rate`` > 0, sim seconds per wall second): in lockstep, tick k is also held until the
wall clock reaches ``wall0 + t_k / rate`` (``wall0`` = when tick 0 went out), so a person can watch
and drive at real time (``rate = 1``); the clock still never runs ahead of the slowest node. Its
*lag* is how late tick k went out, ``lag_k = (wall_k − wall0) − t_k / rate`` [s] (≥ 0 up to the
poll period; it grows when the graph is slower than ``rate``): reported every
``lag_report_period`` of sim time on ``/diagnostics`` (OK, or WARN beyond 1 % of the elapsed
time) and kept as :attr:`max_lag` and :attr:`lag` for the run's summary. The reports carry wall
times, so a paced bag's ``/diagnostics`` differ between runs; every other topic is the same.

Without lockstep the ticks follow the wall clock scaled by ``real_time_factor`` (0: flat out).
Wall time is used only to wait for start-up, to pace and to detect a stalled graph, never for the
content.
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rosgraph_msgs.msg import Clock

from closed_chain_sim.spec.nodes import NodeDecl

from ..nodes.node_main import run_node
from ..nodes.qos import GRAPH_QOS
from ..nodes.ros_node import RosNode
from ..nodes.ros_params import declare_parameters
from ..nodes.stamps import message_stamp_ns
from ..wire.convert import cdr_stamp_reader, rclpy_type
from ..wire.messages import header
from ..wire.typestore import suite_typestore
from . import clock_params as cp
from .ticks import period_ns, stamp, stamp_ns, tick_count

ERROR_LEVEL = int.from_bytes(DiagnosticStatus.ERROR, 'little')
#: paced: the lag (fraction of the elapsed wall time) beyond which the lag report is a WARN
LAG_WARN_FRACTION = 0.01
#: paced: wall period of the check that releases a due tick [s]
PACE_POLL = 0.002

def status_level(status: DiagnosticStatus) -> int:
    """The level of a status as an int (rclpy gives ``byte`` fields as length-1 ``bytes``)."""
    level = status.level
    return int.from_bytes(level, 'little') if isinstance(level, bytes) else int(level)


class SimClockNode(RosNode):
    """Publishes ticks 0, 1, ..., n of ``/clock`` (``n = round(duration · rate_hz)``)."""

    DECL: ClassVar[NodeDecl] = cp.CLOCK
    NODE_NAME: ClassVar[str] = cp.CLOCK.name

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(self.NODE_NAME, **kwargs)
        values = declare_parameters(self, self.DECL.all_params())
        self.period_ns = period_ns(values[cp.RATE_HZ])
        self.n_ticks = tick_count(values[cp.DURATION], self.period_ns)
        self.lockstep = values[cp.LOCKSTEP]
        self.window = values[cp.WINDOW]
        self.refill = min(values[cp.REFILL], self.window)
        self._filling = True                 # taking new ticks until the window is full
        self.real_time_factor = values[cp.REAL_TIME_FACTOR]
        self.rate = values[cp.RATE]
        self.lag_report_ns = round(values[cp.LAG_REPORT_PERIOD] * 1e9)
        self.lag = 0.0                       # paced: lag of the last published tick [s]
        self.max_lag = 0.0                   # paced: the largest lag so far [s]
        self._next_lag_report_ns = 0
        self.wait_for_subscribers = values[cp.WAIT_FOR_SUBSCRIBERS]
        self.stall_timeout = values[cp.STALL_TIMEOUT]
        self.lockstep_topics = [t for t in values[cp.LOCKSTEP_TOPICS] if t]
        if self.lockstep and not self.lockstep_topics:
            self.get_logger().warn('lockstep requested with no lockstep_topics: running free')
            self.lockstep = False
        self.pub = self.create_publisher(Clock, '/clock', GRAPH_QOS)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', GRAPH_QOS)
        self.tick = -1                       # last tick published
        self.completed = -1                  # every tick up to this one is complete
        self.done = False
        self.started = False
        self.hold = False                    # a runner may hold the start until its recorder is ready
        self.latest: dict[str, int] = {}     # topic -> latest stamp [ns] seen
        self.failures: dict[int, str] = {}   # failed tick -> first ERROR message reported for it
        self.error_reports = 0               # ERROR statuses received
        self.stalled: str | None = None      # why the clock stopped before the end
        self._gates: dict[str, Any] = {}
        self._last_progress = time.monotonic()
        self._wall0 = 0.0
        steady = RclClock(clock_type=ClockType.STEADY_TIME)
        self._poll = self.create_timer(0.02, self._on_poll, clock=steady)
        self._pace = None
        if self.rate > 0.0 and self.lockstep:  # releases each tick as it falls due
            self._pace = self.create_timer(PACE_POLL, self._release, clock=steady)

    # -- start-up and supervision (wall time) ------------------------------------------------
    def _on_poll(self) -> None:
        if self.done:
            return
        if not self.started:
            matched = self.pub.get_subscription_count() >= self.wait_for_subscribers
            if not self.hold and self._subscribe_gates() and matched:
                self.started = True
                self._wall0 = time.monotonic()
                self._last_progress = self._wall0
                if self.lockstep:
                    self._release()
                else:
                    self._advance()
            return
        if self.lockstep:
            if time.monotonic() - self._last_progress > self.stall_timeout:
                self._stall()
        else:
            self._free_run()

    def _subscribe_gates(self) -> bool:
        """Subscribe every lockstep topic once its type is known from the graph."""
        if not self.lockstep:
            return True
        if '/diagnostics' not in self._gates:  # a node that reports a failed tick releases it
            self._gates['/diagnostics'] = self.create_subscription(
                DiagnosticArray, '/diagnostics', self._on_report, GRAPH_QOS)
        types = dict(self.get_topic_names_and_types())
        for topic in self.lockstep_topics:
            if topic not in self._gates and topic in types:
                self._gates[topic] = self._gate(topic, types[topic][0])
        return all(t in self._gates for t in self.lockstep_topics)

    def _gate(self, topic: str, typename: str) -> Any:
        """The subscription of one gate topic: serialized bytes whose stamp is read in place, or
        (a type without a leading header) decoded messages."""
        cls = rclpy_type(typename)
        read = cdr_stamp_reader(suite_typestore(), typename)
        if read is not None:
            def on_bytes(data: bytes) -> None:
                self._on_stamp(topic, read(data))

            return self.create_subscription(cls, topic, on_bytes, GRAPH_QOS, raw=True)

        def on_msg(msg: Any) -> None:
            self._on_stamp(topic, message_stamp_ns(msg))

        return self.create_subscription(cls, topic, on_msg, GRAPH_QOS)

    def _stall(self) -> None:
        k = self.completed + 1
        missing = [t for t in self.lockstep_topics if self.latest.get(t, -1) < k * self.period_ns]
        self.stalled = (f'tick {k} (t = {k * self.period_ns * 1e-9:.3f} s): no message on {missing} and no '
                        f'failure report within {self.stall_timeout:g} s of wall time: the graph stalled')
        self.get_logger().error(self.stalled)
        status = DiagnosticStatus(level=DiagnosticStatus.ERROR, name=self.get_fully_qualified_name(),
                                  message=self.stalled[:500], hardware_id='closed_chain_sim')
        self.pub_diag.publish(DiagnosticArray(header=header(k * self.period_ns, ''), status=[status]))
        self.done = True

    # -- the tick sequence (sim time) ----------------------------------------------------
    @property
    def tick_ns(self) -> int:
        """Sim time of the last published tick [ns]."""
        return self.tick * self.period_ns

    def tick_complete(self, k: int) -> bool:
        """Tick ``k`` is consumed by every gate topic or reported failed."""
        t_ns = k * self.period_ns
        return k in self.failures or all(self.latest.get(t, -1) >= t_ns for t in self.lockstep_topics)

    def _publish(self, k: int) -> None:
        self.pub.publish(Clock(clock=stamp(k * self.period_ns)))
        if self.rate > 0.0:
            self._measure_lag(k)

    @property
    def wall0(self) -> float:
        """``time.monotonic()`` when tick 0 went out (0 before): the origin of the pacing."""
        return self._wall0

    def _due(self, k: int) -> bool:
        """Paced: the wall clock has reached tick ``k`` (always True unpaced)."""
        return self.rate <= 0.0 or time.monotonic() - self._wall0 >= k * self.period_ns * 1e-9 / self.rate

    def _measure_lag(self, k: int) -> None:
        """Lag of tick ``k`` just published (module docstring); a report once per period."""
        elapsed = time.monotonic() - self._wall0
        self.lag = max(0.0, elapsed - k * self.period_ns * 1e-9 / self.rate)
        self.max_lag = max(self.max_lag, self.lag)
        t_ns = k * self.period_ns
        if t_ns < self._next_lag_report_ns:
            return
        self._next_lag_report_ns = t_ns + self.lag_report_ns
        fraction = self.lag / elapsed if elapsed > 0.0 else 0.0
        level = DiagnosticStatus.WARN if fraction > LAG_WARN_FRACTION else DiagnosticStatus.OK
        text = (f'paced at rate {self.rate:g}: tick {k} went out {self.lag * 1e3:.1f} ms behind the wall clock '
                f'({100.0 * fraction:.2f} % of {elapsed:.1f} s; max {self.max_lag * 1e3:.1f} ms)')
        status = DiagnosticStatus(level=level, name=self.get_fully_qualified_name(), message=text,
                                  hardware_id='closed_chain_sim', values=[
                                      KeyValue(key='lag_s', value=f'{self.lag:.6f}'),
                                      KeyValue(key='max_lag_s', value=f'{self.max_lag:.6f}'),
                                      KeyValue(key='wall_elapsed_s', value=f'{elapsed:.6f}')])
        self.pub_diag.publish(DiagnosticArray(header=header(t_ns, ''), status=[status]))

    def _advance(self) -> None:
        """Publish the next tick (free run: done after the last one)."""
        if self.tick + 1 >= self.n_ticks:
            self.done = True
            return
        self.tick += 1
        self._publish(self.tick)

    def _on_stamp(self, topic: str, t_ns: int | None) -> None:
        if t_ns is None:
            return
        if t_ns > self.latest.get(topic, -1):
            self.latest[topic] = t_ns
        self._release()

    def _on_report(self, msg: DiagnosticArray) -> None:
        """Count the ERROR statuses of a report; each fails the tick its stamp falls in."""
        me = self.get_fully_qualified_name()
        errors = [s for s in msg.status if status_level(s) == ERROR_LEVEL and s.name != me]
        if not errors:
            return
        self.error_reports += len(errors)
        k = stamp_ns(msg.header.stamp) // self.period_ns
        self.failures.setdefault(k, f'{errors[0].name}: {errors[0].message}')
        self._release()

    def _release(self) -> None:
        """Move past the complete ticks, then publish while fewer than ``window`` ticks are
        incomplete; done once the last tick is complete."""
        if not self.started or self.done or not self.lockstep:
            return
        while True:
            while self.completed < self.tick and self.tick_complete(self.completed + 1):
                self.completed += 1
                self._last_progress = time.monotonic()
            if self.completed >= self.n_ticks - 1:
                self.done = True
                return
            if self.tick + 1 >= self.n_ticks or not self._room():
                return
            if not self._due(self.tick + 1):
                return
            self.tick += 1  # (a failure reported ahead of its tick completes it as soon as it is out)
            self._publish(self.tick)

    def _room(self) -> bool:
        """A tick may go out: the window is not full and, once it was, ``refill`` of its ticks
        have completed since (the next ticks go out together, so a batching node gets them together)."""
        incomplete = self.tick - self.completed
        if incomplete >= self.window:
            self._filling = False
        elif incomplete <= self.window - self.refill:
            self._filling = True
        return self._filling

    def _free_run(self) -> None:
        if self.real_time_factor <= 0.0:
            for _ in range(100):
                self._advance()
            return
        due = (time.monotonic() - self._wall0) * self.real_time_factor * 1e9
        while not self.done and (self.tick + 1) * self.period_ns <= due:
            self._advance()


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim sim_clock``: publish ticks, exit when the last is out (1 if the
    graph stalled)."""
    return run_node(SimClockNode, args, until_done=True, failed=lambda node: node.stalled is not None)


if __name__ == '__main__':
    raise SystemExit(main())

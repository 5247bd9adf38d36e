"""Sim clock: publishes ``/clock`` in fixed integer ticks, optionally in lockstep with the graph.

Lockstep: after publishing tick k the clock waits until tick k is *complete* — every topic in
``lockstep_topics`` has delivered a message stamped at or after tick k, or a node reported tick k as
failed (an ERROR-level status on ``/diagnostics`` stamped in tick k) — then publishes tick k + 1.
The graph therefore runs as fast as the machine allows and its outputs do not depend on thread or
process timing.  Only ERROR statuses release a tick: OK and WARN statuses (periodic health
reports) never do.  Failed ticks are counted with their first message (:attr:`failures`).

A tick that completes neither way within ``stall_timeout`` wall seconds means the graph stalled
(a node died or dropped an input without a report): the clock reports it on ``/diagnostics``,
stops (``done``) and sets :attr:`stalled` to the reason; the runner ends the run with that message.

Without lockstep the ticks follow the wall clock scaled by ``real_time_factor`` (0: flat out).
Wall time is used only to wait for start-up and to detect a stalled graph, never for the content.
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from .convert import rclpy_type
from .messages import header
from .node_main import run_node
from .qos import GRAPH_QOS
from .stamps import message_stamp_ns
from .ticks import period_ns, stamp, stamp_ns, tick_count

ERROR_LEVEL = int.from_bytes(DiagnosticStatus.ERROR, 'little')


def status_level(status: DiagnosticStatus) -> int:
    """The level of a status as an int (rclpy gives ``byte`` fields as length-1 ``bytes``)."""
    level = status.level
    return int.from_bytes(level, 'little') if isinstance(level, bytes) else int(level)


class SimClockNode(Node):
    """Publishes ticks 0, 1, ..., n of ``/clock`` (``n = round(duration · rate_hz)``)."""

    NODE_NAME: ClassVar[str] = 'sim_clock'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(self.NODE_NAME, **kwargs)
        rate_hz = self._param('rate_hz', 100.0, 'Tick rate [Hz]; the period is a whole number of ns')
        duration = self._param('duration', 3.0, 'Sim duration [s], > 0; ticks 0..n are published')
        self.lockstep = self._param('lockstep', True, 'Advance only when lockstep_topics are stamped')
        topics = self._param('lockstep_topics', [''], 'Topics gating each tick (header stamps)')
        self.real_time_factor = self._param('real_time_factor', 0.0, 'Free run: sim/wall speed; 0 = flat out')
        self.wait_for_subscribers = self._param('wait_for_subscribers', 1,
                                                'Matched subscriptions of /clock needed to start')
        self.stall_timeout = self._param('stall_timeout', 10.0,
                                         'Wall seconds a lockstep tick may take before the run is declared stalled')
        self.period_ns = period_ns(rate_hz)
        self.n_ticks = tick_count(duration, self.period_ns)
        self.lockstep_topics = [t for t in topics if t]
        if self.lockstep and not self.lockstep_topics:
            self.get_logger().warn('lockstep requested with no lockstep_topics: running free')
            self.lockstep = False
        self.pub = self.create_publisher(Clock, '/clock', GRAPH_QOS)
        self.pub_diag = self.create_publisher(DiagnosticArray, '/diagnostics', GRAPH_QOS)
        self.tick = -1                       # last tick published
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

    def _param(self, name: str, default: Any, description: str) -> Any:
        return self.declare_parameter(name, default, ParameterDescriptor(description=description)).value

    # -- start-up and supervision (wall time) ------------------------------------------------
    def _on_poll(self) -> None:
        if self.done:
            return
        if not self.started:
            matched = self.pub.get_subscription_count() >= self.wait_for_subscribers
            if not self.hold and self._subscribe_gates() and matched:
                self.started = True
                self._wall0 = time.monotonic()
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
                cls = rclpy_type(types[topic][0])
                self._gates[topic] = self.create_subscription(
                    cls, topic, lambda msg, t=topic: self._on_gate(t, msg), GRAPH_QOS)
        return all(t in self._gates for t in self.lockstep_topics)

    def _stall(self) -> None:
        missing = [t for t in self.lockstep_topics if self.latest.get(t, -1) < self.tick_ns]
        self.stalled = (f'tick {self.tick} (t = {self.tick_ns * 1e-9:.3f} s): no message on {missing} and no '
                        f'failure report within {self.stall_timeout:g} s of wall time: the graph stalled')
        self.get_logger().error(self.stalled)
        status = DiagnosticStatus(level=DiagnosticStatus.ERROR, name=self.get_fully_qualified_name(),
                                  message=self.stalled[:500], hardware_id='closed_chain_sim')
        self.pub_diag.publish(DiagnosticArray(header=header(self.tick_ns, ''), status=[status]))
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

    def _advance(self) -> None:
        if self.tick + 1 >= self.n_ticks:
            self.done = True
            return
        self.tick += 1
        self._last_progress = time.monotonic()
        self._publish(self.tick)

    def _on_gate(self, topic: str, msg: Any) -> None:
        t_ns = message_stamp_ns(msg)
        if t_ns is None:
            return
        self.latest[topic] = max(t_ns, self.latest.get(topic, -1))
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
        """Advance while the current tick is complete."""
        while self.started and not self.done and self.tick_complete(self.tick):
            self._advance()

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

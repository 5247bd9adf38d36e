"""Failed ticks at the clock: a failure report stamped 0 releases tick 0; only ERROR statuses
release a tick (OK and WARN health reports never do); a tick nobody answers ends the run as
stalled, with a report naming the silent topics, instead of hanging."""

from __future__ import annotations

from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PointStamped
from helpers.rosnodes import Echo, sim_clock
from helpers.rosutil import spin_until
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock

from closed_chain_sim.runtime.clock.clock_node import SimClockNode
from closed_chain_sim.runtime.clock.ticks import stamp, stamp_ns
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.ticked_node import TickedNode
from closed_chain_sim.runtime.wire.messages import header

pytestmark = [pytest.mark.ros]

DT = 10_000_000


def _run(ctx: Any, nodes: list[Any]) -> SingleThreadedExecutor:
    ex = SingleThreadedExecutor(context=ctx)
    for node in nodes:
        ex.add_node(node)
    return ex


def _clock(ctx: Any, **params: Any) -> SimClockNode:
    """A strict-lockstep clock (window 1): these tests look at one tick at a time."""
    return sim_clock(ctx, **{'rate_hz': 100.0, 'duration': 0.1, 'lockstep_topics': ['/echo'], 'window': 1, **params})


def test_failure_at_tick_0_releases_tick_0(ros_context: Any) -> None:
    echo = Echo(frozenset({0, 50_000_000}), context=ros_context)
    clock = _clock(ros_context)
    ex = _run(ros_context, [echo, clock])
    try:
        spin_until(ex, lambda: clock.done and len(echo.ticks) == 11)
        assert echo.ticks == [k * DT for k in range(11)]
        assert sorted(clock.failures) == [0, 5] and clock.error_reports == 2
        assert clock.failures[0] == '/echo: cannot do tick 0'
    finally:
        ex.shutdown()
        echo.destroy_node()
        clock.destroy_node()


def test_only_error_statuses_release_a_tick(ros_context: Any) -> None:
    """A silent node that sends OK and WARN statuses stamped at the tick: the clock waits; an ERROR
    in the same array releases the tick."""
    quiet = TickedNode('quiet', context=ros_context)
    pub = quiet.create_publisher(DiagnosticArray, '/diagnostics', GRAPH_QOS)
    quiet.create_publisher(PointStamped, '/echo', GRAPH_QOS)  # the gate: advertised, never published
    clock = _clock(ros_context, duration=0.02)
    seen: list[DiagnosticArray] = []
    clock.create_subscription(DiagnosticArray, '/diagnostics', seen.append, GRAPH_QOS)
    ticks: list[int] = []
    quiet.create_subscription(Clock, '/clock', lambda m: ticks.append(stamp_ns(m.clock)), GRAPH_QOS)
    ex = _run(ros_context, [quiet, clock])

    def report(*levels: bytes) -> None:
        t = ticks[-1]
        statuses = [DiagnosticStatus(level=lv, name='/quiet', message=f'level {lv!r}') for lv in levels]
        pub.publish(DiagnosticArray(header=header(t), status=statuses))

    try:
        spin_until(ex, lambda: ticks == [0])
        report(DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.STALE)
        spin_until(ex, lambda: len(seen) == 1)           # the clock has the report too (same topic)
        ex.spin_once(timeout_sec=0.05)
        assert clock.tick == 0 and not clock.failures and ticks == [0]
        report(DiagnosticStatus.OK, DiagnosticStatus.ERROR)
        spin_until(ex, lambda: ticks == [0, DT])
        assert clock.failures == {0: '/quiet: level ' + repr(DiagnosticStatus.ERROR)}
    finally:
        ex.shutdown()
        quiet.destroy_node()
        clock.destroy_node()


def test_a_tick_nobody_answers_ends_the_run_as_stalled(ros_context: Any) -> None:
    echo = Echo(context=ros_context)
    clock = _clock(ros_context, lockstep_topics=['/echo', '/never'], stall_timeout=0.5)
    never = echo.create_publisher(PointStamped, '/never', GRAPH_QOS)  # advertised, never published
    reports: list[DiagnosticArray] = []
    echo.create_subscription(DiagnosticArray, '/diagnostics', reports.append, GRAPH_QOS)
    ex = _run(ros_context, [echo, clock])
    try:
        spin_until(ex, lambda: clock.done and len(reports) == 1)
        assert never.topic_name == '/never' and echo.ticks == [0] and clock.tick == 0
        assert clock.stalled == ("tick 0 (t = 0.000 s): no message on ['/never'] and no failure report "
                                 'within 0.5 s of wall time: the graph stalled')
        assert reports[0].status[0].message == clock.stalled and not clock.failures  # not a failed tick
    finally:
        ex.shutdown()
        echo.destroy_node()
        clock.destroy_node()


def test_a_tick_is_handled_once(ros_context: Any) -> None:
    """A repeated or older tick (a second clock, a looping replay) is ignored; a newer one is handled."""
    echo = Echo(context=ros_context)
    for t in (0, DT, DT, 0, 3 * DT):
        echo._on_clock(Clock(clock=stamp(t)))
    assert echo.ticks == [0, DT, 3 * DT] and echo.published['/echo'] == 3
    echo.destroy_node()

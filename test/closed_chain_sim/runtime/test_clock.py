"""Sim clock: integer ticks, lockstep with the graph, release by a diagnostics report."""

from __future__ import annotations

from typing import Any

import pytest
from helpers.rosnodes import Echo, sim_clock
from helpers.rosutil import spin_until
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock

from closed_chain_sim.runtime.clock.ticks import period_ns, stamp_ns
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS

pytestmark = [pytest.mark.ros]

_clock = sim_clock


@pytest.mark.parametrize('fail', [set(), {30_000_000, 70_000_000}])
def test_lockstep_ticks_are_exact_and_gated(ros_context: Any, fail: set[int]) -> None:
    echo = Echo(fail, context=ros_context)
    clock = _clock(ros_context, rate_hz=100.0, duration=0.5, lockstep_topics=['/echo'])
    seen: list[int] = []
    clock.create_subscription(Clock, '/clock', lambda m: seen.append(stamp_ns(m.clock)), GRAPH_QOS)
    ex = SingleThreadedExecutor(context=ros_context)
    for node in (echo, clock):
        ex.add_node(node)
    try:
        spin_until(ex, lambda: clock.done and len(echo.ticks) == 51)
        want = [k * 10_000_000 for k in range(51)]
        assert echo.ticks == want                         # every tick once, in order, none skipped
        spin_until(ex, lambda: len(seen) == 51)
        assert seen == want
        assert echo.published['/echo'] == 51 - len(fail)
        assert echo.diagnostics.errors == len(fail)
    finally:
        ex.shutdown()
        echo.destroy_node()
        clock.destroy_node()


def test_free_running_clock_publishes_all_ticks(ros_context: Any) -> None:
    clock = _clock(ros_context, rate_hz=50.0, duration=1.0, lockstep=False)
    seen: list[int] = []
    clock.create_subscription(Clock, '/clock', lambda m: seen.append(stamp_ns(m.clock)), GRAPH_QOS)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(clock)
    try:
        spin_until(ex, lambda: clock.done and len(seen) == 51)
        assert seen == [k * 20_000_000 for k in range(51)]
    finally:
        ex.shutdown()
        clock.destroy_node()


def test_bad_clock_parameters_are_refused(ros_context: Any) -> None:
    with pytest.raises(ValueError, match=r'duration = -1.0 s: must be > 0'):
        _clock(ros_context, duration=-1.0)
    with pytest.raises(ValueError, match='whole number of nanoseconds'):
        period_ns(7e9)

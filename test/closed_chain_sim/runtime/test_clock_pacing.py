"""The paced clock (parameter ``rate``): lockstep ticks held to the wall clock, the lag measured."""

from __future__ import annotations

import time
from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from helpers.rosnodes import Echo, sim_clock
from helpers.rosutil import spin_until
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock

from closed_chain_sim.runtime.clock.ticks import stamp_ns
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS

pytestmark = [pytest.mark.ros]


def test_a_paced_clock_never_runs_ahead_of_the_wall_clock_and_reports_its_lag(ros_context: Any) -> None:
    rate = 2.0  # sim seconds per wall second
    echo = Echo(set(), context=ros_context)
    clock = sim_clock(ros_context, rate_hz=100.0, duration=1.0, lockstep_topics=['/echo'], rate=rate,
                      lag_report_period=0.25)
    seen: list[tuple[int, float]] = []  # (tick [ns], wall s when it arrived)
    reports: list[DiagnosticArray] = []
    clock.create_subscription(Clock, '/clock', lambda m: seen.append((stamp_ns(m.clock), time.monotonic())),
                              GRAPH_QOS)
    clock.create_subscription(DiagnosticArray, '/diagnostics', reports.append, GRAPH_QOS)
    ex = SingleThreadedExecutor(context=ros_context)
    for node in (echo, clock):
        ex.add_node(node)
    try:
        spin_until(ex, lambda: clock.done and len(seen) == 101)
        spin_until(ex, lambda: len(reports) >= 5)
    finally:
        ex.shutdown()
        echo.destroy_node()
        clock.destroy_node()
    assert [t for t, _ in seen] == [k * 10_000_000 for k in range(101)]
    wall0 = clock.wall0  # when tick 0 went out (its arrival here may be later on a loaded machine)
    # tick k arrives no earlier than t_k / rate after tick 0 went out (1 ms for the timer's own timing)
    assert all(wall - wall0 >= t * 1e-9 / rate - 1e-3 for t, wall in seen)
    assert seen[-1][1] - wall0 >= 0.5 - 1e-3
    # the lag reports: one per 0.25 s of sim time, OK level, lag within the max, stamped at their tick
    statuses = [(stamp_ns(r.header.stamp), s) for r in reports for s in r.status]
    assert [t for t, _ in statuses] == [0, 250_000_000, 500_000_000, 750_000_000, 1_000_000_000]
    for _, s in statuses:
        values = {kv.key: float(kv.value) for kv in s.values}
        assert 0.0 <= values['lag_s'] <= values['max_lag_s'] and s.message.startswith('paced at rate 2: tick')
    assert 0.0 <= clock.lag <= clock.max_lag

"""The lockstep window: the clock publishes tick k + 1 while fewer than ``window`` published ticks are
incomplete; ``window = 1`` is strict lockstep. A failure report completes its tick as a message does.
Once the window was full, it takes new ticks only after ``refill`` of them completed, then all at once."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import pytest
from geometry_msgs.msg import PointStamped
from helpers.rosnodes import sim_clock
from helpers.rosutil import spin_until
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock

from closed_chain_sim.runtime.clock.ticks import stamp, stamp_ns
from closed_chain_sim.runtime.nodes.diagnostics import DiagnosticsReporter
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.ticked_node import TickedNode
from closed_chain_sim.runtime.wire.messages import header

pytestmark = [pytest.mark.ros]

DT = 10_000_000


class Held(TickedNode):
    """Takes every tick and answers only when told (:meth:`answer`), so a test controls which ticks
    are complete."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('held', **kwargs)
        self.ticks: list[int] = []
        self.pub = self.create_publisher(PointStamped, '/gate', GRAPH_QOS)
        self.diagnostics = DiagnosticsReporter(self, ok_period=0.0)

    def on_tick(self, t_ns: int) -> None:
        self.ticks.append(t_ns)

    def answer(self, k: int) -> None:
        self.publish(self.pub, PointStamped(header=header(k * DT)))

    def fail(self, k: int) -> None:
        self.diagnostics.error(f'cannot do tick {k}', stamp(k * DT))


@contextmanager
def _graph(ctx: Any, window: int, refill: int = 1) -> Iterator[tuple[Held, Any, SingleThreadedExecutor, list[int]]]:
    """The held node and a lockstep clock gated on it, spun by one executor; torn down after."""
    held = Held(context=ctx)
    clock = sim_clock(ctx, rate_hz=100.0, duration=0.2, lockstep_topics=['/gate'], window=window, refill=refill)
    seen: list[int] = []
    clock.create_subscription(Clock, '/clock', lambda m: seen.append(stamp_ns(m.clock)), GRAPH_QOS)
    ex = SingleThreadedExecutor(context=ctx)
    for node in (held, clock):
        ex.add_node(node)
    try:
        yield held, clock, ex, seen
    finally:
        ex.shutdown()
        held.destroy_node()
        clock.destroy_node()


def _settle(ex: SingleThreadedExecutor) -> None:
    for _ in range(20):
        ex.spin_once(timeout_sec=0.01)


def test_window_publishes_w_ticks_ahead_of_the_oldest_incomplete(ros_context: Any) -> None:
    with _graph(ros_context, window=4) as (held, clock, ex, seen):
        spin_until(ex, lambda: len(held.ticks) == 4)
        _settle(ex)
        assert held.ticks == [0, DT, 2 * DT, 3 * DT] and clock.tick == 3 and clock.completed == -1
        held.answer(2)                      # a later tick's message completes the ticks up to it (stamps)
        spin_until(ex, lambda: len(held.ticks) == 7)
        _settle(ex)
        assert clock.completed == 2 and clock.tick == 6
        held.fail(3)                        # a failure report completes its tick too
        spin_until(ex, lambda: len(held.ticks) == 8)
        _settle(ex)
        assert clock.completed == 3 and clock.tick == 7 and sorted(clock.failures) == [3]
        held.answer(20)                     # the last tick: done, nothing published past it
        spin_until(ex, lambda: clock.done and len(seen) == 21)
        _settle(ex)
        assert seen == [k * DT for k in range(21)] and clock.tick == 20 and clock.completed == 20


def test_window_1_is_strict_lockstep(ros_context: Any) -> None:
    with _graph(ros_context, window=1) as (held, clock, ex, seen):
        for k in range(5):
            spin_until(ex, lambda k=k: len(held.ticks) == k + 1)
            _settle(ex)
            assert held.ticks == [j * DT for j in range(k + 1)] and clock.tick == k  # nothing ahead
            held.answer(k)
        spin_until(ex, lambda: len(seen) == 6)


def test_a_full_window_refills_once_refill_ticks_completed_then_at_once(ros_context: Any) -> None:
    with _graph(ros_context, window=6, refill=3) as (held, clock, ex, seen):
        spin_until(ex, lambda: len(held.ticks) == 6)
        _settle(ex)
        assert clock.tick == 5 and clock.completed == -1          # full
        held.answer(1)                                            # 2 complete: fewer than refill, nothing new
        _settle(ex)
        assert clock.tick == 5 and clock.completed == 1 and len(held.ticks) == 6
        held.answer(2)                                            # the third: 3 ticks go out together
        spin_until(ex, lambda: len(held.ticks) == 9)
        _settle(ex)
        assert clock.tick == 8 and clock.completed == 2
        held.answer(20)
        spin_until(ex, lambda: clock.done and len(seen) == 21)
        assert seen == [k * DT for k in range(21)]                # every tick once, in order


def test_refill_is_at_most_the_window(ros_context: Any) -> None:
    with _graph(ros_context, window=2, refill=16) as (held, clock, ex, _):
        spin_until(ex, lambda: len(held.ticks) == 2)
        held.answer(0)
        _settle(ex)
        assert clock.tick == 1                                    # 1 of 2 complete: waits for the window
        held.answer(1)
        spin_until(ex, lambda: len(held.ticks) == 4)
        assert clock.refill == 2 and clock.tick == 3

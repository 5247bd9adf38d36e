"""TickBatcher: the complete ticks queued while an executor delivers are handed over together, in
order, at most ``max_batch`` at a time (docs/decisions/speed-batching-nodes.md)."""

from __future__ import annotations

from typing import Any

import pytest
from geometry_msgs.msg import PointStamped
from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node

from closed_chain_sim.runtime.clock.ticks import stamp_ns
from closed_chain_sim.runtime.nodes.batching import Tick, TickBatcher
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.wire.messages import header

pytestmark = [pytest.mark.ros]

DT = 10_000_000


class Batched(Node):
    """Queues every received stamp as a complete tick and records the batches handed over."""

    def __init__(self, max_batch: int, **kwargs: Any) -> None:
        super().__init__('batched', **kwargs)
        self.batches: list[list[int]] = []
        self.batcher = TickBatcher(self, self.on_batch, max_batch)
        self.create_subscription(PointStamped, '/in', self.on_msg, GRAPH_QOS)
        self.pub = self.create_publisher(PointStamped, '/in', GRAPH_QOS)

    def on_msg(self, msg: PointStamped) -> None:
        self.batcher.add(stamp_ns(msg.header.stamp), {'/in': msg})

    def on_batch(self, ticks: list[Tick]) -> None:
        assert all(t == stamp_ns(g['/in'].header.stamp) for t, g in ticks)
        self.batches.append([t // DT for t, _ in ticks])


def _run(ctx: Any, executor: Any, max_batch: int, n: int) -> Batched:
    node = Batched(max_batch, context=ctx)
    executor.add_node(node)
    for _ in range(20):  # the publisher and the subscription of one node match at once; settle anyway
        executor.spin_once(timeout_sec=0.005)
    for k in range(n):
        node.pub.publish(PointStamped(header=header(k * DT)))
    for _ in range(4 * n + 20):
        executor.spin_once(timeout_sec=0.005)
    return node


def test_events_executor_hands_over_what_was_delivered_meanwhile(ros_context: Any) -> None:
    """Seven messages published before the executor runs: one batch of the seven, in order."""
    node = _run(ros_context, EventsExecutor(context=ros_context), max_batch=64, n=7)
    assert node.batches == [list(range(7))]
    assert (node.batcher.batches, node.batcher.ticks) == (1, 7)


def test_a_full_queue_is_handed_over_at_once(ros_context: Any) -> None:
    """max_batch 3: batches of at most 3, every tick once, in order."""
    node = _run(ros_context, EventsExecutor(context=ros_context), max_batch=3, n=8)
    assert [k for b in node.batches for k in b] == list(range(8))
    assert max(len(b) for b in node.batches) == 3
    assert node.batches[:2] == [[0, 1, 2], [3, 4, 5]]


@pytest.mark.parametrize('kind', [SingleThreadedExecutor, MultiThreadedExecutor])
def test_wait_set_executors_lose_nothing(ros_context: Any, kind: type) -> None:
    """The wait-set executors run the task next (small batches), every tick once and in order."""
    node = _run(ros_context, kind(context=ros_context), max_batch=64, n=9)
    assert [k for b in node.batches for k in b] == list(range(9))


def test_without_an_executor_the_tick_is_handed_over_at_once(ros_context: Any) -> None:
    """A node driven by hand (no executor): add() hands each tick over immediately."""
    node = Batched(8, context=ros_context)
    for k in range(3):
        node.batcher.add(k * DT, {'/in': PointStamped(header=header(k * DT))})
    assert node.batches == [[0], [1], [2]]

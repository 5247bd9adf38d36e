"""Bag recorder node: every topic of the graph (or a list) into a rosbag2 bag via rosbags.

Timestamps are sim time: a message's own stamp (``header.stamp``, or the tick of ``/clock``), else
the node's sim clock at receipt, so the bag of a lockstep run does not depend on timing.  The bag
is closed on a normal end, Ctrl-C and SIGTERM, and the per-topic counts are logged.
"""

from __future__ import annotations

from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter

from .bag_writer import BagWriter
from .convert import rclpy_type
from .node_main import run_node
from .qos import GRAPH_QOS
from .stamps import message_stamp_ns

IGNORED_TOPICS = frozenset({'/rosout', '/parameter_events'})
DRAIN_LIMIT = 1000  # messages taken per callback at most (keeps other callbacks served)


class BagRecorderNode(Node):
    """Subscribes to ``topics`` (all but /rosout and /parameter_events if empty) and records."""

    def __init__(self, **kwargs: Any) -> None:
        overrides = list(kwargs.pop('parameter_overrides', []))
        if not any(p.name == 'use_sim_time' for p in overrides):
            overrides.append(Parameter('use_sim_time', value=True))
        super().__init__('bag_recorder', parameter_overrides=overrides, **kwargs)
        output = self.declare_parameter('output', 'output/bag', ParameterDescriptor(
            description='Bag directory to create (must not exist)')).value
        storage = self.declare_parameter('storage', 'mcap', ParameterDescriptor(
            description='Storage plugin: mcap (rosbag2 default) or sqlite3')).value
        topics = self.declare_parameter('topics', [''], ParameterDescriptor(
            description='Topics to record; empty: every topic of the graph')).value
        self.wanted = [t for t in topics if t]
        self.writer = BagWriter(output, storage)
        self._subs: dict[str, Any] = {}
        self.latest: dict[str, int] = {}
        steady = RclClock(clock_type=ClockType.STEADY_TIME)
        self._discover_timer = self.create_timer(0.05, self.discover, clock=steady)

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic so far."""
        return dict(self.writer.counts)

    def discover(self) -> None:
        """Subscribe to every wanted topic whose type the graph now advertises."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or topic in IGNORED_TOPICS:
                continue
            if self.wanted and topic not in self.wanted:
                continue
            typename = types[0]
            try:
                cls = rclpy_type(typename)
                self.writer.add_topic(topic, typename)
            except (ModuleNotFoundError, AttributeError, KeyError) as err:
                self.get_logger().error(f'cannot record {topic} ({typename}): {err}',
                                        throttle_duration_sec=5.0)
                continue
            self._subs[topic] = self.create_subscription(
                cls, topic, lambda msg, t=topic: self._on_msg(t, msg), GRAPH_QOS)
        if self.wanted and set(self.wanted) <= set(self._subs):
            self._discover_timer.cancel()  # every listed topic is recorded: stop polling the graph

    def subscribed(self) -> set[str]:
        """Topics recorded so far."""
        return set(self._subs)

    def _on_msg(self, topic: str, msg: Any) -> None:
        self._record(topic, msg)
        # Drain what else is queued on this subscription now, instead of one executor wait per
        # message (rclpy rebuilds its wait set every time: ~5x the recording cost).
        sub = self._subs[topic]
        for _ in range(DRAIN_LIMIT):
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, sub.raw)
            if taken is None:
                break
            self._record(topic, taken[0])

    def _record(self, topic: str, msg: Any) -> None:
        if self.writer.closed:
            return
        t_ns = message_stamp_ns(msg)
        if t_ns is None:
            t_ns = self.get_clock().now().nanoseconds
        self.latest[topic] = max(t_ns, self.latest.get(topic, -1))
        self.writer.write(topic, msg, t_ns)

    def close(self) -> dict[str, int]:
        """Close the bag and log the per-topic counts."""
        already = self.writer.closed
        counts = self.writer.close()
        if not already:
            total = sum(counts.values())
            detail = ', '.join(f'{t}: {n}' for t, n in sorted(counts.items()))
            self.get_logger().info(f'bag {self.writer.path}: {total} messages ({detail})')
        return counts

    def destroy_node(self) -> None:
        """Close the bag, then destroy the node."""
        self.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim bag_recorder --ros-args -p output:=...``: record until stopped."""
    return run_node(BagRecorderNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

"""Bag player node: replays a rosbag2 bag to its topics at a given rate.

``rate`` scales the bag's own time line against the wall clock (1.0 = as recorded, 0 = as fast as
the subscribers take it); with ``publish_clock`` the bag timestamps are also published on
``/clock`` (a ``/clock`` topic stored in the bag is then not replayed twice).
"""

from __future__ import annotations

import time
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from .bag_reader import bag_topics, read_bag
from .convert import rclpy_type
from .node_main import run_node
from .qos import GRAPH_QOS
from .ticks import stamp


class BagPlayerNode(Node):
    """Publishes every message of ``bag`` on its recorded topic, paced by ``rate``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('bag_player', **kwargs)
        bag = self.declare_parameter('bag', '', ParameterDescriptor(description='Bag directory')).value
        self.rate = self.declare_parameter('rate', 1.0, ParameterDescriptor(
            description='Playback speed vs the wall clock; 0 = as fast as possible')).value
        self.publish_clock = self.declare_parameter('publish_clock', False, ParameterDescriptor(
            description='Publish /clock from the bag timestamps')).value
        topics = self.declare_parameter('topics', [''], ParameterDescriptor(
            description='Topics to replay; empty: all')).value
        self.wait_for_subscribers = self.declare_parameter('wait_for_subscribers', 0, ParameterDescriptor(
            description='Start once every replayed topic has this many subscribers')).value
        if not bag:
            msg = 'parameter bag: a bag directory is required'
            raise ValueError(msg)
        if self.rate < 0.0:
            msg = f'parameter rate = {self.rate!r}: must be >= 0'
            raise ValueError(msg)
        wanted = [t for t in topics if t]
        available = bag_topics(bag)
        if self.publish_clock:
            available.pop('/clock', None)
        self.records = list(read_bag(bag, [t for t in available if not wanted or t in wanted]))
        self.pubs = {t: self.create_publisher(rclpy_type(n), t, GRAPH_QOS)
                     for t, n in available.items() if not wanted or t in wanted}
        self.clock_pub = self.create_publisher(Clock, '/clock', GRAPH_QOS) if self.publish_clock else None
        self.sent = 0
        self.done = not self.records
        self._t0_bag = self.records[0].t_ns if self.records else 0
        self._wall0: float | None = None
        steady = RclClock(clock_type=ClockType.STEADY_TIME)
        self._timer = self.create_timer(0.005, self._on_timer, clock=steady)

    def _ready(self) -> bool:
        return all(p.get_subscription_count() >= self.wait_for_subscribers for p in self.pubs.values())

    def _on_timer(self) -> None:
        if self.done:
            return
        if self._wall0 is None:
            if not self._ready():
                return
            self._wall0 = time.monotonic()
        due = None if self.rate == 0.0 else (time.monotonic() - self._wall0) * self.rate * 1e9
        while self.sent < len(self.records):
            rec = self.records[self.sent]
            if due is not None and rec.t_ns - self._t0_bag > due:
                break
            if self.clock_pub is not None:
                self.clock_pub.publish(Clock(clock=stamp(rec.t_ns)))
            self.pubs[rec.topic].publish(rec.msg)
            self.sent += 1
        self.done = self.sent == len(self.records)


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim bag_player --ros-args -p bag:=...``: replay, then exit."""
    return run_node(BagPlayerNode, args, until_done=True, linger=1.0)


if __name__ == '__main__':
    raise SystemExit(main())

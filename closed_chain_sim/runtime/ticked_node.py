"""Base class of the simulation nodes: one callback per tick of ``/clock``.

Every message on ``/clock`` is one tick (the sim clock publishes integer-nanosecond ticks), so a
node does the same work for the same tick whatever the wall-clock speed of the run: this is what
makes two runs give the same bag.  Nodes run with ``use_sim_time`` forced on.
"""

from __future__ import annotations

from typing import Any

from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from .qos import GRAPH_QOS
from .ticks import stamp_ns


class TickedNode(Node):
    """A node whose work is driven by the ticks of ``/clock``; override :meth:`on_tick`."""

    def __init__(self, name: str, **kwargs: Any) -> None:
        overrides = list(kwargs.pop('parameter_overrides', []))
        if not any(p.name == 'use_sim_time' for p in overrides):
            overrides.append(Parameter('use_sim_time', value=True))
        super().__init__(name, parameter_overrides=overrides, **kwargs)
        self.published: dict[str, int] = {}
        self._last_tick_ns: int | None = None
        self._clock_sub = self.create_subscription(Clock, '/clock', self._on_clock, GRAPH_QOS)

    def _on_clock(self, msg: Clock) -> None:
        t_ns = stamp_ns(msg.clock)
        if self._last_tick_ns is not None and t_ns <= self._last_tick_ns:
            return  # a repeated or older tick: already handled
        self._last_tick_ns = t_ns
        self.on_tick(t_ns)

    def on_tick(self, t_ns: int) -> None:
        """Handle the tick at sim time ``t_ns`` [ns]."""

    def publish(self, publisher: Any, msg: Any) -> None:
        """Publish and count (the recorder's 'nothing lost' check compares these counts)."""
        publisher.publish(msg)
        self.published[publisher.topic_name] = self.published.get(publisher.topic_name, 0) + 1

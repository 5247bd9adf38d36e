"""Base class of the simulation nodes: one callback per tick of ``/clock`` (nodes that override
:meth:`TickedNode.on_tick`), or message-driven work keyed on the input stamps.

Every message on ``/clock`` is one tick (the sim clock publishes integer-nanosecond ticks), so a
node does the same work for the same tick whatever the wall-clock speed of the run: this is what
makes two runs give the same bag.  Nodes run with ``use_sim_time`` forced on.

Each tick is handled once: a repeated or older ``/clock`` message (a second clock publisher, a
replay that loops) is ignored, so a node's outputs stay one message per tick.  Subscriptions accept
standard publishers (:mod:`closed_chain_sim.runtime.nodes.qos`): ``/clock`` best effort, inputs reliable
and volatile; with the parameter ``transient_local_inputs`` (set by the runner for ``--processes``)
both are transient-local instead, so a node also receives what the graph published before it matched.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from ..clock.ticks import stamp_ns
from .qos import clock_qos, input_qos
from .ros_node import RosNode

TRANSIENT_LOCAL_INPUTS = 'transient_local_inputs'


class TickedNode(RosNode):
    """A node whose work is driven by the ticks of ``/clock``; override :meth:`on_tick`."""

    def __init__(self, name: str, **kwargs: Any) -> None:
        overrides = list(kwargs.pop('parameter_overrides', []))
        if not any(p.name == 'use_sim_time' for p in overrides):
            overrides.append(Parameter('use_sim_time', value=True))
        super().__init__(name, parameter_overrides=overrides, **kwargs)
        self.published: dict[str, int] = {}
        self._last_tick_ns: int | None = None
        transient_local = self.declare_parameter(TRANSIENT_LOCAL_INPUTS, False, ParameterDescriptor(
            description='Subscribe /clock and inputs reliable + transient-local (only the suite\'s own '
                        'publishers match; nothing published before matching is missed); '
                        'false: accept standard publishers (best-effort /clock, volatile inputs)',
            read_only=True)).value
        self.input_qos = input_qos(bool(transient_local))
        # Only a node that works per tick (overrides on_tick) takes /clock itself; a message-driven
        # node (outputs stamped like its inputs) has its sim time from rclpy's time source alone,
        # so no tick wakes it for nothing (docs/decisions/speed-clock-deliveries.md).
        self._clock_sub = None
        if type(self).on_tick is not TickedNode.on_tick:
            self._clock_sub = self.create_subscription(Clock, '/clock', self._on_clock,
                                                       clock_qos(bool(transient_local)))

    def subscribe(self, msg_type: Any, topic: str, callback: Callable[[Any], None]) -> Any:
        """Subscribe an input of the node with the node's input QoS."""
        return self.create_subscription(msg_type, topic, callback, self.input_qos)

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

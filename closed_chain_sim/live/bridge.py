"""The run's side of the live view: what the recorder writes goes to the live server, what a viewer
publishes goes into the graph (the rclpy half of :mod:`closed_chain_sim.live`; docs/live.md).

The runner (``--live``) starts one :class:`LiveBridge` beside the recorder and taps the recorder:
every message it writes to the bag — every recorded topic, ``/clock``, the markers, the robot
description (latched: re-sent to each new viewer), ``/diagnostics`` — is sent to the viewers as
written, CDR stamped with its log time, so the viewers decode exactly the bag's messages; each
``/clock`` tick is also the viewers' time. A viewer's message on one of the graph's inputs (the
graph's ``inputs``: e.g. ``/octopod/cmd_vel`` as ``geometry_msgs/msg/Twist``) is queued by the
server's thread and published into the graph from the executor (a default-QoS publisher: reliable,
volatile), as a teleop node would.
"""

from __future__ import annotations

import queue
from collections.abc import Mapping
from typing import Any

from rclpy.clock import Clock as RclClock
from rclpy.clock import ClockType
from rclpy.qos import QoSProfile

from closed_chain_sim.runtime.nodes.ros_node import RosNode
from closed_chain_sim.runtime.wire.convert import rclpy_type
from closed_chain_sim.runtime.wire.typestore import suite_typestore

from .schemas import topic_schema
from .server import LOOPBACK, ClientMessage, LiveServer

__all__ = ['CLOCK_TOPIC', 'LiveBridge', 'start_live']

CLOCK_TOPIC = '/clock'
#: wall period of handing the viewers' messages to the graph [s]
DRAIN_PERIOD = 0.01


class LiveBridge(RosNode):
    """Recorder tap → live server; viewer messages on the graph's inputs → ROS publishers.

    Args:
        server: the live server (its ``accept`` are the graph's inputs).
        inputs: topic → accepted ROS 2 types of the graph's inputs (the first one is published).
        latched: the graph's latched topics (sent again to each viewer that subscribes).
        kwargs: rclpy ``Node`` arguments (``context``).
    """

    def __init__(self, server: LiveServer, inputs: Mapping[str, tuple[str, ...]], latched: tuple[str, ...] = (),
                 **kwargs: Any) -> None:
        super().__init__('live_bridge', **kwargs)
        self.server = server
        self.latched = set(latched)
        self.store = suite_typestore()
        self.received: queue.SimpleQueue[ClientMessage] = queue.SimpleQueue()
        self.forwarded: dict[str, int] = {}  # viewer messages published into the graph, per topic
        self.pubs = {topic: self.create_publisher(rclpy_type(types[0]), topic, QoSProfile(depth=10))
                     for topic, types in inputs.items()}
        steady = RclClock(clock_type=ClockType.STEADY_TIME)
        self._drain = self.create_timer(DRAIN_PERIOD, self.drain, clock=steady)

    def advertise(self, topic: str, typename: str) -> None:
        """Offer ``topic`` to the viewers (once)."""
        if topic not in self.server.topics:
            self.server.advertise(topic_schema(self.store, topic, typename, latched=topic in self.latched))

    def tap(self, topic: str, typename: str, data: bytes, t_ns: int) -> None:
        """The recorder wrote one message: send it as written (and a tick as the viewers' time)."""
        self.advertise(topic, typename)
        self.server.publish(topic, data, t_ns)
        if topic == CLOCK_TOPIC:
            self.server.publish_time(t_ns)

    def drain(self) -> None:
        """Publish the viewers' queued messages into the graph (on the executor's thread)."""
        while True:
            try:
                msg = self.received.get_nowait()
            except queue.Empty:
                return
            pub = self.pubs.get(msg.topic)
            if pub is not None:
                pub.publish(msg.data)
                self.forwarded[msg.topic] = self.forwarded.get(msg.topic, 0) + 1


def start_live(inputs: Mapping[str, tuple[str, ...]], latched: tuple[str, ...], *, port: int, host: str,
               name: str, context: Any) -> LiveBridge:
    """Start a live server and its bridge node: a host other than loopback is the user's explicit
    choice (``--live-host``).

    Raises:
        ParameterError: a bad port; RuntimeError: the port cannot be bound (e.g. in use).
    """
    received: queue.SimpleQueue[ClientMessage] = queue.SimpleQueue()
    server = LiveServer(port=port, host=host, allow_remote=host != LOOPBACK, name=name, accept=dict(inputs),
                        on_message=received.put)
    try:
        bridge = LiveBridge(server, inputs, latched, context=context, start_parameter_services=False)
    except Exception:
        server.stop()
        raise
    bridge.received = received
    return bridge

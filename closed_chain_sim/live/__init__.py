"""Live view and driving of a run over the Foxglove WebSocket protocol (no rclpy here).

:class:`LiveServer` advertises each recorded topic with its ROS 2 schema, sends the run's CDR
messages stamped in sim time, and hands messages a viewer publishes (the Teleop panel's
``cmd_vel``) to a callback. :func:`topic_schema` builds a topic's schema from the suite's typestore.
How to connect and drive: docs/live.md.
"""

from .schemas import CDR, ROS2MSG, MsgdefSource, TopicSchema, topic_schema
from .server import DEFAULT_PORT, LOOPBACK, SUBPROTOCOL, ClientMessage, HandshakeHint, LiveServer

__all__ = [
    'CDR', 'DEFAULT_PORT', 'LOOPBACK', 'ROS2MSG', 'SUBPROTOCOL', 'ClientMessage', 'HandshakeHint', 'LiveServer',
    'MsgdefSource', 'TopicSchema', 'topic_schema',
]

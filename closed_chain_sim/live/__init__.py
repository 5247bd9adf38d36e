"""Live view and driving of a run over the Foxglove WebSocket protocol (no rclpy here).

:class:`LiveServer` advertises each recorded topic with its ROS 2 schema, sends the run's CDR
messages stamped in sim time, and hands messages a viewer publishes (the Teleop panel's
``cmd_vel``) to a callback. :func:`topic_schema` builds a topic's schema from the suite's typestore.
:mod:`.bridge` (the rclpy side, imported only for a live run) taps the runner's recorder into the
server and publishes viewers' commands into the graph; ``python -m closed_chain_sim.live --robot
<name>`` starts a robot's live run. How to connect and drive: docs/live.md.
"""

from .schemas import CDR, ROS2MSG, MsgdefSource, TopicSchema, topic_schema
from .server import DEFAULT_PORT, LOOPBACK, SUBPROTOCOL, ClientMessage, HandshakeHint, LiveServer

__all__ = [
    'CDR', 'DEFAULT_PORT', 'LOOPBACK', 'ROS2MSG', 'SUBPROTOCOL', 'ClientMessage', 'HandshakeHint', 'LiveServer',
    'MsgdefSource', 'TopicSchema', 'topic_schema',
]

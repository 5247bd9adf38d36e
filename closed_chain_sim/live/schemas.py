"""ROS 2 message definitions as the Foxglove WebSocket protocol carries them (``ros2msg`` schemas).

A channel of a ROS 2 topic is advertised with ``encoding: cdr``, ``schemaEncoding: ros2msg``, the
type name (``geometry_msgs/msg/Twist``) and the *full* message definition: the type's own ``.msg``
text followed by every type it uses, each after a line of ``=`` and ``MSG: <type>`` — the text
rosbag2 embeds in an MCAP bag and that a viewer needs to decode the CDR bytes. The suite's rosbags
typestore writes that text (``Typestore.generate_msgdef``), and a bag carries it per connection, so
a channel can be advertised from either without this package importing rosbags.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from closed_chain_sim.core.errors import ParameterError

#: message encoding of ROS 2 messages on the wire and in the protocol's Advertise
CDR = 'cdr'
#: schema encoding of a ROS 2 ``.msg`` definition (with its dependencies) in the protocol and in MCAP
ROS2MSG = 'ros2msg'


class MsgdefSource(Protocol):
    """What gives the ``ros2msg`` text of a type: the rosbags typestore (``generate_msgdef``)."""

    def generate_msgdef(self, typename: str, ros_version: int = 2) -> tuple[str, str]:
        """(full definition text, hash) of ``typename``."""
        ...


@dataclass(frozen=True, slots=True)
class TopicSchema:
    """One topic as it is advertised: name, ROS 2 type and the full ``ros2msg`` definition.

    Attributes:
        topic: the ROS topic name, e.g. ``/octopod/module1/pose``.
        msgtype: the ROS 2 type, ``pkg/msg/Name``.
        definition: the ``ros2msg`` text (the type's fields, then its dependencies).
        latched: re-sent to every new subscriber (a transient-local topic published once, such as
            ``/robot_description``).
    """

    topic: str
    msgtype: str
    definition: str
    latched: bool = False

    def __post_init__(self) -> None:
        if not self.topic.startswith('/'):
            msg = f'topic {self.topic!r}: expected an absolute ROS topic name (starting with /)'
            raise ParameterError(msg)
        parts = self.msgtype.split('/')
        if len(parts) != 3 or parts[1] != 'msg' or not all(parts):
            msg = f'topic {self.topic}: message type {self.msgtype!r} is not of the form pkg/msg/Name'
            raise ParameterError(msg)


def topic_schema(source: MsgdefSource, topic: str, msgtype: str, *, latched: bool = False) -> TopicSchema:
    """The schema of ``topic`` with the definition of ``msgtype`` from ``source`` (a typestore).

    Raises:
        ParameterError: the type is unknown to the source, or a malformed topic or type name.
    """
    schema = TopicSchema(topic, msgtype, '', latched)  # checks the names first
    try:
        definition, _ = source.generate_msgdef(msgtype, ros_version=2)
    except Exception as err:  # rosbags' TypesysError: this package does not import rosbags
        msg = f'topic {topic}: message type {msgtype!r} is not in the typestore ({err})'
        raise ParameterError(msg) from err
    return TopicSchema(schema.topic, schema.msgtype, definition, latched)

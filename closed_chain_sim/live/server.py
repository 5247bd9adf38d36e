"""Live view of a run: a Foxglove WebSocket server on the ``foxglove-sdk`` package.

Foxglove and Lichtblick connect to a *Foxglove WebSocket* data source (protocol spec:
``foxglove/ws-protocol``, ``docs/spec.md``). This module is a thin layer on the SDK's server
(``foxglove.start_server``) that serves what a run records:

* one channel per topic, advertised with its ROS 2 schema (``encoding: cdr``, ``schemaEncoding:
  ros2msg``, the full message definition from the suite's typestore or the bag), so the viewer
  decodes the suite's own messages as well as the standard ones;
* the CDR payloads, stamped in sim time (the message's log time = the tick in ns), and the sim
  time itself (the protocol's ``time`` capability), so the viewer's clock is the run's clock;
* messages that a client publishes (the protocol's ``clientPublish``: the Teleop panel sends a
  ``geometry_msgs/msg/Twist`` on the topic it is set to), handed to a callback — only on the topics
  and types the caller accepts, in CDR; anything else is refused with one warning in the log.

The SDK's server accepts only the WebSocket subprotocol ``foxglove.sdk.v1`` and answers HTTP 400
("Missing expected sec-websocket-protocol header") to a viewer that offers only the older
``foxglove.websocket.v1`` (Foxglove Studio 1.x, Lichtblick up to 1.21). The SDK logs that as
"handshake failed"; :class:`HandshakeHint` adds to that log line what it means, so the refusal is
visible where the user looks (docs/live.md; docs/decisions/live-foxglove-sdk-server.md).

The server binds to 127.0.0.1 unless told otherwise (``host``). Callbacks from the SDK run on its
own threads: ``on_message`` must hand the message on (e.g. to a queue), not block.

# code         meaning                                                  unit
# stamp_ns     sim time of a message (log time in the protocol)          ns
# port         TCP port (0: the OS picks a free one, see LiveServer.port)  —
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import foxglove
from foxglove import Channel, Context, Schema
from foxglove.websocket import Capability, ChannelView, Client, ClientChannel, ServerListener

from closed_chain_sim.core.errors import ParameterError

from .schemas import CDR, ROS2MSG, TopicSchema

LOOPBACK = '127.0.0.1'
DEFAULT_PORT = 8765
#: the WebSocket subprotocol the SDK's server speaks (the only one it accepts)
SUBPROTOCOL = 'foxglove.sdk.v1'
#: the SDK's logger of the server (connections, handshakes)
SDK_SERVER_LOGGER = 'foxglove.websocket.server'

_log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class ClientMessage:
    """A message a viewer published (the protocol's Client Message Data), as accepted.

    Attributes:
        topic: the topic the client advertised, e.g. ``/octopod/cmd_vel``.
        msgtype: its schema name, e.g. ``geometry_msgs/msg/Twist``.
        data: the CDR bytes (4-byte encapsulation header first).
        client_id: the SDK's id of the connection.
    """

    topic: str
    msgtype: str
    data: bytes
    client_id: int


class HandshakeHint(logging.Filter):
    """Adds the reason to the SDK's "handshake failed" log line (its own text names none)."""

    HINT = (f' (this server speaks only the WebSocket subprotocol {SUBPROTOCOL}: a viewer that offers only '
            'foxglove.websocket.v1 — Foxglove Studio 1.x, Lichtblick 1.21 or older — is refused with HTTP 400; '
            'use a current Foxglove or Lichtblick, see docs/live.md)')

    def filter(self, record: logging.LogRecord) -> bool:
        """Append :attr:`HINT` to a "handshake failed" record; pass every record on."""
        text = record.getMessage()
        if 'handshake failed' in text and self.HINT not in text:
            record.msg, record.args = text + self.HINT, None
        return True


_HINT = HandshakeHint()


def _check_host(host: str, allow_remote: bool) -> None:
    if host in (LOOPBACK, 'localhost', '::1') or host.startswith('127.'):
        return
    if not allow_remote:
        msg = (f'host {host!r}: the live server binds to loopback ({LOOPBACK}) unless allow_remote is set; '
               'a viewer on another machine then reaches every topic and can publish commands')
        raise ParameterError(msg)


class LiveServer(ServerListener):
    """Serve topics to Foxglove/Lichtblick over the Foxglove WebSocket protocol (module docstring).

    It is its own SDK listener (``ServerListener``: subscriptions, client channels and data).

    Args:
        topics: the topics to advertise (more can be added with :meth:`advertise`).
        port: TCP port (0: any free port; read it back from :attr:`port`).
        host: the address to bind (default loopback).
        allow_remote: permit a non-loopback ``host``.
        name: the server name a viewer shows.
        accept: client-published topics accepted, topic → allowed message types
            (e.g. ``{'/octopod/cmd_vel': ('geometry_msgs/msg/Twist',)}``); empty: no client publishing.
        on_message: called with each accepted :class:`ClientMessage` (on an SDK thread).

    Raises:
        ParameterError: a non-loopback host without ``allow_remote``, a port outside 0..65535, or
            ``accept`` given without ``on_message``.
        RuntimeError: the SDK cannot bind the port (e.g. it is in use).
    """

    def __init__(self, topics: Iterable[TopicSchema] = (), *, port: int = DEFAULT_PORT, host: str = LOOPBACK,
                 allow_remote: bool = False, name: str = 'closed_chain_sim',
                 accept: dict[str, tuple[str, ...]] | None = None,
                 on_message: Callable[[ClientMessage], None] | None = None) -> None:
        _check_host(host, allow_remote)
        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            msg = f'port: expected an integer 0..65535, got {port!r}'
            raise ParameterError(msg)
        self.accept = dict(accept or {})
        if self.accept and on_message is None:
            msg = 'accept: client topics given but no on_message callback to hand them to'
            raise ParameterError(msg)
        self.on_message = on_message
        self.host = host
        self._lock = threading.Lock()
        self._channels: dict[str, Channel] = {}
        self._schemas: dict[str, TopicSchema] = {}
        self._latest: dict[str, tuple[bytes, int]] = {}  # latched topics: last payload and stamp
        self._subscribers: dict[str, set[int]] = {}
        self._client_channels: dict[tuple[int, int], ClientChannel] = {}
        self._refused: set[tuple[str, str]] = set()
        logging.getLogger(SDK_SERVER_LOGGER).addFilter(_HINT)
        self._context = Context()
        capabilities = [Capability.Time] + ([Capability.ClientPublish] if self.accept else [])
        self._server = foxglove.start_server(
            name=name, host=host, port=port, context=self._context, capabilities=capabilities,
            server_listener=self, supported_encodings=[CDR] if self.accept else None)
        for schema in topics:
            self.advertise(schema)

    # --- serving -----------------------------------------------------------------------------
    @property
    def port(self) -> int:
        """The TCP port the server listens on."""
        return int(self._server.port)

    @property
    def url(self) -> str:
        """``ws://host:port``, what a viewer opens."""
        return f'ws://{self.host}:{self.port}'

    def advertise(self, schema: TopicSchema) -> None:
        """Offer ``schema.topic`` to every viewer (now and later connected ones).

        Raises:
            ParameterError: the topic is already advertised with another type.
        """
        with self._lock:
            known = self._schemas.get(schema.topic)
            if known is not None:
                if known.msgtype != schema.msgtype:
                    msg = f'topic {schema.topic}: already advertised as {known.msgtype}, not {schema.msgtype}'
                    raise ParameterError(msg)
                return
            self._schemas[schema.topic] = schema
            self._channels[schema.topic] = Channel(
                schema.topic, message_encoding=CDR, context=self._context,
                schema=Schema(name=schema.msgtype, encoding=ROS2MSG, data=schema.definition.encode()))

    @property
    def topics(self) -> dict[str, TopicSchema]:
        """The advertised topics by name."""
        with self._lock:
            return dict(self._schemas)

    def publish(self, topic: str, data: bytes, stamp_ns: int) -> None:
        """Send one CDR message of an advertised topic, stamped ``stamp_ns`` (sim time).

        Raises:
            ParameterError: the topic is not advertised, or a negative stamp.
        """
        if stamp_ns < 0:
            msg = f'topic {topic}: stamp {stamp_ns} ns is negative'
            raise ParameterError(msg)
        channel = self._channels.get(topic)
        if channel is None:
            msg = f'topic {topic}: not advertised (known: {sorted(self._channels)})'
            raise ParameterError(msg)
        if self._schemas[topic].latched:
            with self._lock:
                self._latest[topic] = (data, stamp_ns)
        channel.log(data, log_time=int(stamp_ns))

    def publish_time(self, stamp_ns: int) -> None:
        """Tell every viewer the sim time (the protocol's Time message) [ns]."""
        self._server.broadcast_time(int(stamp_ns))

    def subscriber_count(self, topic: str) -> int:
        """How many viewers are subscribed to ``topic`` now."""
        with self._lock:
            return len(self._subscribers.get(topic, ()))

    def stop(self) -> None:
        """Close every connection and the listening socket."""
        self._server.stop()

    def __enter__(self) -> LiveServer:
        """The server itself."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Stop the server."""
        self.stop()

    # --- the SDK's ServerListener protocol (called on SDK threads) --------------------------------
    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        """A viewer subscribed: remember it, and re-send the last message of a latched topic."""
        with self._lock:
            self._subscribers.setdefault(channel.topic, set()).add(client.id)
            latest = self._latest.get(channel.topic)
        if latest is not None:
            self._channels[channel.topic].log(latest[0], log_time=latest[1])

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        """A viewer unsubscribed or disconnected."""
        with self._lock:
            self._subscribers.get(channel.topic, set()).discard(client.id)

    def on_client_advertise(self, client: Client, channel: ClientChannel) -> None:
        """A viewer will publish on ``channel`` (accepted or refused when its data arrives)."""
        with self._lock:
            self._client_channels[(client.id, channel.id)] = channel

    def on_client_unadvertise(self, client: Client, client_channel_id: int) -> None:
        """A viewer stopped publishing on a channel."""
        with self._lock:
            self._client_channels.pop((client.id, client_channel_id), None)

    def on_message_data(self, client: Client, client_channel_id: int, data: bytes) -> None:
        """A viewer published: hand it on if topic, type and encoding are accepted, else warn once."""
        with self._lock:
            channel = self._client_channels.get((client.id, client_channel_id))
        if channel is None:
            return
        allowed = self.accept.get(channel.topic, ())
        if channel.schema_name in allowed and channel.encoding == CDR and self.on_message is not None:
            self.on_message(ClientMessage(channel.topic, channel.schema_name, bytes(data), client.id))
            return
        key = (channel.topic, channel.schema_name)
        if key not in self._refused:
            self._refused.add(key)
            wanted = {t: list(v) for t, v in self.accept.items()} or 'none'
            _log.warning('live server: refused client messages on %s (%s, encoding %s); accepted: %s in cdr',
                         channel.topic, channel.schema_name, channel.encoding, wanted)

"""The live server against an independent client that speaks the Foxglove WebSocket protocol.

The client is written here from the protocol spec (``foxglove/ws-protocol`` ``docs/spec.md``) on the
``websockets`` package: it negotiates the subprotocol, reads Server Info and Advertise, subscribes
to every channel, reads Message Data (opcode 1: subscription id, uint64 log time, payload) and
publishes as a client (Client Advertise + Client Message Data, opcode 1: channel id, payload). The
messages come from a bag written by the suite's recorder code (rosbags), are served with the
definitions the bag embeds (read with the ``mcap`` library), and are decoded on the client side
with ``mcap-ros2-support`` from the advertised schema only. Everything stays on 127.0.0.1.
"""

from __future__ import annotations

import asyncio
import json
import logging
import queue
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import websockets
from geometry_msgs.msg import PoseStamped, Twist
from mcap.reader import make_reader
from mcap.records import Schema as McapSchema
from mcap_ros2.decoder import DecoderFactory
from std_msgs.msg import String

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.live import SUBPROTOCOL, ClientMessage, LiveServer, TopicSchema, topic_schema
from closed_chain_sim.runtime.bags.bag_writer import BagWriter
from closed_chain_sim.runtime.wire.typestore import suite_typestore
from closed_chain_sim_msgs.msg import BodyReferences

TIMEOUT = 5.0


def _bag(tmp_path: Path) -> Path:
    """A small bag: a latched String, stamped poses, the suite's own BodyReferences."""
    w = BagWriter(tmp_path / 'bag')
    w.add_topic('/robot_description', 'std_msgs/msg/String')
    w.add_topic('/octopod/module1/pose', 'geometry_msgs/msg/PoseStamped')
    w.add_topic('/octopod/module_references', 'closed_chain_sim_msgs/msg/BodyReferences')
    w.write('/robot_description', String(data='<robot name="octopod"/>'), 0)
    for k in range(1, 4):
        t_ns = k * 10_000_000
        pose = PoseStamped()
        pose.header.stamp.nanosec = t_ns
        pose.header.frame_id = 'world'
        pose.pose.position.x, pose.pose.orientation.w = 0.01 * k, 1.0
        w.write('/octopod/module1/pose', pose, t_ns)
        refs = BodyReferences()
        refs.header.stamp.nanosec = t_ns
        refs.body_name = ['module1', 'module2']
        refs.position = [0.01 * k, 0.0, 0.2, 0.01 * k - 0.44, 0.0, 0.2]
        refs.s = 0.01 * k
        w.write('/octopod/module_references', refs, t_ns)
    w.close()
    return tmp_path / 'bag'


def _read_mcap(bag: Path) -> tuple[list[TopicSchema], list[tuple[str, int, bytes]]]:
    """Topics (with the embedded definitions) and (topic, log time, CDR) of a bag, via ``mcap``."""
    with open(next(bag.glob('*.mcap')), 'rb') as f:
        reader = make_reader(f)
        schemas, messages = {}, []
        for schema, channel, message in reader.iter_messages():
            schemas[channel.topic] = TopicSchema(channel.topic, schema.name, schema.data.decode(),
                                                 latched=channel.topic == '/robot_description')
            messages.append((channel.topic, message.log_time, message.data))
    return list(schemas.values()), messages


class Client:
    """A Foxglove WebSocket client after the protocol spec (subscribe, receive, publish)."""

    def __init__(self, ws: Any) -> None:
        self.ws = ws
        self.channels: dict[int, dict[str, Any]] = {}
        self.by_sub: dict[int, int] = {}

    async def handshake(self) -> dict[str, Any]:
        info = json.loads(await asyncio.wait_for(self.ws.recv(), TIMEOUT))
        assert info['op'] == 'serverInfo'
        return info

    async def read_advertise(self, n: int) -> None:
        while len(self.channels) < n:
            msg = json.loads(await asyncio.wait_for(self.ws.recv(), TIMEOUT))
            if msg['op'] == 'advertise':
                self.channels.update({c['id']: c for c in msg['channels']})

    async def subscribe_all(self) -> None:
        subs = [{'id': 100 + i, 'channelId': cid} for i, cid in enumerate(sorted(self.channels))]
        self.by_sub = {s['id']: s['channelId'] for s in subs}
        await self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))

    async def receive(self, n: int) -> list[tuple[str, int, bytes]]:
        out = []
        while len(out) < n:
            frame = await asyncio.wait_for(self.ws.recv(), TIMEOUT)
            if isinstance(frame, bytes) and frame[0] == 0x01:  # Message Data
                sub, log_time = struct.unpack_from('<IQ', frame, 1)
                out.append((self.channels[self.by_sub[sub]]['topic'], log_time, frame[13:]))
        return out

    async def publish(self, channel_id: int, topic: str, msgtype: str, payload: bytes) -> None:
        channel = {'id': channel_id, 'topic': topic, 'encoding': 'cdr', 'schemaName': msgtype,
                   'schemaEncoding': 'ros2msg'}
        await self.ws.send(json.dumps({'op': 'advertise', 'channels': [channel]}))
        await self.ws.send(b'\x01' + struct.pack('<I', channel_id) + payload)


def _wait(predicate: Any, what: str) -> Any:
    async def poll() -> None:
        for _ in range(int(TIMEOUT / 0.01)):
            if predicate():
                return
            await asyncio.sleep(0.01)
        pytest.fail(f'timed out waiting for {what}')
    return poll()


def test_client_receives_every_channel_and_the_bag_messages(tmp_path: Path) -> None:
    schemas, messages = _read_mcap(_bag(tmp_path))
    decoders = DecoderFactory()
    with LiveServer(schemas, port=0) as server:
        assert server.host == '127.0.0.1'
        # the latched description is published before anybody connects
        topic, t_ns, data = next(m for m in messages if m[0] == '/robot_description')
        server.publish(topic, data, t_ns)

        async def run() -> list[tuple[str, int, bytes]]:
            async with websockets.connect(server.url, subprotocols=[SUBPROTOCOL]) as ws:
                assert ws.subprotocol == SUBPROTOCOL
                client = Client(ws)
                info = await client.handshake()
                assert 'time' in info['capabilities']
                assert 'clientPublish' not in info['capabilities']  # nothing accepted: no publishing offered
                await client.read_advertise(len(schemas))
                adv = {c['topic']: c for c in client.channels.values()}
                assert set(adv) == {s.topic for s in schemas}
                for s in schemas:
                    assert adv[s.topic]['encoding'] == 'cdr'
                    assert adv[s.topic]['schemaEncoding'] == 'ros2msg'
                    assert (adv[s.topic]['schemaName'], adv[s.topic]['schema']) == (s.msgtype, s.definition)
                await client.subscribe_all()
                await _wait(lambda: all(server.subscriber_count(s.topic) == 1 for s in schemas), 'subscriptions')
                for topic, t_ns, data in messages:
                    if topic != '/robot_description':
                        server.publish(topic, data, t_ns)
                return await client.receive(len(messages))

        received = asyncio.run(run())
    # every message of the bag arrives, with its sim-time stamp and its very bytes; the latched one
    # was re-sent on subscription
    assert sorted(received) == sorted(messages)
    # and the client decodes it from the advertised schema alone
    adv_schema = {s.topic: McapSchema(id=i + 1, name=s.msgtype, encoding='ros2msg', data=s.definition.encode())
                  for i, s in enumerate(schemas)}
    decoded = {}
    for topic, t_ns, data in received:
        decoder = decoders.decoder_for('cdr', adv_schema[topic])
        assert decoder is not None
        decoded[(topic, t_ns)] = decoder(data)
    assert decoded[('/robot_description', 0)].data == '<robot name="octopod"/>'
    pose = decoded[('/octopod/module1/pose', 20_000_000)]
    assert (pose.header.stamp.nanosec, pose.header.frame_id, pose.pose.position.x) == (20_000_000, 'world', 0.02)
    refs = decoded[('/octopod/module_references', 30_000_000)]
    assert refs.body_name == ['module1', 'module2']
    np.testing.assert_array_equal(refs.position, [0.03, 0.0, 0.2, 0.03 - 0.44, 0.0, 0.2])
    assert refs.s == 0.03


def test_client_published_twist_reaches_the_callback_and_other_topics_are_refused(
        caplog: pytest.LogCaptureFixture) -> None:
    store = suite_typestore()
    got: queue.Queue[ClientMessage] = queue.Queue()
    twist = Twist()
    twist.linear.x, twist.linear.y, twist.angular.z = 0.075, -0.01, 0.1
    payload = store.serialize_cdr(store.types['geometry_msgs/msg/Twist'](
        linear=store.types['geometry_msgs/msg/Vector3'](x=0.075, y=-0.01, z=0.0),
        angular=store.types['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.1)), 'geometry_msgs/msg/Twist')
    accept = {'/octopod/cmd_vel': ('geometry_msgs/msg/Twist', 'geometry_msgs/msg/TwistStamped')}
    with LiveServer([topic_schema(store, '/clock', 'rosgraph_msgs/msg/Clock')], port=0, accept=accept,
                    on_message=got.put) as server:

        async def run() -> None:
            async with websockets.connect(server.url, subprotocols=[SUBPROTOCOL]) as ws:
                client = Client(ws)
                info = await client.handshake()
                assert 'clientPublish' in info['capabilities'] and 'cdr' in info['supportedEncodings']
                await client.publish(1, '/octopod/other', 'geometry_msgs/msg/Twist', bytes(payload))
                await client.publish(2, '/octopod/cmd_vel', 'geometry_msgs/msg/Twist', bytes(payload))
                await _wait(lambda: not got.empty(), 'the callback')

        with caplog.at_level(logging.WARNING, logger='closed_chain_sim.live.server'):
            asyncio.run(run())
    msg = got.get_nowait()
    assert got.empty()  # the refused topic never reached it
    assert (msg.topic, msg.msgtype, msg.data) == ('/octopod/cmd_vel', 'geometry_msgs/msg/Twist', bytes(payload))
    back = store.deserialize_cdr(msg.data, 'geometry_msgs/msg/Twist')
    assert (back.linear.x, back.linear.y, back.angular.z) == (0.075, -0.01, 0.1)
    assert any('refused client messages on /octopod/other' in r.getMessage() for r in caplog.records)


def test_old_subprotocol_is_refused_with_a_visible_reason(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.INFO, logger='foxglove.websocket.server'), LiveServer(port=0) as server:

        async def run() -> None:
            with pytest.raises(websockets.exceptions.InvalidStatus, match='HTTP 400'):
                async with websockets.connect(server.url, subprotocols=['foxglove.websocket.v1']):
                    pass
            async with websockets.connect(server.url, subprotocols=['foxglove.websocket.v1', SUBPROTOCOL]) as ws:
                assert ws.subprotocol == SUBPROTOCOL  # a viewer offering both is served

        asyncio.run(run())
        server.stop()
    lines = [r.getMessage() for r in caplog.records if 'handshake failed' in r.getMessage()]
    assert len(lines) == 1
    assert 'foxglove.sdk.v1' in lines[0] and 'foxglove.websocket.v1' in lines[0] and 'HTTP 400' in lines[0]


def test_bad_arguments_are_refused_with_the_parameter_named() -> None:
    with pytest.raises(ParameterError, match=r"host '0\.0\.0\.0'.*loopback.*allow_remote"):
        LiveServer(host='0.0.0.0', port=0)
    with pytest.raises(ParameterError, match=r'port: expected an integer 0\.\.65535'):
        LiveServer(port=70000)
    with pytest.raises(ParameterError, match='accept: client topics given but no on_message'):
        LiveServer(port=0, accept={'/cmd_vel': ('geometry_msgs/msg/Twist',)})
    with pytest.raises(ParameterError, match="topic /x: message type 'foo/msg/Bar' is not in the typestore"):
        topic_schema(suite_typestore(), '/x', 'foo/msg/Bar')
    with pytest.raises(ParameterError, match='not of the form pkg/msg/Name'):
        TopicSchema('/x', 'Twist', '')
    with LiveServer(port=0) as server:
        with pytest.raises(ParameterError, match=r'topic /nope: not advertised'):
            server.publish('/nope', b'', 0)
        server.advertise(topic_schema(suite_typestore(), '/a', 'std_msgs/msg/String'))
        with pytest.raises(ParameterError, match='already advertised as std_msgs/msg/String'):
            server.advertise(topic_schema(suite_typestore(), '/a', 'geometry_msgs/msg/Twist'))

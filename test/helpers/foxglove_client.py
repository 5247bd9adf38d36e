"""A Foxglove WebSocket client written from the protocol spec (``foxglove/ws-protocol``
``docs/spec.md``) on the ``websockets`` package, independent of the server's SDK: it reads Server
Info and Advertise, subscribes, reads Message Data (opcode 1: subscription id, uint64 log time,
payload) and publishes as a client (Client Advertise + Client Message Data, opcode 1: channel id,
payload)."""

from __future__ import annotations

import asyncio
import json
import struct
from typing import Any

import pytest

TIMEOUT = 5.0


class Client:
    """A Foxglove WebSocket client after the protocol spec (subscribe, receive, publish)."""

    def __init__(self, ws: Any, timeout: float = TIMEOUT) -> None:
        self.timeout = timeout
        self.ws = ws
        self.channels: dict[int, dict[str, Any]] = {}
        self.by_sub: dict[int, int] = {}

    async def handshake(self) -> dict[str, Any]:
        info = json.loads(await asyncio.wait_for(self.ws.recv(), self.timeout))
        assert info['op'] == 'serverInfo'
        return info

    async def read_advertise(self, n: int) -> None:
        while len(self.channels) < n:
            msg = json.loads(await asyncio.wait_for(self.ws.recv(), self.timeout))
            if msg['op'] == 'advertise':
                self.channels.update({c['id']: c for c in msg['channels']})

    async def subscribe_all(self) -> None:
        subs = [{'id': 100 + i, 'channelId': cid} for i, cid in enumerate(sorted(self.channels))]
        self.by_sub = {s['id']: s['channelId'] for s in subs}
        await self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))

    async def receive(self, n: int) -> list[tuple[str, int, bytes]]:
        out = []
        while len(out) < n:
            frame = await asyncio.wait_for(self.ws.recv(), self.timeout)
            if isinstance(frame, bytes) and frame[0] == 0x01:  # Message Data
                sub, log_time = struct.unpack_from('<IQ', frame, 1)
                out.append((self.channels[self.by_sub[sub]]['topic'], log_time, frame[13:]))
        return out

    async def publish(self, channel_id: int, topic: str, msgtype: str, payload: bytes) -> None:
        channel = {'id': channel_id, 'topic': topic, 'encoding': 'cdr', 'schemaName': msgtype,
                   'schemaEncoding': 'ros2msg'}
        await self.ws.send(json.dumps({'op': 'advertise', 'channels': [channel]}))
        await self.ws.send(b'\x01' + struct.pack('<I', channel_id) + payload)


def wait_until(predicate: Any, what: str) -> Any:
    """A coroutine that polls ``predicate`` until it holds (fails the test after TIMEOUT)."""

    async def poll() -> None:
        for _ in range(int(TIMEOUT / 0.01)):
            if predicate():
                return
            await asyncio.sleep(0.01)
        pytest.fail(f'timed out waiting for {what}')
    return poll()

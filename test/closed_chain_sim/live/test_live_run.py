"""``python -m closed_chain_sim.live``: a paced live run served over the Foxglove WebSocket protocol,
driven by an independent client (:mod:`helpers.foxglove_client`), ended by SIGINT.

The client receives every recorded topic (markers and robot description included), and the
messages it receives are the bag's, byte for byte, at their log times; the Twist it publishes on
``/octopod/cmd_vel`` turns the body (heading read from the received poses); Ctrl-C closes the bag,
which holds the command as received and as applied. The kinematics graph keeps the test short:
the plant graph takes the same commands through the same trajectory node.
"""

from __future__ import annotations

import asyncio
import re
import signal
import sys
from pathlib import Path

import numpy as np
import pytest
import websockets
from geometry_msgs.msg import PoseStamped, TwistStamped
from helpers.foxglove_client import Client
from helpers.rosutil import RunnerProcess
from rclpy.serialization import deserialize_message
from scipy.spatial.transform import Rotation

from closed_chain_sim.live import SUBPROTOCOL
from closed_chain_sim.runtime.bags.bag_reader import check_bag, read_bag, read_serialized
from closed_chain_sim.runtime.wire.typestore import suite_typestore
from octopod_ros import topics
from octopod_ros.driven import DRIVEN
from octopod_ros.graph import octopod_graph
from octopod_ros.runspec import OctopodRun

pytestmark = [pytest.mark.ros, pytest.mark.slow]

LIVE = (sys.executable, '-m', 'closed_chain_sim.live')
POSE = topics.MODULE_POSE['module1']
TURN = (0.05, 0.0, 0.3)  # the client's command (vx, vy, wz)


def _twist_cdr(vx: float, vy: float, wz: float) -> bytes:
    store = suite_typestore()
    vec = store.types['geometry_msgs/msg/Vector3']
    msg = store.types['geometry_msgs/msg/Twist'](linear=vec(x=vx, y=vy, z=0.0), angular=vec(x=0.0, y=0.0, z=wz))
    return bytes(store.serialize_cdr(msg, 'geometry_msgs/msg/Twist'))


def _yaw(data: bytes) -> float:
    q = deserialize_message(data, PoseStamped).pose.orientation
    return float(Rotation.from_quat([q.x, q.y, q.z, q.w]).as_euler('ZYX')[0])


async def _drive(url: str, recorded: set[str]) -> tuple[set[str], list[tuple[str, int, bytes]], float]:
    """Connect, see every recorded topic advertised, subscribe, publish the turn; (advertised
    topics, received messages, the heading when the command was sent)."""
    async with websockets.connect(url, subprotocols=[SUBPROTOCOL]) as ws:
        client = Client(ws, timeout=30.0)
        info = await client.handshake()
        assert 'clientPublish' in info['capabilities']
        await client.read_advertise(len(recorded))
        advertised = {c['topic'] for c in client.channels.values()}
        await client.subscribe_all()
        received = await client.receive(200)  # about 0.2 s of the run
        before = [_yaw(d) for t, _, d in received if t == POSE][-1]
        await client.publish(1, topics.CMD_VEL, 'geometry_msgs/msg/Twist', _twist_cdr(*TURN))
        received += await client.receive(3000)
        return advertised, received, before


def test_live_run_is_served_driven_by_a_client_and_closed_by_sigint(tmp_path: Path, domain_id: int) -> None:
    run = OctopodRun.of(graph='kinematics', drive='cmdvel', surface='z', duration=3600.0, gait_style='balanced',
                        rate_hz=DRIVEN['rate_hz'])  # the live options' tick rate (and a process per node)
    recorded = set(octopod_graph(run).record_topics) | {'/diagnostics'}
    # the kinematics graph (a plant too slow for real time on a loaded machine); the drives' and the
    # dynamics' options back at their defaults: the live options' baseline drives, swing-pose
    # feedback and contact-QP feedforward belong to the plant graph (octopod_ros.driven)
    defaults = ['--controller', 'balance', '--feedback', 'none', '--force-distribution', 'min_norm', '--f-min', '0']
    proc = RunnerProcess(['--robot', 'octopod', '--graph', 'kinematics', *defaults, '--live-port', '0',
                          '--output-dir', str(tmp_path)], domain_id, command=LIVE)
    try:
        line = proc.wait_for('Foxglove WebSocket server on ws://127.0.0.1:')
        url = re.search(r'ws://127\.0\.0\.1:\d+', line)
        assert url is not None
        proc.wait_for('tick 0/')
        advertised, received, before = asyncio.run(_drive(url.group(0), recorded))
        proc.proc.send_signal(signal.SIGINT)
        code, out = proc.finish(timeout=60)
    finally:
        proc.kill()
    assert code == 130, out
    assert 'interrupted (the bag so far is closed)' in out
    # every recorded topic is offered, the markers and the robot description among them
    assert advertised == recorded
    assert {topics.MARKERS, topics.ROBOT_DESCRIPTION} <= {t for t, _, _ in received}
    # the client-published command turned the body (the planner turns at most 0.3 rad/s)
    after = [_yaw(d) for t, _, d in received if t == POSE][-1]
    assert after - before > 0.05, (before, after)
    # the closed bag holds what the client received, byte for byte, at the same log times
    bag = tmp_path / run.run_name()
    assert set(check_bag(bag)) == recorded
    in_bag = {(r.topic, r.t_ns, r.data) for r in read_serialized(bag)}
    assert {m for m in received if m[0] != '/diagnostics'} <= in_bag
    # ... and the command as received and as applied (stamped at the tick it took effect)
    assert any(r.topic == topics.CMD_VEL for r in read_serialized(bag, [topics.CMD_VEL]))
    applied = [r.msg for r in read_bag(bag, [topics.BODY_COMMAND])]
    assert len(applied) == 1 and isinstance(applied[0], TwistStamped)
    got = (applied[0].twist.linear.x, applied[0].twist.linear.y, applied[0].twist.angular.z)
    np.testing.assert_array_equal(got, TURN)

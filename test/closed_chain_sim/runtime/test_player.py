"""The player's clock: with ``publish_clock`` a subscriber that joins late
receives exactly one ``/clock`` per recorded tick, none missing, with the default parameters."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from helpers.rosutil import spin_until, subprocess_env
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from closed_chain_sim.runtime.bags.bag_writer import BagWriter
from closed_chain_sim.runtime.clock.ticks import stamp, stamp_ns
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.wire.messages import joint_state

pytestmark = [pytest.mark.ros]

TICKS = [k * 10_000_000 for k in range(51)]
TOPICS = [f'/joints{i}' for i in range(5)]   # several topics per tick: the old player sent a clock for each


def _run_bag(path: Path) -> Path:
    """A bag laid out as a run's: per tick a recorded /clock and five JointState topics."""
    writer = BagWriter(path)
    writer.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
    for topic in TOPICS:
        writer.add_topic(topic, 'sensor_msgs/msg/JointState')
    for t in TICKS:
        writer.write('/clock', Clock(clock=stamp(t)), t)
        for i, topic in enumerate(TOPICS):
            writer.write(topic, joint_state(t, ['a'], [float(i)]), t)
    writer.close()
    return path


@pytest.mark.parametrize('publish_clock', [True, False], ids=['publish_clock', 'recorded_clock'])
def test_late_subscriber_gets_one_clock_per_tick(tmp_path: Path, ros_context: Any, domain_id: int,
                                                 publish_clock: bool) -> None:
    import rclpy

    bag = _run_bag(tmp_path / 'bag')
    args = ['-p', 'publish_clock:=true'] if publish_clock else ['-p', 'topics:=[/clock,/joints0]']
    player = subprocess.Popen([sys.executable, '-m', 'closed_chain_sim.runtime.bags.player_node', '--ros-args',
                               '-p', f'bag:={bag}', *args],
                              env=subprocess_env(domain_id), stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(2.0)   # the player is up well before anyone listens (not part of the logic under test)
        assert player.poll() is None
        node = rclpy.create_node('listener', context=ros_context)
        clocks: list[int] = []
        joints: list[int] = []
        # A reliable, volatile subscriber (as the default QoS): it gets nothing published before it
        # matched. Its queue holds the whole replay: with the default depth of 10 a listener starved of
        # CPU for 0.1 s (3 test workers on 2 cores) drops clocks on its own side, not the player's.
        node.create_subscription(Clock, '/clock', lambda m: clocks.append(stamp_ns(m.clock)),
                                 QoSProfile(depth=len(TICKS)))
        node.create_subscription(JointState, '/joints0', lambda m: joints.append(stamp_ns(m.header.stamp)),
                                 GRAPH_QOS)
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(node)
        try:
            spin_until(ex, lambda: player.poll() is not None, timeout=60)
            ex.spin_once(timeout_sec=0.2)
        finally:
            ex.shutdown()
            node.destroy_node()
        _, err = player.communicate(timeout=30)
    finally:
        if player.poll() is None:
            player.kill()
    assert player.returncode == 0, err
    assert clocks == TICKS                      # exactly one per tick, in order, none missing
    assert joints == TICKS

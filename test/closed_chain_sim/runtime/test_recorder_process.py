"""The recorder as its own process: a clean bag on SIGTERM and on Ctrl-C (SIGINT)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from helpers.rosutil import spin_until, subprocess_env
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState

from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.wire.messages import joint_state

pytestmark = [pytest.mark.ros]


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT], ids=['SIGTERM', 'SIGINT'])
def test_recorder_closes_the_bag_on_signal(tmp_path: Path, ros_context: Any, domain_id: int,
                                           sig: signal.Signals) -> None:
    import rclpy

    bag = tmp_path / 'bag'
    proc = subprocess.Popen(
        [sys.executable, '-m', 'closed_chain_sim.runtime.bags.recorder_node', '--ros-args',
         '-p', f'output:={bag}', '-p', 'topics:=[/chatter]', '-p', 'use_sim_time:=false'],
        env=subprocess_env(domain_id), stderr=subprocess.PIPE, text=True)
    node = rclpy.create_node('talker', context=ros_context)
    pub = node.create_publisher(JointState, '/chatter', GRAPH_QOS)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    try:
        spin_until(ex, lambda: pub.get_subscription_count() > 0, timeout=30)
        sent = [joint_state(k * 1000, ['a'], [float(k)]) for k in range(20)]
        for msg in sent:
            pub.publish(msg)
        time.sleep(1.5)  # IPC delivery margin before the signal (not part of the logic under test)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
        ex.shutdown()
        node.destroy_node()
    assert proc.returncode in (0, -sig, 128 + sig)
    assert (bag / 'metadata.yaml').exists()
    got = [r.msg for r in read_bag(bag)]
    assert got == sent
    assert '/chatter: 20' in err                      # the per-topic report

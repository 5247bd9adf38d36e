"""Recorder throughput: JointState messages/s written to an MCAP bag with nothing lost.

A publisher in the same process sends bursts of ``sensor_msgs/JointState`` (four joints, the
diamond's) while the executor spins the recorder; the figure is the sustained rate of messages
received, converted from field values, serialised through the rosbags typestore and written.
Target (issue 2): >= 5,000 messages/s.  Run: ``. scripts/env.sh; python bench/bench_recorder.py``.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', '97')

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from closed_chain_sim.runtime.bag_reader import read_bag
from closed_chain_sim.runtime.convert import serialize
from closed_chain_sim.runtime.messages import joint_state
from closed_chain_sim.runtime.qos import GRAPH_QOS
from closed_chain_sim.runtime.recorder_node import BagRecorderNode
from closed_chain_sim.runtime.typestore import suite_typestore

N, BURST, TARGET = 20_000, 200, 5_000.0
NAMES = ('theta2', 'theta3', 'theta4', 'theta5')


def main() -> None:
    """Print serialisation-only and end-to-end recorder throughput."""
    msgs = [joint_state(k * 10_000_000, NAMES, [0.1 * k] * 4, [0.2] * 4) for k in range(N)]
    store = suite_typestore()
    serialize(store, msgs[0])
    t0 = time.perf_counter()
    for m in msgs[:5000]:
        serialize(store, m)
    print(f'field-value serialisation alone: {5000 / (time.perf_counter() - t0):,.0f} msg/s')

    ctx = Context()
    rclpy.init(context=ctx)
    bag = Path(tempfile.mkdtemp()) / 'bag'
    rec = BagRecorderNode(context=ctx, parameter_overrides=[
        Parameter('output', value=str(bag)), Parameter('topics', value=['/bench'])])
    talker = rclpy.create_node('talker', context=ctx)
    pub = talker.create_publisher(JointState, '/bench', GRAPH_QOS)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(rec)
    ex.add_node(talker)
    while '/bench' not in rec.subscribed() or pub.get_subscription_count() == 0:
        ex.spin_once(timeout_sec=0.05)
    t0 = time.perf_counter()
    sent = 0
    while rec.counts.get('/bench', 0) < N:
        if sent < N and sent - rec.counts.get('/bench', 0) < BURST:
            for m in msgs[sent:sent + BURST]:
                pub.publish(m)
            sent = min(N, sent + BURST)
        ex.spin_once(timeout_sec=0.01)
    elapsed = time.perf_counter() - t0
    counts = rec.close()
    got = sum(1 for _ in read_bag(bag))
    rate = N / elapsed
    print(f'recorder end to end: {N} JointState in {elapsed:.2f} s = {rate:,.0f} msg/s; '
          f'recorded {counts["/bench"]}, read back {got}, lost {N - got}')
    print(f'target >= {TARGET:,.0f} msg/s with nothing lost: {"MET" if rate >= TARGET and got == N else "NOT met"}')
    ex.shutdown()
    rec.destroy_node()
    talker.destroy_node()
    rclpy.try_shutdown(context=ctx)


if __name__ == '__main__':
    main()

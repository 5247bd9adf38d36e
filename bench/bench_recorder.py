"""Recorder throughput: JointState(72 joints) messages/s written to an MCAP bag with nothing lost.

A publisher in the same process sends bursts of the octopod's ``sensor_msgs/JointState`` (72
joints, position, velocity and effort) while the executor spins the recorder: rclpy's
EventsExecutor (the runner's default) and its single-threaded one (``--executor``; the recorder
takes one message per callback, so with the wait-set executor every message costs an executor
wait).  "Recorder alone" is
the time the executor spends draining the bursts (taking, stamping, writing; the publisher's own
serialisation is timed apart); "end to end" includes publishing.  Two paths, side by side in one
run: the recorder as it is (CDR bytes written as delivered) and with ``reencode`` (each message
decoded and re-encoded from its field values: the former path).  Every message is read back with
rosbags and compared.  Target (docs/decisions/speed-graph-goals.md): recorder alone >= 50,000
messages/s, lossless.

Run: ``. scripts/env.sh; bash scripts/netns.sh python bench/bench_recorder.py [--executor events single]``
(before / after a change: ``bench/side_by_side.py -- bench/bench_recorder.py``).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault('ROS_DOMAIN_ID', '97')

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState

from closed_chain_sim.runtime.bags.recorder_node import BagRecorderNode
from closed_chain_sim.runtime.nodes.env import force_local_dds
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.wire.messages import joint_state

N, BURST, TARGET = 20_000, 200, 50_000.0
NAMES = tuple(f'leg{i}_theta{k}' for i in range(1, 9) for k in range(1, 10))


EXECUTORS: dict[str, type[Executor]] = {'events': EventsExecutor, 'single': SingleThreadedExecutor}


def record(msgs: list[JointState], *, reencode: bool, executor: str) -> tuple[float, float, Path]:
    """Record ``msgs`` once; return (recorder-alone seconds, end-to-end seconds, bag)."""
    ctx = Context()
    rclpy.init(context=ctx)
    bag = Path(tempfile.mkdtemp()) / 'bag'
    rec = BagRecorderNode(context=ctx, parameter_overrides=[
        Parameter('output', value=str(bag)), Parameter('topics', value=['/bench']),
        Parameter('reencode', value=reencode)])
    talker = rclpy.create_node('talker', context=ctx)
    pub = talker.create_publisher(JointState, '/bench', GRAPH_QOS)
    ex = EXECUTORS[executor](context=ctx)
    ex.add_node(rec)
    ex.add_node(talker)
    try:
        while '/bench' not in rec.subscribed() or pub.get_subscription_count() == 0:
            ex.spin_once(timeout_sec=0.05)
        recording = 0.0
        t0 = time.perf_counter()
        for sent in range(BURST, N + BURST, BURST):
            for m in msgs[sent - BURST:sent]:
                pub.publish(m)
            t1 = time.perf_counter()
            while rec.writer.counts.get('/bench', 0) < min(sent, N):
                ex.spin_once(timeout_sec=0.01)
            recording += time.perf_counter() - t1
        total = time.perf_counter() - t0
        rec.close()
    finally:
        ex.shutdown()
        rec.destroy_node()
        talker.destroy_node()
        rclpy.try_shutdown(context=ctx)
    return recording, total, bag


def check(bag: Path, msgs: list[JointState]) -> str:
    """Read the bag back with rosbags: every message, in order, same stamps and positions."""
    with AnyReader([bag]) as reader:
        got: list[tuple[int, Any]] = [(t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages()]
    lost = len(msgs) - len(got)
    same = all(t == k * 10_000_000 and list(m.name) == list(NAMES) and np.array_equal(m.position, msgs[k].position)
               and np.array_equal(m.effort, msgs[k].effort) for k, (t, m) in enumerate(got))
    return f'read back {len(got)}, lost {lost}, {"content equal" if same and not lost else "CONTENT DIFFERS"}'


def main() -> None:
    """Print both paths side by side with the machine's load average, per executor."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--executor', nargs='+', default=list(EXECUTORS), choices=list(EXECUTORS))
    executors = parser.parse_args().executor
    force_local_dds()  # before any node: discovery on loopback only
    rng = np.random.default_rng(7)  # values that vary as a walk's do (constant arrays would compress away)
    phase = np.arange(72)
    msgs = [joint_state(k * 10_000_000, NAMES, np.sin(0.01 * k + phase), np.cos(0.01 * k + phase),
                        rng.normal(size=72)) for k in range(N)]
    t0 = time.perf_counter()
    for m in msgs[:5000]:
        serialize_message(m)
    print(f'JointState(72): {len(serialize_message(msgs[0]))} bytes of CDR; rclpy serialises '
          f'{5000 / (time.perf_counter() - t0):,.0f} msg/s (the publisher side, not timed below)')
    for executor in executors:
        load = os.getloadavg()
        results = {}
        for label, reencode in (('as delivered (raw CDR)', False), ('re-encoded (former path)', True)):
            recording, total, bag = record(msgs, reencode=reencode, executor=executor)
            results[label] = N / recording
            print(f'{executor:>6} {label:>26}: recorder alone {N / recording:9,.0f} msg/s, end to end '
                  f'{N / total:9,.0f} msg/s; {check(bag, msgs)}', flush=True)
        raw, old = results.values()
        print(f'{executor:>6} speed-up {raw / old:.1f}x; load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} '
              f'(2 shared cores); target recorder alone >= {TARGET:,.0f} msg/s lossless: '
              f'{"MET" if raw >= TARGET else "NOT met"}', flush=True)


if __name__ == '__main__':
    main()

"""SIGKILL of a recording at random moments: the recovered bag is an exact prefix of a full run,
lacking at most ~1 s of sim time, and the player and the mcap library open it
(docs/decisions/reliability-bag-crash-safety.md).
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers.rosutil import spin_until, subprocess_env
from rclpy.executors import SingleThreadedExecutor
from rosbags.highlevel import AnyReader

pytestmark = [pytest.mark.slow, pytest.mark.ros]

TICK_NS = 10_000_000
N_TICKS = 500            # 5 s of sim time at 100 Hz
WALL_PER_TICK = 0.004    # [s] publisher pacing: 2.5x real time
LOSS_BOUND_NS = 1_000_000_000


def _start_recorder(bag: Path, domain_id: int) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, '-m', 'closed_chain_sim.runtime.bags.recorder_node', '--ros-args', '-p', f'output:={bag}',
         '-p', 'topics:=[/clock,/octopod/joint_states,/pose]'],
        env=subprocess_env(domain_id), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _publish_until(ctx: Any, proc: subprocess.Popen[str], stop_after: int | None) -> int:
    """Publish ticks 0.. (clock, 72-joint JointState, pose), paced; after tick ``stop_after``
    SIGKILL the recorder (None: publish all, then SIGINT).  Returns the last tick published."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from closed_chain_sim.runtime.clock.ticks import stamp
    from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
    from closed_chain_sim.runtime.wire.messages import joint_state, pose_stamped

    node = rclpy.create_node('talker', context=ctx)
    pubs = [node.create_publisher(cls, topic, GRAPH_QOS) for cls, topic in
            ((Clock, '/clock'), (JointState, '/octopod/joint_states'), (PoseStamped, '/pose'))]
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    names = [f'leg{i}_theta{k}' for i in range(1, 9) for k in range(1, 10)]
    rng = np.random.default_rng(11)   # the same stream in every run
    try:
        spin_until(ex, lambda: all(p.get_subscription_count() > 0 for p in pubs), timeout=60)
        t0 = time.monotonic()
        for k in range(N_TICKS):
            t = k * TICK_NS
            pubs[0].publish(Clock(clock=stamp(t)))
            pubs[1].publish(joint_state(t, names, rng.normal(size=72), rng.normal(size=72)))
            pubs[2].publish(pose_stamped(t, rng.normal(size=3)))
            if k == stop_after:
                proc.send_signal(signal.SIGKILL)
                return k
            time.sleep(max(0.0, t0 + (k + 1) * WALL_PER_TICK - time.monotonic()))
        for pub in pubs:
            pub.wait_for_all_acked()
        time.sleep(0.5)   # the recorder takes what it was acknowledged (not part of the logic under test)
        proc.send_signal(signal.SIGINT)
        return N_TICKS - 1
    finally:
        ex.shutdown()
        node.destroy_node()


def _payloads(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    with AnyReader([bag]) as reader:
        out: dict[str, list[tuple[int, bytes]]] = {}
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return out


@pytest.fixture(scope='module')
def full_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[tuple[int, bytes]]]:
    """The reference: the same stream recorded to the end and closed normally."""
    import rclpy
    from helpers.rosutil import next_domain_id
    from rclpy.context import Context

    bag = tmp_path_factory.mktemp('full') / 'bag'
    domain = next_domain_id()
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    proc = _start_recorder(bag, domain)
    try:
        _publish_until(ctx, proc, None)
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
        rclpy.try_shutdown(context=ctx)
    payloads = _payloads(bag)
    assert {t: len(v) for t, v in payloads.items()} == dict.fromkeys(
        ['/clock', '/octopod/joint_states', '/pose'], N_TICKS)
    return payloads


def _open_with_the_player(bag: Path, ctx: Any) -> int:
    from rclpy.parameter import Parameter

    from closed_chain_sim.runtime.bags.player_node import BagPlayerNode

    player = BagPlayerNode(context=ctx, parameter_overrides=[
        Parameter('bag', value=str(bag)), Parameter('rate', value=0.0),
        Parameter('wait_for_subscribers', value=0)])
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(player)
    try:
        spin_until(ex, lambda: player.done, timeout=60)
        return player.sent
    finally:
        ex.shutdown()
        player.destroy_node()


@pytest.mark.parametrize('seed', [1, 2, 3, 4])
def test_sigkill_at_a_random_moment_loses_at_most_a_second(
        tmp_path: Path, ros_context: Any, domain_id: int, full_run: dict, seed: int) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    kill_tick = int(np.random.default_rng(seed).integers(20, N_TICKS - 20))
    bag = tmp_path / 'bag'
    proc = _start_recorder(bag, domain_id)
    try:
        last = _publish_until(ros_context, proc, kill_tick)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL and last == kill_tick
    assert not (bag / 'metadata.yaml').exists()
    rerun = subprocess.run([sys.executable, '-m', 'closed_chain_sim.runtime.bags.bag_recover', str(bag)],
                           capture_output=True, text=True, timeout=120, env=subprocess_env(domain_id), check=False)
    assert rerun.returncode == 0, rerun.stderr
    assert f'{bag}: recovered ' in rerun.stdout
    got = _payloads(bag)
    for topic, msgs in got.items():
        assert msgs == full_run[topic][:len(msgs)], topic            # an exact prefix of the full run
    reached = max(t for msgs in got.values() for t, _ in msgs)
    print(f'killed after tick {kill_tick}: recovered up to {reached * 1e-9:.2f} s, '
          f'lost {(kill_tick * TICK_NS - reached) * 1e-9:.2f} s')
    assert kill_tick * TICK_NS - reached <= LOSS_BOUND_NS, (kill_tick, reached)
    with (bag / 'bag.mcap').open('rb') as f:                      # an independent reader, summary and all
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        total = summary.statistics.message_count
        assert total == sum(len(m) for m in got.values()) == sum(1 for _ in reader.iter_decoded_messages())
    assert _open_with_the_player(bag, ros_context) == total


def _runner(out: Path, domain_id: int) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, '-m', 'closed_chain_sim.runtime.runner', 'diamond', '--duration', '3',
         '--output-dir', str(out), '--domain-id', str(domain_id)],
        env=subprocess_env(domain_id), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, text=True)


@pytest.mark.parametrize('fraction', [0.3, 0.7])
def test_sigkill_of_the_runner_mid_run_leaves_a_recoverable_prefix(tmp_path: Path, domain_id: int,
                                                                  fraction: float) -> None:
    """The whole diamond graph (recorder in the runner's process) killed once its bag holds a given
    share of a full run's bytes: bag_recover gives an exact prefix of the full run's bag."""
    from closed_chain_sim.runtime.bags.bag_recover import recover

    name = 'T2_right_to_left_open_loop'
    full = _runner(tmp_path / 'full', domain_id)
    assert full.wait(timeout=300) == 0
    want = _payloads(tmp_path / 'full' / name)
    size = (tmp_path / 'full' / name / f'{name}.mcap').stat().st_size
    proc = _runner(tmp_path / 'killed', domain_id)
    mcap = tmp_path / 'killed' / name / f'{name}.mcap'
    try:
        while proc.poll() is None and (not mcap.exists() or mcap.stat().st_size < fraction * size):
            time.sleep(0.002)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL              # killed mid-run, not finished
    on_disk = mcap.stat().st_size
    result = recover(mcap.parent)
    got = _payloads(mcap.parent)
    assert 0 < sum(result.counts.values()) < sum(len(v) for v in want.values())
    for topic, msgs in got.items():
        assert msgs == want[topic][:len(msgs)], topic      # an exact prefix of the full run
    assert on_disk >= fraction * size

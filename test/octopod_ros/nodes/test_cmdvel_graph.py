"""The cmdvel drive end to end: a graph paced at real time takes ``geometry_msgs/Twist`` commands on
``/octopod/cmd_vel`` from a reliable and a best-effort publisher, clamps or refuses bad ones with a
WARN diagnostic, records them as received and as applied; replaying the applied stream gives the
same bag, byte for byte (every topic the planner's commands drive; the raw input and the wall-clock
reports aside). The kinematics graph keeps it short: the plant graph's goals are in
``test_cmdvel_plant.py``."""

from __future__ import annotations

import math
import re
import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import Twist
from helpers.rosutil import RunnerProcess
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from closed_chain_sim.runtime.bags.bag_reader import read_bag, read_serialized
from closed_chain_sim.runtime.clock.ticks import stamp_ns
from closed_chain_sim.runtime.runner import run_spec
from octopod_ros import topics
from octopod_ros.runspec import OctopodRun

pytestmark = [pytest.mark.slow, pytest.mark.ros]

DURATION = 8.0
#: (sim time [s], reliable publisher?, vx, vy, wz)
COMMANDS = ((1.0, True, 0.075, 0.0, 0.1), (3.0, False, 0.02, 9.0, 0.0), (4.0, True, math.nan, 0.0, 0.0),
            (4.5, False, 0.0, 0.0, 0.0))
OPTIONS = {'graph': 'kinematics', 'drive': 'cmdvel', 'duration': DURATION}


def _publish(domain: int, stop: threading.Event) -> None:
    """The commands of COMMANDS at their sim times, each from its kind of publisher (sent three
    times: a best-effort sample may be lost; the repeats are the same command). The teleop
    subscribes ``/clock``: the run waits for it (``--observers 1``), so every command falls in the
    run whatever the machine's load."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('teleop', context=ctx)
    now = [-1]
    node.create_subscription(Clock, '/clock', lambda m: now.__setitem__(0, stamp_ns(m.clock)),
                             QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)

    def spin_until(done: Any) -> None:
        while not done() and not stop.is_set():
            executor.spin_once(timeout_sec=0.01)

    try:
        pubs = {True: node.create_publisher(Twist, topics.CMD_VEL, QoSProfile(depth=10)),
                False: node.create_publisher(Twist, topics.CMD_VEL, QoSProfile(
                    depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))}
        spin_until(lambda: min(p.get_subscription_count() for p in pubs.values()) >= 2)  # node and recorder
        for at, reliable, vx, vy, wz in COMMANDS:
            spin_until(lambda at=at: now[0] >= at * 1e9)
            msg = Twist()
            msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
            for _ in range(3):
                pubs[reliable].publish(msg)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)


def _payloads(bag: Path, skip: set[str]) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    for r in read_serialized(bag):
        if r.topic not in skip:
            out.setdefault(r.topic, []).append((r.t_ns, r.data))
    return out


@pytest.fixture(scope='module')
def live_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    from helpers.rosutil import next_domain_id

    out = tmp_path_factory.mktemp('cmdvel')
    domain = next_domain_id()
    proc = RunnerProcess(['octopod', '--graph', 'kinematics', '--drive', 'cmdvel', '--duration', str(DURATION),
                          '--pace', '1', '--observers', '1', '--output-dir', str(out)], domain)
    stop = threading.Event()
    sender = threading.Thread(target=_publish, args=(domain, stop))
    try:
        sender.start()
        code, text = proc.finish(timeout=300)
    finally:
        stop.set()
        sender.join(timeout=30)
        proc.kill()
    assert code == 0, text
    return out / OctopodRun.of(**OPTIONS).run_name(), text


def test_commands_of_both_publishers_are_applied_clamped_or_refused(live_bag: tuple[Path, str]) -> None:
    bag, text = live_bag
    received = [r.msg for r in read_bag(bag, [topics.CMD_VEL])]
    got = [(m.linear.x, m.linear.y, m.angular.z) for m in received]
    # each command's samples, in the order sent: all three from the reliable publisher; from the
    # best-effort one at least one (best effort may drop a sample, e.g. one that reaches the node
    # before it has discovered the publisher on a loaded machine: the reason for the repeats)
    per_command = [sum(1 for g in got if np.array_equal(g, c[2:], equal_nan=True)) for c in COMMANDS]
    for n, (_, reliable, *_) in zip(per_command, COMMANDS, strict=True):
        assert n == 3 if reliable else 1 <= n <= 3, per_command
    assert sum(per_command) == len(got)  # nothing else on the topic
    applied = [(r.msg.header.stamp.sec * 10**9 + r.msg.header.stamp.nanosec, r.msg.twist)
               for r in read_bag(bag, [topics.BODY_COMMAND])]
    values = [(t.linear.x, t.linear.y, t.angular.z) for _, t in applied]
    np.testing.assert_array_equal(values, got)  # every received sample applied, as received, in order
    stamps = [s for s, _ in applied]
    assert stamps == sorted(stamps) and all(s % 10_000_000 == 0 for s in stamps)  # on the tick grid
    warnings = [s.message for r in read_bag(bag, ['/diagnostics']) for s in r.msg.status
                if s.level == b'\x01' and s.name.endswith('octopod_cmdvel_trajectory')]
    assert any(re.search(r'clamped: vy=9 to 0\.1 \(max_speed 0\.1\)', w) for w in warnings), warnings
    assert any('refused: vx=nan is not a finite number' in w for w in warnings), warnings
    # the body walked forward (never beyond the command), then crabbed, and came to rest
    refs = [r.msg for r in read_bag(bag, [topics.MODULE_REFERENCES])]
    # each command moves the planned acceleration within one tick of its stamp: the first (from
    # rest) changes nothing up to its stamp and accelerates the tick after it
    k = stamps[0] // 10_000_000
    accel = np.array([np.reshape(m.linear_acceleration, (2, 3))[0] for m in refs])
    assert np.all(accel[:k + 1] == 0.0) and np.linalg.norm(accel[k + 1]) > 0.0
    s_d = np.array([m.s_dot for m in refs])
    v = np.array([np.reshape(m.linear_velocity, (2, 3))[0] for m in refs])
    assert 0.02 < s_d.max() <= 0.075 and s_d[-1] == 0.0 and np.all(v[-1] == 0.0)
    # paced at real time: the summary and the clock's reports say how far it lagged the wall clock
    # (how far is a matter of the machine's load: bench/bench_live_pacing.py measures it)
    lag = re.search(r'paced at rate 1: the last tick ([\d.]+) ms behind the wall clock \(max ([\d.]+) ms\)', text)
    assert lag is not None, text
    assert 0.0 <= float(lag.group(1)) <= float(lag.group(2))
    reports = [r.t_ns for r in read_bag(bag, ['/diagnostics']) for s in r.msg.status
               if s.name.endswith('sim_clock') and s.message.startswith('paced at rate 1: tick')]
    assert reports == [k * 1_000_000_000 for k in range(int(DURATION) + 1)]  # one per sim second


def test_replaying_the_applied_commands_gives_the_same_bag(live_bag: tuple[Path, str], tmp_path: Path) -> None:
    from helpers.rosutil import next_domain_id

    bag, _ = live_bag
    replay = run_spec(OctopodRun.of(**OPTIONS, commands=str(bag), domain_id=next_domain_id(),
                                    output_dir=str(tmp_path)))
    skip = {topics.CMD_VEL, '/diagnostics'}  # the raw input (absent from a replay); wall-clock lag reports
    a, b = _payloads(bag, skip), _payloads(replay.bag, skip)
    assert sorted(a) == sorted(b)
    for topic in a:
        assert a[topic] == b[topic], topic
    # the planner's warnings are the same too (the clock's lag reports are wall time)
    def warnings(path: Path) -> list[Any]:
        return [(r.t_ns, s.message) for r in read_bag(path, ['/diagnostics']) for s in r.msg.status
                if s.name.endswith('octopod_cmdvel_trajectory')]
    assert warnings(bag) == warnings(replay.bag)

"""Is a best-effort ``/clock`` subscription lossless on loopback?  (docs/decisions/runtime-qos.md)

A diamond trajectory node runs as a process of its own with the suite's standard subscriptions
(best-effort ``/clock``); this process paces it in lockstep with a ``/clock`` publisher of each
QoS (the suite's reliable transient-local clock, ``qos_profile_sensor_data``, rclcpp's ClockQoS):
tick k is published once reference k - 1 is in.  A tick not answered within 2 s is re-sent and
counted as lost.  Tick 0 is sent until answered (a volatile reader in another process may match
after the writer did), and how many sends it took is printed apart.

Usage: ``bash scripts/netns.sh python bench/bench_clock_qos.py [ticks]`` (default 3000).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rosgraph_msgs.msg import Clock

from closed_chain_sim.runtime.clock.ticks import stamp
from closed_chain_sim.runtime.nodes.env import force_local_dds
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim_msgs.msg import ReferencePoint

DT = 10_000_000
PROFILES = {'suite (reliable, transient local)': GRAPH_QOS, 'sensor_data (best effort)': qos_profile_sensor_data,
            'rclcpp ClockQoS (best effort, depth 1)': QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)}


def _spin_until(ex: SingleThreadedExecutor, done: Callable[[], bool], timeout: float) -> bool:
    end = time.monotonic() + timeout
    while not done():
        if time.monotonic() > end:
            return False
        ex.spin_once(timeout_sec=0.005)
    return True


def measure(profile: QoSProfile, ticks: int, domain: int) -> tuple[int, int, float]:
    """(sends of tick 0, ticks lost after tick 0, wall seconds per tick)."""
    env = {**os.environ, 'ROS_DOMAIN_ID': str(domain)}
    proc = subprocess.Popen([sys.executable, '-m', 'diamond_ros.nodes.trajectory_node'], env=env)
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('bench_clock', context=ctx)
    pub = node.create_publisher(Clock, '/clock', profile)
    got: list[ReferencePoint] = []
    sub = node.create_subscription(ReferencePoint, '/diamond/reference_point', got.append, GRAPH_QOS)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    try:
        _spin_until(ex, lambda: pub.get_subscription_count() >= 2 and sub.get_publisher_count() >= 1, 60.0)
        first = 0
        while not got and first < 100:
            pub.publish(Clock(clock=stamp(0)))
            first += 1
            _spin_until(ex, lambda: bool(got), 0.5)
        lost, t0 = 0, time.perf_counter()
        for k in range(1, ticks):
            pub.publish(Clock(clock=stamp(k * DT)))
            while not _spin_until(ex, lambda k=k: len(got) > k, 2.0):
                lost += 1
                pub.publish(Clock(clock=stamp(k * DT)))
        return first, lost, (time.perf_counter() - t0) / max(ticks - 1, 1)
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def main() -> None:
    force_local_dds()  # before any node (and the node's process): discovery on loopback only
    ticks = int(sys.argv[1]) if len(sys.argv) > 1 else 3000
    base = int(os.environ.get('ROS_DOMAIN_ID', '70'))
    print(f'load average {os.getloadavg()[0]:.2f}; {ticks} ticks per profile, node in its own process')
    for i, (name, profile) in enumerate(PROFILES.items()):
        first, lost, per_tick = measure(profile, ticks, (base + i) % 100 + 1)
        print(f'{name:40s} tick 0 sent {first}x; lost after tick 0: {lost} of {ticks - 1}; '
              f'{per_tick * 1e3:.2f} ms per lockstep tick')


if __name__ == '__main__':
    main()

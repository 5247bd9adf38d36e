"""The nodes accept standard publishers — a best-effort /clock (sensor-data QoS, the
clock QoS of simulators and `ros2 bag play --clock`), a reliable volatile one, and default-QoS
publishers of their inputs — and their outputs equal the core library's."""

from __future__ import annotations

import subprocess
import sys
from typing import Any

import numpy as np
import pytest
from helpers.rosutil import spin_until, subprocess_env
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from closed_chain_sim.runtime.clock.ticks import stamp, stamp_ns
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim_msgs.msg import ReferencePoint
from diamond_ros.core import APPENDIX_B, ik_position, semi_ellipse
from diamond_ros.nodes.common import plane_vectors, point_msg
from diamond_ros.nodes.ik_node import DiamondIKNode
from diamond_ros.nodes.trajectory_node import DiamondTrajectoryNode

pytestmark = [pytest.mark.ros]

DT = 10_000_000
LISTEN = QoSProfile(depth=1000)  # an outside tool's default subscription: reliable, volatile
CLOCKS = {
    'sensor_data': qos_profile_sensor_data,                                    # best effort, depth 5
    'rclcpp_clock_qos': QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT),
    'default': QoSProfile(depth=10),                                           # reliable, volatile
    'suite': GRAPH_QOS,                                                        # reliable, transient local
}


def _lockstep(ex: Any, publish: Any, got: list[Any], n: int, first: int = 0) -> None:
    """Publish input k once output k - 1 is in (the way the suite's clock paces a graph)."""
    for k in range(first, n):
        publish(k)
        spin_until(ex, lambda k=k: len(got) > k, timeout=30)


def _first_answer(ex: Any, publish: Any, got: list[Any]) -> int:
    """Publish input 0 until it is answered; how many times it took.  A volatile reader in another
    process may match this writer after the writer matched it: what is sent before is not for it.
    The node handles a repeated tick once, so repeating tick 0 is harmless."""
    sent = 0
    while not got:
        publish(0)
        sent += 1
        try:
            spin_until(ex, lambda: bool(got), timeout=0.5)
        except TimeoutError:
            assert sent < 60, 'the node never answered tick 0'
    return sent


@pytest.mark.parametrize('profile', list(CLOCKS))
def test_any_clock_qos_drives_the_trajectory_node(ros_context: Any, profile: str) -> None:
    import rclpy

    node = DiamondTrajectoryNode(context=ros_context)
    outside = rclpy.create_node('outside_tool', context=ros_context)
    clock = outside.create_publisher(Clock, '/clock', CLOCKS[profile])
    got: list[ReferencePoint] = []
    outside.create_subscription(ReferencePoint, '/diamond/reference_point', got.append, LISTEN)
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (node, outside):
        ex.add_node(n)
    try:
        spin_until(ex, lambda: clock.get_subscription_count() >= 2)  # the node and its time source
        _lockstep(ex, lambda k: clock.publish(Clock(clock=stamp(k * DT))), got, 50)
        assert [stamp_ns(m.header.stamp) for m in got] == [k * DT for k in range(50)]
        q = np.array([plane_vectors(m)[0] for m in got])
        np.testing.assert_allclose(q, semi_ellipse('T2', 'right_to_left').sample(np.arange(50) * 0.01).q,
                                   rtol=0, atol=1e-12)
    finally:
        ex.shutdown()
        node.destroy_node()
        outside.destroy_node()


def test_default_qos_publisher_of_the_reference_drives_the_ik_node(ros_context: Any) -> None:
    import rclpy

    node = DiamondIKNode(context=ros_context)
    outside = rclpy.create_node('outside_tool', context=ros_context)
    pub = outside.create_publisher(ReferencePoint, '/diamond/reference_point', QoSProfile(depth=10))
    got: list[JointState] = []
    outside.create_subscription(JointState, '/diamond/joint_states', got.append, LISTEN)
    ref = semi_ellipse('T2', 'right_to_left').sample(np.arange(30) * 0.01)
    ex = SingleThreadedExecutor(context=ros_context)
    for n in (node, outside):
        ex.add_node(n)
    try:
        spin_until(ex, lambda: pub.get_subscription_count() >= 1)
        _lockstep(ex, lambda k: pub.publish(point_msg(k * DT, ref.q[k], ref.qd[k], ref.qdd[k], 'T2')), got, 30)
        theta = np.array([m.position for m in got])
        want = ik_position(APPENDIX_B, ref.q).theta
        np.testing.assert_allclose(theta, want + 2 * np.pi * np.round((theta - want) / (2 * np.pi)), atol=1e-12)
    finally:
        ex.shutdown()
        node.destroy_node()
        outside.destroy_node()


@pytest.mark.parametrize('profile', ['suite', 'sensor_data'])
def test_best_effort_clock_loses_nothing_across_processes(ros_context: Any, domain_id: int, profile: str) -> None:
    """A node process of its own (standard QoS: best-effort /clock) paced by a clock in this
    process over loopback: every one of 300 ticks arrives and is answered once."""
    import rclpy

    proc = subprocess.Popen([sys.executable, '-m', 'diamond_ros.nodes.trajectory_node'],
                            env=subprocess_env(domain_id), stderr=subprocess.PIPE, text=True)
    outside = rclpy.create_node('outside_clock', context=ros_context)
    clock = outside.create_publisher(Clock, '/clock', CLOCKS[profile])
    got: list[ReferencePoint] = []
    refs = outside.create_subscription(ReferencePoint, '/diamond/reference_point', got.append, GRAPH_QOS)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(outside)
    try:
        spin_until(ex, lambda: clock.get_subscription_count() >= 2 and refs.get_publisher_count() >= 1, timeout=60)
        tick = lambda k: clock.publish(Clock(clock=stamp(k * DT)))  # noqa: E731
        repeats = _first_answer(ex, tick, got)
        _lockstep(ex, tick, got, 300, first=1)                # from here on each tick is sent once
        print(f'{profile} /clock across processes: tick 0 sent {repeats} time(s), then 299 ticks, none lost')
        assert [stamp_ns(m.header.stamp) for m in got] == [k * DT for k in range(300)]
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=30)
        ex.shutdown()
        outside.destroy_node()
    assert proc.returncode == 0 and 'Traceback' not in err, err

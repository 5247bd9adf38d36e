"""--observers holds tick 0 until subscribers outside the graph have matched a topic,
so a tool started beside the runner (a visualiser, a recorder) sees the whole run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from helpers.rosutil import RunnerProcess, spin_until
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState

from closed_chain_sim.runtime.clock.ticks import stamp_ns

pytestmark = [pytest.mark.slow, pytest.mark.ros]


@pytest.mark.parametrize('delay', ['0', '0.5'])
def test_a_late_outside_subscriber_sees_the_whole_run(tmp_path: Path, ros_context: Any, domain_id: int,
                                                      delay: str) -> None:
    import rclpy

    run = RunnerProcess(['diamond', '--graph', 'kinematics', '--duration', '1', '--observers', '1',
                         '--observer-topic', '/diamond/joint_states', '--start-delay', delay,
                         '--output-dir', str(tmp_path)], domain_id)
    observer = rclpy.create_node('observer', context=ros_context)
    got: list[JointState] = []
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(observer)
    try:
        run.wait_for('waiting for 1 outside subscriber(s) of /diamond/joint_states')
        # joins late: the graph is up and held; a plain volatile subscription, as a tool would make
        observer.create_subscription(JointState, '/diamond/joint_states', got.append, QoSProfile(depth=1000))
        spin_until(ex, lambda: (run.proc.poll() is not None and len(got) >= 101) or run.proc.poll() not in (None, 0),
                   timeout=120)
        code, out = run.finish()
    finally:
        run.kill()
        ex.shutdown()
        observer.destroy_node()
    assert code == 0, out
    assert [stamp_ns(m.header.stamp) for m in got] == [k * 10_000_000 for k in range(101)]

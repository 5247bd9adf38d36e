"""The diamond graph end to end: real nodes in rclpy executors on sim time, recorded to a bag."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from closed_chain_sim.core.errors import ParameterError, UnreachableError
from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.runner import RunResult, run_graph
from closed_chain_sim.spec.execution import Execution
from diamond_ros.core import APPENDIX_B, inverse_kinematics, semi_ellipse, trajectory_set
from diamond_ros.graph import KINEMATIC_TICK_TOPICS, diamond_graph
from diamond_ros.runspec import DiamondRun

pytestmark = [pytest.mark.slow, pytest.mark.ros]

REPO = Path(__file__).resolve().parents[3]


def _run(tmp_path: Path, domain_id: int, **kwargs: Any) -> RunResult:
    graph = diamond_graph(DiamondRun.of(direction=kwargs.pop('direction', 'right_to_left'),
                                        duration=kwargs.pop('duration', 1.0), graph='kinematics'))
    return run_graph(graph, tmp_path, execution=Execution(domain_id=domain_id, timeout=180.0, **kwargs))


def _topic_arrays(bag: Path, topic: str, field: str) -> np.ndarray:
    return np.array([getattr(r.msg, field) for r in read_bag(bag, [topic])])


@pytest.mark.parametrize('mode', [{}, {'executor': 'single'}, {'executor': 'multi', 'threads': 4},
                                  {'processes': True}],
                         ids=['events_executor', 'single_threaded', 'multi_threaded', 'processes'])
def test_graph_records_every_tick_and_matches_the_core(tmp_path: Path, domain_id: int, mode: dict) -> None:
    result = _run(tmp_path, domain_id, **mode)
    n = 101                                                   # 1 s at 100 Hz, ticks 0..100
    with AnyReader([result.bag]) as reader:                   # no typestore: definitions embedded
        counts = {c.topic: c.msgcount for c in reader.connections}
    for topic in KINEMATIC_TICK_TOPICS:
        assert counts[topic] == n, topic
    if not mode.get('processes'):
        assert {t: result.counts[t] for t in result.published} == result.published  # nothing lost
    t = np.arange(n) * 0.01
    ref = semi_ellipse(replace(trajectory_set('T2'), T=1.0), 'right_to_left').sample(t)
    want = inverse_kinematics(APPENDIX_B, ref.q, ref.qd, ref.qdd)
    np.testing.assert_allclose(_topic_arrays(result.bag, '/diamond/joint_states', 'position'), want.theta,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(_topic_arrays(result.bag, '/diamond/joint_states', 'velocity'), want.omega,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(_topic_arrays(result.bag, '/diamond/joint_kinematics', 'acceleration'),
                               want.alpha, rtol=0, atol=1e-10)
    stamps = [r.t_ns for r in read_bag(result.bag, ['/diamond/joint_states'])]
    assert stamps == [k * 10_000_000 for k in range(n)]


def test_two_runs_give_identical_bag_payloads(tmp_path: Path, domain_id: int) -> None:
    payloads = []
    for run in ('a', 'b'):
        result = _run(tmp_path / run, domain_id)
        with AnyReader([result.bag]) as reader:
            payloads.append(sorted((c.topic, t, bytes(raw)) for c, t, raw in reader.messages()))
    # 6 topics at 101 ticks (with /diamond/markers), /robot_description once, and an OK status of
    # each of the 3 nodes at t = 0 and 1 s
    assert len(payloads[0]) == 6 * 101 + 1 + 3 * 2 and payloads[0] == payloads[1]


def test_player_replays_the_bag_field_by_field(tmp_path: Path, ros_context: Any) -> None:
    import rclpy
    from helpers.rosutil import spin_until
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from closed_chain_sim.runtime.bags.player_node import BagPlayerNode
    from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
    from closed_chain_sim_msgs.msg import ReferencePoint

    bag = _run(tmp_path, domain_id=ros_context.get_domain_id(), duration=0.5).bag
    listener = rclpy.create_node('listener', context=ros_context)
    got: dict[str, list] = {'/diamond/joint_states': [], '/diamond/reference_point': [], '/clock': []}
    for topic, cls in (('/diamond/joint_states', JointState), ('/diamond/reference_point', ReferencePoint),
                       ('/clock', Clock)):
        listener.create_subscription(cls, topic, got[topic].append, GRAPH_QOS)
    player = BagPlayerNode(context=ros_context, parameter_overrides=[
        Parameter('bag', value=str(bag)), Parameter('rate', value=0.0), Parameter('publish_clock', value=True),
        Parameter('topics', value=['/diamond/joint_states', '/diamond/reference_point']),
        Parameter('wait_for_subscribers', value=1)])
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(listener)
    ex.add_node(player)
    try:
        spin_until(ex, lambda: len(got['/diamond/joint_states']) == 51 and len(got['/diamond/reference_point']) == 51
                   and len(got['/clock']) == 51)
    finally:
        ex.shutdown()
        player.destroy_node()
        listener.destroy_node()
    for topic in ('/diamond/joint_states', '/diamond/reference_point'):
        assert got[topic] == [r.msg for r in read_bag(bag, [topic])], topic
    assert [m.clock.nanosec for m in got['/clock']] == [k * 10_000_000 for k in range(51)]  # one per tick


@pytest.mark.parametrize(('overrides', 'error', 'match'), [
    ({'trajectory_set': 'T9'}, ParameterError, r"unknown trajectory set 'T9'; valid: T1, T2"),
    ({'duration': 0.0}, ParameterError, r'parameter duration = 0.0 s: must be > 0'),
    ({'direction': 'up'}, ParameterError,
     r"parameter direction = 'up': expected one of \['right_to_left', 'left_to_right'\]"),
])
def test_bad_parameters_are_refused_at_start(overrides: dict, error: type, match: str) -> None:
    from diamond_ros.nodes.trajectory_node import DiamondTrajectoryNode

    with pytest.raises(error, match=match):
        DiamondTrajectoryNode.check_parameters(overrides)


def test_trajectory_leaving_the_workspace_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    from diamond_ros.core import TRAJECTORY_SETS, TrajectorySet
    from diamond_ros.nodes.trajectory_node import DiamondTrajectoryNode

    monkeypatch.setitem(TRAJECTORY_SETS, 'far', TrajectorySet(x_c=0.0, y_c=-0.30, a=0.40, b=0.05, sigma=1, T=3.0))
    with pytest.raises(UnreachableError, match=r't = .* s'):
        DiamondTrajectoryNode.check_parameters({'trajectory_set': 'far'})


def test_runner_cli_exits_nonzero_naming_the_parameter(tmp_path: Path, domain_id: int) -> None:
    from helpers.rosutil import subprocess_env

    proc = subprocess.run([sys.executable, '-m', 'closed_chain_sim.runtime.runner', 'diamond',
                           '--duration', '-2', '--output-dir', str(tmp_path)],
                          env=subprocess_env(domain_id), capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 2
    assert 'parameter duration = -2.0 s: must be > 0' in proc.stderr

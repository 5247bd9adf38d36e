"""The full diamond graph (trajectory -> IK -> dynamics -> plant) on sim time: torques equal the
core library sample by sample; open-loop replay drifts after mid-path; feedback tracks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.runner import run_graph
from closed_chain_sim.spec.execution import Execution
from diamond_ros.core import APPENDIX_B, TorqueTable, inverse_dynamics, semi_ellipse, simulate
from diamond_ros.graph import DYNAMIC_TICK_TOPICS, diamond_graph
from diamond_ros.runspec import DiamondRun

pytestmark = [pytest.mark.slow, pytest.mark.ros]


def _arrays(bag: Path, topic: str, get) -> np.ndarray:
    return np.array([get(r.msg) for r in read_bag(bag, [topic])])


@pytest.fixture(scope='module')
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    from helpers.rosutil import next_domain_id

    out = tmp_path_factory.mktemp('diamond_runs')
    bags = {}
    for tset, direction, controller in (('T2', 'right_to_left', 'none'), ('T2', 'left_to_right', 'none'),
                                        ('T2', 'right_to_left', 'pd'), ('T1', 'right_to_left', 'none')):
        graph = diamond_graph(DiamondRun.of(trajectory_set=tset, direction=direction, controller=controller))
        bags[graph.run_name] = run_graph(graph, out, execution=Execution(domain_id=next_domain_id(), timeout=300.0)).bag
    return bags


def test_every_topic_has_every_tick(runs: dict[str, Path]) -> None:
    from rosbags.highlevel import AnyReader

    with AnyReader([runs['T2_right_to_left_open_loop']]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    for topic in DYNAMIC_TICK_TOPICS:
        assert counts[topic] == 301, topic


@pytest.mark.parametrize('direction', ['right_to_left', 'left_to_right'])
def test_graph_torques_equal_the_core_sample_by_sample(runs: dict[str, Path], direction: str) -> None:
    bag = runs[f'T2_{direction}_open_loop']
    tau = _arrays(bag, '/diamond/torque_command', lambda m: m.effort)
    ref = semi_ellipse('T2', direction).sample(np.arange(301) * 0.01)
    np.testing.assert_allclose(tau, inverse_dynamics(APPENDIX_B, ref.q, ref.qd, ref.qdd), rtol=0, atol=1e-12)


def test_time_reversal_of_the_recorded_torques(runs: dict[str, Path]) -> None:
    rl = _arrays(runs['T2_right_to_left_open_loop'], '/diamond/torque_command', lambda m: m.effort)
    lr = _arrays(runs['T2_left_to_right_open_loop'], '/diamond/torque_command', lambda m: m.effort)
    np.testing.assert_allclose(lr, rl[::-1], rtol=0, atol=1e-12)


def _error_norm(bag: Path) -> np.ndarray:
    return np.linalg.norm(_arrays(bag, '/diamond/tracking_error', lambda m: (m.vector.x, m.vector.z)), axis=1)


def test_open_loop_replay_drifts_after_mid_path(runs: dict[str, Path]) -> None:
    err = _error_norm(runs['T2_right_to_left_open_loop'])
    assert err.shape == (301,)
    first, second = err[:150].max(), err[150:].max()
    assert second > 10.0 * first               # the thesis' finding: tracking is lost after mid-path
    assert err.max() > 1e-4                    # and it is not negligible (> 0.1 mm)
    # the plant integrates what an independent replay of the same table gives (linear hold, 10 ms)
    tau = _arrays(runs['T2_right_to_left_open_loop'], '/diamond/torque_command', lambda m: m.effort)
    traj = semi_ellipse('T2', 'right_to_left')
    q0 = traj.sample(0.0).q
    sim = simulate(APPENDIX_B, q0, np.zeros(2), 3.0, TorqueTable(np.arange(301) * 0.01, tau),
                   t_eval=np.arange(301) * 0.01)
    meas = _arrays(runs['T2_right_to_left_open_loop'], '/diamond/measured_pose',
                   lambda m: (m.pose.position.x, m.pose.position.z))
    np.testing.assert_allclose(meas, sim.q, rtol=0, atol=1e-8)


def test_closed_loop_keeps_the_error_below_half_a_millimetre(runs: dict[str, Path]) -> None:
    err = _error_norm(runs['T2_right_to_left_closed_loop'])
    assert err.shape == (301,)
    assert err.max() < 0.5e-3
    assert err.max() < 0.2 * _error_norm(runs['T2_right_to_left_open_loop']).max()


def test_thesis_literal_open_loop_leaves_the_path_before_mid_path(runs: dict[str, Path]) -> None:
    """T1 (700 x 150 mm) open loop: the plant is driven out of its workspace a little before the
    middle of the path (the thesis' conclusion), reports it, and the graph still runs to the end."""
    bag = runs['T1_right_to_left_open_loop']
    reports = [r for r in read_bag(bag, ['/diagnostics']) if r.msg.status[0].level == b'\x02']  # ERROR, not OK
    assert reports, 'the plant must report the failure on /diagnostics'
    first = reports[0]
    assert 'plant stopped at t = ' in first.msg.status[0].message
    assert 1.0 < first.t_ns * 1e-9 < 1.5                        # T = 3 s: before mid-path
    clock = [r.t_ns for r in read_bag(bag, ['/clock'])]
    assert clock[-1] == 3_000_000_000 and len(clock) == 301      # the graph kept running
    err = _error_norm(bag)
    assert err[-1] > 5e-3                                         # last measured point: off the path

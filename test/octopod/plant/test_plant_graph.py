"""The plant graph end to end: clock -> trajectory + gait -> IK -> dynamics -> MuJoCo plant, real
rclpy nodes on sim time, recorded; the recorded plant equals the core plant driven by the recorded
commands, two runs give identical bags, and the figures of merit are read back from the bag."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.bag_reader import read_bag
from closed_chain_sim.runtime.runner import RunResult, run_graph
from octopod_ros.core import ACTUATED_INDEX, ModuleState
from octopod_ros.core.plant import OctopodPlant, PlantCommand, build_plant_model, plant_metrics
from octopod_ros.graph import PLANT_TOPICS, octopod_graph
from octopod_ros.plant_figures import load_plant_run, write_plant_figures

DURATION = 2.0
N = 201  # ticks 0..200 at 100 Hz
GRAPH = {'duration': DURATION, 'gamma_f': 3.0 * DURATION / 40.0, 'graph': 'plant'}
_ACT = [i * 9 + k for i in range(8) for k in ACTUATED_INDEX]


def _run(tmp: Path) -> RunResult:
    from conftest import next_domain_id

    return run_graph(octopod_graph(**GRAPH), tmp, domain_id=next_domain_id(), timeout=300.0)


@pytest.fixture(scope='module')
def run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    return _run(tmp_path_factory.mktemp('plant'))


def _msgs(bag: Path, topic: str) -> list[Any]:
    return [r.msg for r in read_bag(bag, [topic])]


def _pose(msg: Any) -> tuple[np.ndarray, np.ndarray]:
    from scipy.spatial.transform import Rotation

    p, q = msg.pose.position, msg.pose.orientation
    return np.array([p.x, p.y, p.z]), Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()


def test_every_plant_topic_has_one_message_per_tick(run: RunResult) -> None:
    assert run.errors == 0 and run.counts.get('/diagnostics', 0) == 0
    assert {t: run.counts[t] for t in run.published} == run.published  # nothing lost
    for topic in PLANT_TOPICS:
        stamps = [r.t_ns for r in read_bag(run.bag, [topic])]
        assert stamps == [k * 10_000_000 for k in range(N)], topic


def test_recorded_plant_equals_the_core_plant_on_the_recorded_commands(run: RunResult) -> None:
    """The node is thin wiring: replaying its inputs through OctopodPlant reproduces every output."""
    cmds = _msgs(run.bag, '/octopod/torque_command')
    joints = _msgs(run.bag, '/octopod/joint_states')
    poses = [_msgs(run.bag, f'/octopod/module{j}/pose') for j in (1, 2)]
    x0, R0 = zip(*(_pose(p[0]) for p in poses), strict=True)
    pm = build_plant_model(run_params(), 'z')
    plant = OctopodPlant(pm, ModuleState(x_c=np.stack(x0), R=np.stack(R0)),
                         np.asarray(joints[0].position).reshape(8, 9))
    measured = _msgs(run.bag, '/octopod/measured_joint_states')
    contacts = _msgs(run.bag, '/octopod/contacts')
    m1 = _msgs(run.bag, '/octopod/module1/measured_pose')
    errors = _msgs(run.bag, '/octopod/tracking_error')
    for k in range(N):
        q, qd = np.asarray(joints[k].position), np.asarray(joints[k].velocity)
        s = plant.step(PlantCommand(np.asarray(cmds[k].effort), q[_ACT], qd[_ACT]))
        np.testing.assert_array_equal(measured[k].position, s.theta.ravel())
        np.testing.assert_array_equal(np.asarray(measured[k].effort)[_ACT], s.effort)
        np.testing.assert_array_equal([[f.x, f.y, f.z] for f in contacts[k].force], s.contact_force)
        np.testing.assert_array_equal(contacts[k].in_contact, s.in_contact)
        np.testing.assert_array_equal(contacts[k].slip, s.slip)
        x1, R1 = _pose(m1[k])
        np.testing.assert_array_equal(x1, s.x[0])
        np.testing.assert_allclose(R1, s.R[0], rtol=0, atol=1e-14)  # through a quaternion
        e = errors[k].vector
        np.testing.assert_array_equal([e.x, e.y, e.z], s.x[0] - _pose(poses[0][k])[0])
    assert np.asarray(measured[0].effort)[np.setdiff1d(np.arange(72), _ACT)].tolist() == [0.0] * 48
    assert list(contacts[0].name) == [f'leg{i}' for i in range(1, 9)]


def run_params() -> Any:
    from octopod_ros.core import default_params

    return default_params()


def test_two_runs_give_identical_bags(run: RunResult, tmp_path: Path) -> None:
    again = _run(tmp_path)
    topics = sorted(run.counts)
    for topic in topics:
        a = [(r.t_ns, r.msg) for r in read_bag(run.bag, [topic])]
        b = [(r.t_ns, r.msg) for r in read_bag(again.bag, [topic])]
        assert a == b, topic


def test_figures_of_merit_from_the_bag(run: RunResult, tmp_path: Path) -> None:
    data = load_plant_run(run.bag)
    assert data.t.shape == (N,) and data.force.shape == (N, 8, 3)
    m = plant_metrics(data)
    errors = np.array([[r.msg.vector.x, r.msg.vector.y, r.msg.vector.z]
                       for r in read_bag(run.bag, ['/octopod/tracking_error'])])
    assert m['max_error'] == pytest.approx(np.linalg.norm(errors, axis=1).max(), rel=1e-12)
    assert m['duration'] == pytest.approx(DURATION)
    assert m['rms_pd'] > 0.0 and m['rms_ff'] > 0.0
    paths = write_plant_figures(data, tmp_path)
    assert [p.name for p in paths] == [f'{run.bag.name}_{n}.png' for n in ('cg_path', 'tracking_error',
                                                                           'foot_forces')]
    assert all(p.stat().st_size > 10_000 for p in paths)


@pytest.mark.parametrize(('overrides', 'match'), [
    ({'surface': 'z - 0.05*sin(2*x)'}, r'octopod_plant parameters: surface .*supports plane grounds'),
    ({'internal_rate_hz': 1234.0}, r'internal_rate_hz = 1234\.0: the tick 1/rate_hz = 10000000 ns must be a whole'),
    ({'kp': [1.0, 2.0]}, r'octopod_plant parameters: kp: expected one number or three'),
    ({'friction': -1.0}, r'octopod_plant parameters: friction: expected a finite number >= 0'),
    ({'target': 'spline'}, r"octopod_plant parameters: target: expected one of \['linear', 'hold'\]"),
    ({'rate_hz': 0.0}, r'parameter rate_hz = 0\.0: must be a float > 0'),
])
def test_bad_plant_parameters_are_refused(overrides: dict, match: str) -> None:
    from octopod_ros.nodes.plant_node import OctopodPlantNode

    with pytest.raises(ParameterError, match=match):
        OctopodPlantNode.check_parameters(overrides)


def test_plant_graph_options() -> None:
    g = octopod_graph(duration=4.0, graph='plant', controller='open_loop', plant={'friction': 0.5})
    assert g.run_name == 'line_plane_4s_plant_open_loop'
    params = g.nodes[-1].parameters
    assert params['kp'] == [0.0, 0.0, 0.0] and params['friction'] == 0.5 and params['surface'] == 'z'
    assert set(PLANT_TOPICS) <= set(g.record_topics) and g.lockstep_topics == PLANT_TOPICS
    with pytest.raises(ParameterError, match=r"controller = 'p': expected one of \['closed_loop', 'open_loop'"):
        octopod_graph(graph='plant', controller='p')

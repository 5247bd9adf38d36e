"""The plant graph end to end: clock -> trajectory + gait -> IK -> dynamics [-> controller] ->
MuJoCo plant, real rclpy nodes on sim time in the runner's executor, recorded; the recorded plant
equals the core plant driven by the recorded commands, the controller's joint command equals the
core feedback law on the recorded measured poses of the same tick, two runs give identical bags,
and the figures of merit are read back from the bag."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.runner import RunResult, run_graph
from closed_chain_sim.spec.execution import Execution
from octopod_ros import topics
from octopod_ros.core import ACTUATED_INDEX, ModuleState, default_params
from octopod_ros.core.plant import (
    DriveGains,
    OctopodPlant,
    PlantCommand,
    build_plant_model,
    plant_metrics,
    swing_pose_targets,
)
from octopod_ros.graph import FEEDBACK_TOPICS, PLANT, PLANT_TOPICS, octopod_graph
from octopod_ros.runspec import OctopodRun
from octopod_ros.visuals.plant_figures import load_plant_run, write_plant_figures

pytestmark = [pytest.mark.slow, pytest.mark.ros, pytest.mark.plant]

DURATION = 2.0
N = 201  # ticks 0..200 at 100 Hz
GRAPH: dict[str, Any] = {'duration': DURATION, 'gamma_f': 3.0 * DURATION / 40.0, 'graph': 'plant',
                         'controller': 'closed_loop'}
_ACT = [i * 9 + k for i in range(8) for k in ACTUATED_INDEX]


def _run(tmp: Path, **extra: Any) -> RunResult:
    from helpers.rosutil import next_domain_id

    return run_graph(octopod_graph(OctopodRun.of(**GRAPH, **extra)), tmp,
                     execution=Execution(domain_id=next_domain_id(), timeout=300.0))


@pytest.fixture(scope='module')
def run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    return _run(tmp_path_factory.mktemp('plant'))


@pytest.fixture(scope='module')
def feedback_run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    return _run(tmp_path_factory.mktemp('feedback'), feedback='swing_pose')


def _node(graph: Any, name: str) -> dict[str, Any]:
    """The parameters of the graph's node of class ``name``."""
    return next(n.parameters for n in graph.nodes if n.factory.endswith(f':{name}'))


def _msgs(bag: Path, topic: str) -> list[Any]:
    return [r.msg for r in read_bag(bag, [topic])]


def _stamps(bag: Path, topic: str) -> list[int]:
    return [r.t_ns for r in read_bag(bag, [topic])]


def _pose(msg: Any) -> tuple[np.ndarray, np.ndarray]:
    from scipy.spatial.transform import Rotation

    p, q = msg.pose.position, msg.pose.orientation
    return np.array([p.x, p.y, p.z]), Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()


def test_every_plant_topic_has_one_message_per_tick(run: RunResult) -> None:
    assert run.ok and run.errors == 0
    assert {t: run.counts[t] for t in run.published} == run.published  # nothing lost
    ticks = [k * 10_000_000 for k in range(N)]
    for topic in PLANT.publishes:
        # the measured pose of tick k + 1 is published in tick k: one more, stamped past the end
        extra = [N * 10_000_000] if topic in topics.MEASURED_POSE_TOPICS else []
        assert _stamps(run.bag, topic) == ticks + extra, topic


def test_recorded_plant_equals_the_core_plant_on_the_recorded_commands(run: RunResult) -> None:
    """The node is thin wiring: replaying its inputs through OctopodPlant reproduces every output."""
    cmds = _msgs(run.bag, topics.TORQUE_COMMAND)
    joints = _msgs(run.bag, topics.JOINT_STATES)
    poses = [_msgs(run.bag, t) for t in topics.MODULE_POSE.values()]
    x0, R0 = zip(*(_pose(p[0]) for p in poses), strict=True)
    pm = build_plant_model(default_params(), 'z')
    plant = OctopodPlant(pm, ModuleState(x_c=np.stack(x0), R=np.stack(R0)),
                         np.asarray(joints[0].position).reshape(8, 9))
    measured = _msgs(run.bag, topics.MEASURED_JOINT_STATES)
    contacts = _msgs(run.bag, topics.CONTACTS)
    m1 = _msgs(run.bag, topics.MODULE_MEASURED_POSE['module1'])
    errors = _msgs(run.bag, topics.TRACKING_ERROR)
    for k in range(N):
        x1, R1 = _pose(m1[k])
        x_now, R_now, _ = plant.module_pose()  # published before the command of tick k acts
        np.testing.assert_array_equal(x1, x_now[0])
        np.testing.assert_allclose(R1, R_now[0], rtol=0, atol=1e-14)  # through a quaternion
        q, qd = np.asarray(joints[k].position), np.asarray(joints[k].velocity)
        s = plant.step(PlantCommand(np.asarray(cmds[k].effort), q[_ACT], qd[_ACT]))
        np.testing.assert_array_equal(s.x[0], x_now[0])
        np.testing.assert_array_equal(measured[k].position, s.theta.ravel())
        np.testing.assert_array_equal(np.asarray(measured[k].effort)[_ACT], s.effort)
        np.testing.assert_array_equal(np.reshape(contacts[k].force, (-1, 3)), s.contact_force)
        np.testing.assert_array_equal(contacts[k].in_contact, s.in_contact)
        np.testing.assert_array_equal(contacts[k].slip, s.slip)
        e = errors[k].vector
        np.testing.assert_array_equal([e.x, e.y, e.z], s.x[0] - _pose(poses[0][k])[0])
    assert np.asarray(measured[0].effort)[np.setdiff1d(np.arange(72), _ACT)].tolist() == [0.0] * 48
    assert list(contacts[0].name) == [f'leg{i}' for i in range(1, 9)]


def _same_bags(one: RunResult, two: RunResult) -> None:
    assert sorted(two.counts) == sorted(one.counts)
    for topic in sorted(one.counts):
        a = [(r.t_ns, r.msg) for r in read_bag(one.bag, [topic])]
        b = [(r.t_ns, r.msg) for r in read_bag(two.bag, [topic])]
        assert a == b, topic


def test_two_runs_give_identical_bags(run: RunResult, tmp_path: Path) -> None:
    _same_bags(run, _run(tmp_path))


def test_two_feedback_runs_give_identical_bags(feedback_run: RunResult, tmp_path: Path) -> None:
    _same_bags(feedback_run, _run(tmp_path, feedback='swing_pose'))


def test_figures_of_merit_from_the_bag(run: RunResult, tmp_path: Path) -> None:
    data = load_plant_run(run.bag)
    assert data.t.shape == (N,) and data.force.shape == (N, 8, 3)
    m = plant_metrics(data)
    errors = np.array([[r.msg.vector.x, r.msg.vector.y, r.msg.vector.z]
                       for r in read_bag(run.bag, [topics.TRACKING_ERROR])])
    assert m['max_error'] == pytest.approx(np.linalg.norm(errors, axis=1).max(), rel=1e-12)
    assert m['duration'] == pytest.approx(DURATION)
    assert m['rms_pd'] > 0.0 and m['rms_ff'] > 0.0
    paths = write_plant_figures(data, tmp_path)
    assert [p.name for p in paths] == [f'{run.bag.name}_{n}.png' for n in ('cg_path', 'tracking_error',
                                                                           'foot_forces')]
    assert all(p.stat().st_size > 10_000 for p in paths)


def test_the_controller_closes_the_loop_on_the_measured_pose_of_the_same_tick(feedback_run: RunResult) -> None:
    """joint_command of tick k = the core feedback law on the measured poses stamped k (the edge),
    and the plant tracked exactly those targets."""
    run = feedback_run
    assert run.ok and set(FEEDBACK_TOPICS) <= set(run.counts)
    assert _stamps(run.bag, topics.JOINT_COMMAND) == [k * 10_000_000 for k in range(N)]
    joints = _msgs(run.bag, topics.JOINT_STATES)
    gait = _msgs(run.bag, topics.GAIT_PHASE)
    feet = _msgs(run.bag, topics.FOOT_TARGETS)
    measured = [_msgs(run.bag, t) for t in topics.MEASURED_POSE_TOPICS]
    command = _msgs(run.bag, topics.JOINT_COMMAND)
    p = default_params()
    previous, corrected = None, 0
    for k in range(N):
        x, R = zip(*(_pose(m[k]) for m in measured), strict=True)
        target = np.reshape(feet[k].position, (-1, 3))
        plan = np.asarray(joints[k].position).reshape(8, 9)
        out = swing_pose_targets(p, ModuleState(x_c=np.stack(x), R=np.stack(R)), target,
                                 np.array(gait[k].stance), plan, previous=previous)
        previous = out.theta
        np.testing.assert_array_equal(command[k].position, out.theta[:, ACTUATED_INDEX].ravel())
        np.testing.assert_array_equal(command[k].velocity, np.asarray(joints[k].velocity)[_ACT])
        corrected += int(np.any(out.theta != plan))
    assert corrected > N // 2  # the swing legs' targets did move with the measured pose
    # the plant's drives tracked the controller's targets: the PD share of tick k uses them
    effort = np.array([np.asarray(m.effort)[_ACT] for m in _msgs(run.bag, topics.MEASURED_JOINT_STATES)])
    q = np.array([np.asarray(m.position)[_ACT] for m in _msgs(run.bag, topics.MEASURED_JOINT_STATES)])
    qd = np.array([np.asarray(m.velocity)[_ACT] for m in _msgs(run.bag, topics.MEASURED_JOINT_STATES)])
    tau = np.array([m.effort for m in _msgs(run.bag, topics.TORQUE_COMMAND)])
    q_ref = np.array([m.position for m in command])
    qd_ref = np.array([m.velocity for m in command])
    kp, kd = np.tile(DriveGains().kp_per_type, 8), np.tile(DriveGains().kd_per_type, 8)  # the defaults
    np.testing.assert_allclose(effort, tau + kp * (q_ref - q) + kd * (qd_ref - qd), rtol=0, atol=1e-9)


def test_feedback_controller_none_passes_the_plan_through(tmp_path: Path) -> None:
    """With feedback 'none' the controller node forwards the plan's targets: the plant does exactly
    what it does without the controller (bit for bit)."""
    from dataclasses import replace

    from helpers.rosutil import next_domain_id

    from closed_chain_sim.runtime.graph.graph import NodeSpec
    from octopod_ros.graph import CONTROLLER

    base = octopod_graph(OctopodRun.of(duration=0.5, gamma_f=0.0375, graph='plant', controller='closed_loop'))
    routed = octopod_graph(OctopodRun.of(duration=0.5, gamma_f=0.0375, graph='plant', controller='closed_loop',
                                        feedback='swing_pose'))
    routed = replace(routed, run_name=base.run_name, nodes=tuple(
        NodeSpec(n.decl, {**n.parameters, 'feedback': 'none'}) if n.decl == CONTROLLER.decl else n
        for n in routed.nodes))

    a = run_graph(base, tmp_path / 'a', execution=Execution(domain_id=next_domain_id(), timeout=300.0))
    b = run_graph(routed, tmp_path / 'b', execution=Execution(domain_id=next_domain_id(), timeout=300.0))
    for topic in PLANT.publishes:
        assert [r.msg for r in read_bag(a.bag, [topic])] == [r.msg for r in read_bag(b.bag, [topic])], topic


@pytest.mark.parametrize(('overrides', 'match'), [
    # the ground of the planned walk (plan_ground): refused where the cylinder is no graph z = h(x, y)
    ({'surface': 'sqrt(x**2 + (z + 0.8)**2) - 0.8', 'curve': ['0', 'gamma', '0'], 'gamma_f': 0.5, 'duration': 10.0},
     r"octopod_plant parameters: surface 'sqrt\(x\*\*2 \+ \(z \+ 0\.8\)\*\*2\) - 0\.8': no height z .*not a graph"),
    ({'surface': 'z - 0.05*sin(2*x)'}, r'octopod_plant parameters: .*the plant builds its ground from the planned '
                                       r'walk, which fails: .*the curve is not on the surface'),
    ({'internal_rate_hz': 1234.0}, r'internal_rate_hz = 1234\.0 Hz: the tick 1/rate_hz = 10000000 ns must be a whole'),
    ({'kp': [1.0, 2.0]}, r'parameter kp = \[1\.0, 2\.0\]: expected 3 values, got 2'),
    ({'kd': [1.0, -2.0, 3.0]}, r'parameter kd = \[1\.0, -2\.0, 3\.0\]: must be >= 0'),
    ({'friction': -1.0}, r'parameter friction = -1\.0: must be >= 0'),
    ({'impratio': 0.5}, r'parameter impratio = 0\.5: must be >= 1'),
    ({'target': 'spline'}, r"parameter target = 'spline': expected one of \['linear', 'hold'\]"),
    ({'drive_targets': 'x'}, r"parameter drive_targets = 'x': expected one of \['joint_states', 'joint_command', "
                             r"'controller'\]"),
    ({'noslip_iterations': -1}, r'parameter noslip_iterations = -1: must be >= 0'),
    ({'rate_hz': 0.0}, r'parameter rate_hz = 0\.0 Hz: must be > 0'),
    ({'internal_rate_hz': 100.0}, r'internal_rate_hz = 100 Hz is too low: its MuJoCo step of 0\.01 s must be at most '
                                  r'half the contact time constant 0\.004 s; valid range: internal_rate_hz >= 500 Hz'),
])
def test_bad_plant_parameters_are_refused(overrides: dict, match: str) -> None:
    from octopod_ros.nodes.plant_node import OctopodPlantNode

    with pytest.raises(ParameterError, match=match):
        OctopodPlantNode.check_parameters(overrides)


def test_plant_graph_options() -> None:
    g = octopod_graph(OctopodRun.of(duration=4.0, graph='plant', controller='open_loop', friction=0.5))
    assert g.run_name == 'line_plane_4s_friction0.5_dynamic_plant_open_loop'
    params = _node(g, 'OctopodPlantNode')
    assert params['kp'] == [0.0, 0.0, 0.0] and params['friction'] == 0.5 and params['feedforward'] is True
    slope = octopod_graph(OctopodRun.of(graph='plant', controller='closed_loop', surface='z - 0.1*x',
                                       curve=['gamma', '0', '0.1*gamma']))
    assert {n.factory.split(':')[1]: n.parameters.get('surface') for n in slope.nodes} == dict.fromkeys(
        ('OctopodTrajectoryNode', 'OctopodGaitNode', 'OctopodDynamicsNode', 'OctopodPlantNode',
         'OctopodVisualsNode'), 'z - 0.1*x') | {'OctopodIKNode': None}  # the plant's ground is the plan's surface
    assert set(PLANT_TOPICS) == set(g.record_topics) and g.lockstep_topics == (topics.TRACKING_ERROR,)
    assert octopod_graph(OctopodRun.of(graph='plant')).run_name == 'line_plane_40s_dynamic_plant_balance'
    assert (octopod_graph(OctopodRun.of(graph='plant', controller='closed_loop')).run_name
            == 'line_plane_40s_dynamic_plant_closed_loop')
    qp = octopod_graph(OctopodRun.of(graph='plant', controller='closed_loop', force_distribution='contact_qp',
                                    feedback='swing_pose'))
    assert qp.run_name == 'line_plane_40s_dynamic_contact_qp_plant_closed_loop_swing_pose'
    assert [n.factory.split(':')[1] for n in qp.nodes][-3:] == ['OctopodControllerNode', 'OctopodPlantNode',
                                                                'OctopodVisualsNode']
    assert _node(qp, 'OctopodPlantNode')['drive_targets'] == 'joint_command'
    assert set(FEEDBACK_TOPICS) == set(qp.record_topics)
    with pytest.raises(ParameterError,
                       match=r"controller = 'p': expected one of \['balance', 'closed_loop', 'pd_only'"):
        OctopodRun.of(graph='plant', controller='p')
    with pytest.raises(ParameterError, match=r"feedback = 'raibert': expected one of \['none', 'swing_pose'\]"):
        OctopodRun.of(graph='plant', controller='closed_loop', feedback='raibert')
    with pytest.raises(ParameterError, match=r"--controller open_loop sets \['kp'\] itself"):
        OctopodRun.of(graph='plant', controller='open_loop', kp=[1.0, 1.0, 1.0])
    with pytest.raises(ParameterError, match=r'--friction needs the plant graph'):
        OctopodRun.of(friction=0.5)


def test_runner_options_of_the_plant_graph() -> None:
    from closed_chain_sim.runtime.graph.registry import robot
    from closed_chain_sim.spec.names import name_token

    g = robot('octopod').graph(['--graph', 'plant', '--controller', 'pd_only', '--kp', '100', '100', '150',
                                '--friction', '2', '--duration', '4'])
    assert g.run_name == f'line_plane_4s_friction2_kp{name_token([100.0, 100.0, 150.0])}_dynamic_plant_pd_only'
    plant = _node(g, 'OctopodPlantNode')
    assert plant['kp'] == [100.0, 100.0, 150.0] and plant['friction'] == 2.0 and plant['feedforward'] is False
    assert plant['kd'] == [5.0, 5.0, 5.0]  # every value of the run reaches the node, defaults too


def test_figures_command_line(run: RunResult, dynamics_bag: Path, tmp_path: Path,
                              capsys: pytest.CaptureFixture[str]) -> None:
    from octopod_ros.visuals.plant_figures import main

    assert main([str(run.bag), '--out', str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{run.bag.name} {{'duration': 2.0") and "'rms_error'" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        f'{run.bag.name}_{n}.png' for n in ('cg_path', 'tracking_error', 'foot_forces'))
    assert main([str(dynamics_bag), '--out', str(tmp_path)]) == 2
    assert capsys.readouterr().err.endswith('/line_plane_0.2s_gamma_f0.015_dynamic: no /octopod/tracking_error '
                                            'messages: not an octopod plant run\n')
    assert main([str(tmp_path / 'missing')]) == 2
    assert 'missing' in capsys.readouterr().err
    assert main([str(run.bag), '--surface', 'z - sin(x)']) == 2
    assert "surface 'z - sin(x)': not a plane a*x + b*y + c*z + d = 0" in capsys.readouterr().err


@pytest.fixture(scope='module')
def dynamics_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A bag without the plant: the first ticks of a dynamics graph (run before capsys captures)."""
    from helpers.rosutil import next_domain_id

    graph = octopod_graph(OctopodRun.of(duration=0.2, gamma_f=0.015))
    return run_graph(graph, tmp_path_factory.mktemp('dyn'),
                     execution=Execution(domain_id=next_domain_id(), timeout=300.0)).bag

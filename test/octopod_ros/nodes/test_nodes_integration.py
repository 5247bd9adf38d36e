"""The octopod graph end to end: real nodes on sim time, recorded, compared with the batch core."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.runner import RunResult, run_graph
from closed_chain_sim.spec.execution import Execution
from octopod_ros.core import default_params, walk_dynamics, walk_joints
from octopod_ros.graph import DYNAMIC_TICK_TOPICS, octopod_graph
from octopod_ros.runspec import OctopodRun

pytestmark = [pytest.mark.ros]

DURATION = 2.0
N = 201  # ticks 0..200 at 100 Hz


@pytest.fixture(scope='module')
def run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    from helpers.rosutil import next_domain_id

    return run_graph(octopod_graph(OctopodRun.of(duration=DURATION)), tmp_path_factory.mktemp('octopod'),
                     execution=Execution(domain_id=next_domain_id(), timeout=300.0))


@pytest.fixture(scope='module')
def plan() -> Any:
    from octopod_ros.nodes.common import plan_of

    return plan_of({'duration': DURATION})


def _field(bag: Path, topic: str, name: str) -> np.ndarray:
    return np.array([getattr(r.msg, name) for r in read_bag(bag, [topic])])


def test_every_topic_has_one_message_per_tick(run: RunResult) -> None:
    for topic in DYNAMIC_TICK_TOPICS:
        assert run.counts[topic] == N, topic
    assert run.errors == 0
    # /diagnostics: only the OK status of each of the 5 nodes at its first output of each sim second
    reports = [(r.t_ns, s.level, s.name) for r in read_bag(run.bag, ['/diagnostics']) for s in r.msg.status]
    seconds = [k * 10**9 for k in range(int(DURATION) + 1)]
    nodes = {'/octopod_trajectory', '/octopod_gait', '/octopod_ik', '/octopod_dynamics', '/octopod_visuals'}
    assert sorted(reports) == sorted((t, b'\x00', n) for t in seconds for n in nodes)
    assert {t: run.counts[t] for t in run.published} == run.published  # nothing lost
    for topic in DYNAMIC_TICK_TOPICS[1:]:
        assert [r.t_ns for r in read_bag(run.bag, [topic])] == [k * 10_000_000 for k in range(N)], topic


def test_joint_angles_and_rates_equal_the_batch_ik(run: RunResult, plan: Any) -> None:
    p = default_params()
    ik, rates = walk_joints(p, plan)
    np.testing.assert_allclose(_field(run.bag, '/octopod/joint_states', 'position'), ik.theta.reshape(N, 72),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(_field(run.bag, '/octopod/joint_states', 'velocity'),
                               rates.theta_dot.reshape(N, 72), rtol=0, atol=1e-10)
    np.testing.assert_allclose(_field(run.bag, '/octopod/joint_kinematics', 'acceleration'),
                               rates.theta_ddot.reshape(N, 72), rtol=0, atol=1e-8)


def test_torques_equal_walk_dynamics(run: RunResult, plan: Any) -> None:
    want = walk_dynamics(default_params(), plan, static=False)
    np.testing.assert_allclose(_field(run.bag, '/octopod/torque_command', 'effort'), want.tau.reshape(N, 24),
                               rtol=0, atol=1e-9)
    dyn = [r.msg for r in read_bag(run.bag, ['/octopod/dynamics'])]
    forces = np.array([np.reshape(m.reaction_force, (9, 3)) for m in dyn])  # flat x, y, z per reaction
    np.testing.assert_allclose(forces[:, :8], want.F07, rtol=0, atol=1e-9)
    np.testing.assert_allclose(forces[:, 8], np.einsum('nij,nj->ni', plan.R[:, 0], want.F12), rtol=0, atol=1e-9)
    assert np.array_equal([m.reaction_moment for m in dyn], np.zeros((N, 27)))
    assert list(dyn[0].reaction_name) == [f'leg{i}_F07' for i in range(1, 9)] + ['F12']


def test_gait_phase_and_foot_targets_are_the_plan(run: RunResult, plan: Any) -> None:
    phases = [r.msg for r in read_bag(run.bag, ['/octopod/gait_phase'])]
    assert np.array_equal([m.stance for m in phases], plan.stance)
    assert [m.step_index for m in phases] == plan.step.tolist()
    feet = [r.msg for r in read_bag(run.bag, ['/octopod/foot_targets'])]
    assert {tuple(m.leg_name) for m in feet} == {tuple(f'leg{i}' for i in range(1, 9))}
    for field, want in (('position', plan.feet_p), ('velocity', plan.feet_v), ('acceleration', plan.feet_a)):
        np.testing.assert_array_equal([np.reshape(getattr(m, field), (8, 3)) for m in feet], want)  # leg-major


@pytest.mark.parametrize(('node', 'overrides', 'match'), [
    ('trajectory', {'duration': 0.0}, r'parameter duration = 0.0 s: must be > 0'),
    ('trajectory', {'duration': -1.0}, r'parameter duration = -1.0'),
    ('trajectory', {'curve': ['spiral']},
     r"parameter curve .*unknown built-in curve 'spiral'; valid: \['circle', 'line'\]"),
    ('trajectory', {'surface': "__import__('os').system('true')"}, r'parameter surface'),
    ('trajectory', {'curve': ['gamma', 'open("/etc/passwd")', '0']}, r'parameter curve'),
    ('trajectory', {'body_height': 0.0}, r'parameter body_height = 0.0 m: must be > 0'),
    ('gait', {'stride': -0.1}, r'parameter stride = -0.1 m: must be > 0'),
    ('gait', {'beta': 2.0}, r'parameter beta = 2.0 rad: must satisfy \|beta\| < pi/2'),
    ('ik', {'L_s': 0.0}, r'parameter L_s = 0.0 m: must be > 0'),
    ('dynamics', {'mode': 'quasi'}, r"parameter mode = 'quasi': expected one of \['static', 'dynamic'\]"),
])
def test_bad_parameters_are_refused(node: str, overrides: dict, match: str) -> None:
    from octopod_ros.nodes.dynamics_node import OctopodDynamicsNode
    from octopod_ros.nodes.gait_node import OctopodGaitNode
    from octopod_ros.nodes.ik_node import OctopodIKNode
    from octopod_ros.nodes.trajectory_node import OctopodTrajectoryNode

    cls = {'trajectory': OctopodTrajectoryNode, 'gait': OctopodGaitNode, 'ik': OctopodIKNode,
           'dynamics': OctopodDynamicsNode}[node]
    with pytest.raises(ParameterError, match=match):
        cls.check_parameters(overrides)


def test_unreachable_foot_is_reported_naming_the_leg(ros_context: Any, plan: Any) -> None:
    from rclpy.parameter import Parameter

    from octopod_ros.nodes.common import foot_targets_msg, module_references_msg, quat_xyzw
    from octopod_ros.nodes.ik_node import OctopodIKNode

    node = OctopodIKNode(context=ros_context, parameter_overrides=[Parameter('L_s', value=0.22)])
    reports: list[str] = []
    original = node.diagnostics.error
    node.diagnostics.error = lambda msg, stamp, **kw: (reports.append(msg), original(msg, stamp, **kw))
    try:
        k = 0
        modules = module_references_msg(0, plan.x[k], quat_xyzw(plan.R[k]), plan.v[k], plan.omega[k], plan.a[k],
                                        plan.alpha[k], (0.0, 0.0, 0.0), 'm')
        feet_p = np.array(plan.feet_p[k])
        feet_p[4] += (0.0, 2.0, 0.0)  # leg 5 two metres out
        node.solve(0, modules, foot_targets_msg(0, feet_p, plan.feet_v[k], plan.feet_a[k]))
        assert node.diagnostics.errors == 1 and 'leg 5' in reports[0], reports
        assert node.published == {}
        short = foot_targets_msg(0, plan.feet_p[k], plan.feet_v[k], plan.feet_a[k])
        short.velocity = short.velocity[:21]  # a foreign publisher's malformed message: reported, not a crash
        node.solve(0, modules, short)
        assert node.diagnostics.errors == 2 and reports[1].endswith(
            'foot_targets: position, velocity, acceleration have [24, 21, 24] values, expected 24 each '
            '(x, y, z per leg)'), reports
        zero = module_references_msg(0, plan.x[k], np.zeros((2, 4)), plan.v[k], plan.omega[k], plan.a[k],
                                     plan.alpha[k], (0.0, 0.0, 0.0), 'm')
        node.solve(0, zero, foot_targets_msg(0, plan.feet_p[k], plan.feet_v[k], plan.feet_a[k]))
        assert node.diagnostics.errors == 3 and reports[2].endswith(
            'module_references: orientation norms [0.0, 0.0]: expected unit quaternions (x, y, z, w)'), reports
        node.solve(0, modules, foot_targets_msg(0, plan.feet_p[k], plan.feet_v[k], plan.feet_a[k]))
        assert node.published == {'/octopod/joint_states': 1, '/octopod/joint_kinematics': 1}  # still running
    finally:
        node.destroy_node()

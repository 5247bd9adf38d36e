"""The contact QP in the octopod graph: node parameters, diagnostics, recorded results.

A 2 s walk at the thesis speed with μ = 0.2, low enough that about half of the ticks have no
contact-feasible distribution: the graph must keep running (one message per tick on every topic),
report each such tick on /diagnostics, and record exactly what the batch core computes.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.graph.registry import robot
from closed_chain_sim.runtime.runner import RunResult, run_graph
from closed_chain_sim.spec.execution import Execution
from octopod_ros.core import default_params
from octopod_ros.core.dynamics.contact_model import ContactModel
from octopod_ros.core.dynamics.walk_contact import walk_force_distribution
from octopod_ros.graph import DYNAMIC_TICK_TOPICS, octopod_graph
from octopod_ros.runspec import OctopodRun

pytestmark = [pytest.mark.ros]

DURATION, MU = 2.0, 0.2
N = 201


@pytest.fixture(scope='module')
def graph() -> Any:
    return octopod_graph(OctopodRun.of(duration=DURATION, gamma_f=3.0 * DURATION / 40.0,
                                       force_distribution='contact_qp', mu=MU))


@pytest.fixture(scope='module')
def run(graph: Any, tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    from helpers.rosutil import next_domain_id

    return run_graph(graph, tmp_path_factory.mktemp('octopod_qp'),
                     execution=Execution(domain_id=next_domain_id(), timeout=300.0))


@pytest.fixture(scope='module')
def batch(graph: Any) -> Any:
    from octopod_ros.nodes.common import plan_of

    plan = plan_of(graph.nodes[1].parameters)
    return walk_force_distribution(default_params(), plan, model=ContactModel(mu=MU), warm=False)


def test_tipping_ticks_are_certified_by_the_dense_reference(batch: Any) -> None:
    """Where the fallback relaxes the normal forces, no pushing distribution exists at any μ."""
    from octopod_ros.core import BodyKinematics, assemble_blocks, to_dense, walk_kinematics

    from ..oracles.clarabel_contact import dense_contact_qp

    tipping = np.flatnonzero(batch.normal_violation.max(axis=1) > 1e-7)
    assert tipping.size >= 1  # this walk has some (legs 2, 8 lifting off at t = 0.93 s)
    ks = np.r_[tipping, tipping[0] - 1]  # and a neighbour that can push
    p = default_params()
    from octopod_ros.nodes.common import plan_of

    plan = plan_of({'duration': DURATION, 'gamma_f': 3.0 * DURATION / 40.0})
    kin = walk_kinematics(p, plan)
    blocks = assemble_blocks(p, BodyKinematics(*(np.asarray(f)[ks] for f in kin)), plan.stance[ks])
    A, b = to_dense(blocks)
    up = np.tile([0.0, 0.0, 1.0], (8, 1))
    verdicts = [dense_contact_qp(A[k], b[k], blocks.stance[k], up, mu=1e3, cone='soc')[1] for k in range(len(ks))]
    assert verdicts == ['PrimalInfeasible'] * tipping.size + ['Solved']


def test_run_name_and_node_parameters(graph: Any) -> None:
    assert graph.run_name == 'line_plane_2s_gamma_f0.15_dynamic_contact_qp_mu0.2'
    from octopod_ros.nodes.dynamics_node import OctopodDynamicsNode

    (node,) = (n for n in graph.nodes if n.factory.endswith(':OctopodDynamicsNode'))
    params = {**OctopodDynamicsNode.defaults(), **node.parameters}  # what the node runs with
    got = (params['force_distribution'], params['mu'], params['f_min'], params['surface'])
    assert got == ('contact_qp', MU, 0.0, 'z')


def test_infeasible_ticks_are_reported_and_the_graph_keeps_running(run: RunResult, batch: Any) -> None:
    bad = np.flatnonzero(~batch.feasible)
    assert 20 < bad.size < N - 20  # both kinds of ticks
    for topic in DYNAMIC_TICK_TOPICS:
        assert run.counts[topic] == N, topic
    statuses = [s for r in read_bag(run.bag, ['/diagnostics']) for s in r.msg.status]
    reported = [s for s in statuses if s.level != DiagnosticStatus.OK]  # besides the periodic OK status
    assert {s.level for s in reported} == {DiagnosticStatus.ERROR}
    assert len(reported) == bad.size
    first = reported[0].message
    assert first.startswith(f'octopod dynamics: contact QP infeasible at t = {bad[0] / 100:.3f} s: no force '
                            f'distribution satisfies the contact conditions')
    assert 'mu = 0.2 4-face pyramid' in first


def test_recorded_forces_and_torques_are_the_batch_contact_qp(run: RunResult, batch: Any) -> None:
    dyn = [r.msg for r in read_bag(run.bag, ['/octopod/dynamics'])]
    tau = np.array([r.msg.effort for r in read_bag(run.bag, ['/octopod/torque_command'])])
    F07 = np.array([np.reshape(m.reaction_force, (9, 3))[:8] for m in dyn])
    np.testing.assert_allclose(tau, batch.dynamics.tau.reshape(N, 24), rtol=0, atol=1e-7)
    np.testing.assert_allclose(F07, batch.dynamics.F07, rtol=0, atol=1e-7)
    assert {m.force_distribution for m in dyn} == {'contact_qp'}
    violation = np.array([m.contact_violation for m in dyn])
    np.testing.assert_allclose(violation, np.maximum(batch.normal_violation, batch.friction_violation).max(axis=1),
                               rtol=0, atol=1e-7)
    assert np.all(violation[batch.feasible] <= 1e-7) and np.all(violation[~batch.feasible] > 1e-7)
    # no foot pulls, except where pushing alone is impossible (certified below, and reported so)
    tipping = np.flatnonzero(batch.normal_violation.max(axis=1) > 1e-7)
    assert np.all(np.delete(F07[..., 2], tipping, axis=0) >= -1e-7)
    assert tipping.size <= 5
    for k in tipping:
        assert 'the robot would tip' in batch.messages[k]


@pytest.mark.parametrize(('overrides', 'match'), [
    ({'force_distribution': 'lp'}, r"parameter force_distribution = 'lp': expected one of \['min_norm', 'contact_"),
    ({'mu': 0.0}, r'parameter mu = 0.0: must be > 0'),
    ({'mu': -1.0}, r'parameter mu = -1.0: must be > 0'),
    ({'f_min': -0.5}, r'parameter f_min = -0.5 N: must be >= 0'),
    ({'surface': 'z +'}, r"parameter surface = 'z \+': "),
])
def test_bad_contact_parameters_are_refused(overrides: dict[str, Any], match: str) -> None:
    from octopod_ros.nodes.dynamics_node import OctopodDynamicsNode

    with pytest.raises(ParameterError, match=match):
        OctopodDynamicsNode.check_parameters(overrides)


def test_runner_cli_options() -> None:
    octopod = robot('octopod')
    graph = octopod.graph(['--force-distribution', 'contact_qp', '--mu', '0.8', '--f-min', '5', '--duration', '4'])
    assert graph.run_name == 'line_plane_4s_dynamic_contact_qp_mu0.8_fmin5'
    assert octopod.graph(['--duration', '4']).run_name == 'line_plane_4s_dynamic'
    with pytest.raises(SystemExit):
        octopod.graph(['--force-distribution', 'lp'])
    with pytest.raises(ParameterError, match=r"--force-distribution: parameter force_distribution = 'lp'"):
        OctopodRun.of(force_distribution='lp')


def test_contact_counts_and_the_side_by_side_figure(run: RunResult, batch: Any, tmp_path: Any) -> None:
    from octopod_ros.visuals.distribution import contact_counts, distribution_figure
    from octopod_ros.visuals.figures import load_walk

    walk = load_walk(run.bag)
    counts = contact_counts(walk, run.bag)
    tipping = int((batch.normal_violation.max(axis=1) > 1e-7).sum())
    assert counts.distribution == 'contact_qp' and counts.ticks == N
    assert counts.pulling_ticks == tipping  # only where no pushing distribution exists
    assert counts.violation_ticks == int((~batch.feasible).sum())
    np.testing.assert_allclose(counts.max_violation,
                               np.maximum(batch.normal_violation, batch.friction_violation).max(), atol=1e-7)
    path = distribution_figure([(walk, counts)], tmp_path / 'force_distribution.png')
    assert path.stat().st_size > 20_000 and path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'

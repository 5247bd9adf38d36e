"""The octopod IK and dynamics nodes give a batch of ticks exactly the messages and the reports of
the same ticks one at a time, also when ticks in the middle of the batch fail
(docs/decisions/speed-batching-nodes.md): every published message is compared field by field, exactly (rclpy's message
equality; not the serialised bytes: rclpy's serialiser leaves the CDR padding unset)."""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.runtime.wire.messages import float64_seq, header
from closed_chain_sim_msgs.msg import GaitPhase, JointKinematics
from octopod_ros import topics
from octopod_ros.core import JOINT_NAMES, WalkConfig, default_params, plan_walk, walk_joints
from octopod_ros.nodes.common import foot_targets_msg, module_references_msg, quat_xyzw
from octopod_ros.nodes.dynamics_node import OctopodDynamicsNode
from octopod_ros.nodes.ik_node import OctopodIKNode

pytestmark = [pytest.mark.ros]

TICKS = range(1412, 1424)  # the contact QP is infeasible at μ = 1 on 1420, 1421
BAD_IK = (1415, 1419)
BAD_DYNAMICS = 1417
DT = 10_000_000


@functools.lru_cache(maxsize=1)
def plan() -> Any:
    """The thesis walk."""
    return plan_walk(WalkConfig())


def modules_msg(k: int, quat: Any = None) -> Any:
    p = plan()
    return module_references_msg(k * DT, p.x[k], quat_xyzw(p.R[k]) if quat is None else quat, p.v[k], p.omega[k],
                                 p.a[k], p.alpha[k], (0.0, 0.0, 0.0), 'line')


def feet_msg(k: int, shift: float = 0.0) -> Any:
    p = plan()
    feet = np.array(p.feet_p[k])
    feet[4, 1] += shift  # leg 5 out of reach for a large shift
    return foot_targets_msg(k * DT, feet, p.feet_v[k], p.feet_a[k])


class Capture:
    """Every message a node publishes (topic, message) and every error it reports."""

    def __init__(self, node: Any) -> None:
        self.out: list[tuple[str, Any]] = []
        self.errors: list[str] = []
        publish, error = node.publish, node.diagnostics.error
        node.publish = lambda pub, msg: (self.out.append((pub.topic_name, msg)), publish(pub, msg))
        node.diagnostics.error = lambda msg, stamp, **kw: (self.errors.append(msg), error(msg, stamp, **kw))


def ik_ticks(failing: bool) -> list[tuple[int, dict[str, Any]]]:
    """The ticks; if ``failing``, leg 5 unreachable at BAD_IK[0] and a non-unit quaternion at BAD_IK[1]."""
    out = []
    for k in TICKS:
        modules = modules_msg(k, np.zeros((2, 4)) if failing and k == BAD_IK[1] else None)
        feet = feet_msg(k, 2.0 if failing and k == BAD_IK[0] else 0.0)
        out.append((k * DT, {topics.MODULE_REFERENCES: modules, topics.FOOT_TARGETS: feet}))
    return out


@pytest.mark.parametrize('failing', [False, True])
def test_ik_batch_equals_tick_by_tick(ros_context: Any, failing: bool) -> None:
    """One batch call (``failing``: redone tick by tick, two ticks reported and skipped)."""
    batch, single = OctopodIKNode(context=ros_context), OctopodIKNode(context=ros_context)
    try:
        got, want = Capture(batch), Capture(single)
        ticks = ik_ticks(failing)
        batch.solve_batch(ticks[:1])      # the first tick alone (nothing to stream from), then the rest at once
        batch.solve_batch(ticks[1:])
        for t_ns, g in ticks:
            single.solve(t_ns, g[topics.MODULE_REFERENCES], g[topics.FOOT_TARGETS])
        assert len(got.out) == 2 * (len(ticks) - 2 * failing) and got.out == want.out
        assert got.errors == want.errors and len(got.errors) == 2 * failing
        if failing:
            assert 'leg 5' in got.errors[0] and 'orientation norms' in got.errors[1]
        assert np.array_equal(batch.theta_prev, single.theta_prev)
    finally:
        batch.destroy_node()
        single.destroy_node()


def dynamics_ticks(failing: bool) -> list[tuple[int, dict[str, Any]]]:
    """The ticks with the IK's joint angles, rates and accelerations; if ``failing``, wrong joint
    names at BAD_DYNAMICS."""
    p = plan()
    ik, rates = walk_joints(default_params(), p)
    out = []
    for k in TICKS:
        names = list(reversed(JOINT_NAMES)) if failing and k == BAD_DYNAMICS else list(JOINT_NAMES)
        joints = JointKinematics(header=header(k * DT, ''), name=names, position=float64_seq(ik.theta[k]),
                                 velocity=float64_seq(rates.theta_dot[k]),
                                 acceleration=float64_seq(rates.theta_ddot[k]))
        gait = GaitPhase(header=header(k * DT), leg_name=list(topics.LEG_NAMES), stance=[bool(b) for b in p.stance[k]],
                         swing_progress=[0.0] * 8)
        out.append((k * DT, {topics.MODULE_REFERENCES: modules_msg(k), topics.TOPICS['joint_kinematics']: joints,
                             topics.GAIT_PHASE: gait}))
    return out


@pytest.mark.parametrize('failing', [False, True])
@pytest.mark.parametrize('distribution', ['min_norm', 'contact_qp'])
def test_dynamics_batch_equals_tick_by_tick(ros_context: Any, distribution: str, failing: bool) -> None:
    """One batch call (``failing``: redone tick by tick, the bad tick reported and skipped); the
    contact QP's infeasible ticks are reported in the batch as alone."""
    from rclpy.parameter import Parameter

    params = [Parameter('force_distribution', value=distribution)]
    batch = OctopodDynamicsNode(context=ros_context, parameter_overrides=params)
    single = OctopodDynamicsNode(context=ros_context, parameter_overrides=params)
    try:
        got, want = Capture(batch), Capture(single)
        ticks = dynamics_ticks(failing)
        batch.command_batch(ticks)
        for t_ns, g in ticks:
            single.command(t_ns, *(g[t] for t in (topics.MODULE_REFERENCES, topics.TOPICS['joint_kinematics'],
                                                 topics.GAIT_PHASE)))
        assert len(got.out) == 2 * (len(ticks) - failing) and got.out == want.out
        assert got.errors == want.errors
        assert sum('names do not match' in e for e in got.errors) == failing
        assert sum('contact QP infeasible' in e for e in got.errors) == (2 if distribution == 'contact_qp' else 0)
    finally:
        batch.destroy_node()
        single.destroy_node()

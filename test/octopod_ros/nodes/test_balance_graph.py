"""The balance controller in the plant graph: clock -> trajectory + gait -> IK -> controller <->
MuJoCo plant, real rclpy nodes on sim time, recorded.

References: the library loop (:func:`octopod_ros.core.control.loop.run_closed_loop`, the same per-tick
calls without ROS) over the same ticks; the core controller called on the recorded inputs of a
tick (its recorded command bit for bit); the plan's own contact QP (zero error through the node:
the same torques to 1e-9); a controller failure is a failed tick naming the tick, and the
command line then exits non-zero.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.runner import RunResult, run_graph
from closed_chain_sim.spec.execution import Execution
from octopod_ros import topics
from octopod_ros.core import (
    ACTUATED_INDEX,
    ACTUATED_JOINT_NAMES,
    BodyKinematics,
    WalkConfig,
    assemble_blocks,
    build_model,
    default_params,
    plan_walk,
)
from octopod_ros.core.control import BalanceController
from octopod_ros.core.control.landing import TouchdownRules
from octopod_ros.core.control.loop import run_closed_loop
from octopod_ros.core.dynamics.contact_qp import solve_contact_qp
from octopod_ros.core.dynamics.walk_contact import plan_normals
from octopod_ros.core.dynamics.walk_dynamics import walk_joints, walk_kinematics
from octopod_ros.core.planning.styles import gait_style
from octopod_ros.core.plant import DriveGains, plant_metrics
from octopod_ros.graph import BALANCE_TOPICS, octopod_graph
from octopod_ros.runspec import OctopodRun
from octopod_ros.visuals.plant_figures import load_control_report, load_plant_run

pytestmark = [pytest.mark.ros, pytest.mark.plant]

STOP = 1.5  # [s] simulated of the 40 s thesis path (the balanced gait's ramps need the whole walk)
N = 151  # ticks 0..150 (the stop tick included)


@functools.cache
def _plan() -> Any:
    return plan_walk(WalkConfig(**gait_style('balanced')._asdict()))


def _run(tmp: Path, **extra: Any) -> RunResult:
    from helpers.rosutil import next_domain_id

    return run_graph(octopod_graph(OctopodRun.of(graph='plant', stop_after=STOP, **extra)), tmp,
                     execution=Execution(domain_id=next_domain_id(), timeout=600.0))


@pytest.fixture(scope='module')
def run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    return _run(tmp_path_factory.mktemp('balance'))


def _by_stamp(bag: Path, topic: str) -> dict[int, Any]:
    out = {}
    for r in read_bag(bag, [topic]):
        s = r.msg.header.stamp
        out[s.sec * 10**9 + s.nanosec] = r.msg
    return out


@pytest.mark.slow
def test_every_topic_has_one_message_per_tick(run: RunResult) -> None:
    assert run.ok and run.errors == 0, run.failure_summary()
    assert {t: run.counts[t] for t in run.published} == run.published  # nothing lost
    assert set(run.counts) == set(BALANCE_TOPICS) | {'/diagnostics'}
    for topic in (topics.JOINT_COMMAND, topics.CONTROL_REPORT, topics.CONTROL_DYNAMICS, topics.TRACKING_ERROR):
        assert run.counts[topic] == N, topic
    # the state before each command: ticks 0..N (the last one after the last command)
    for topic in (*topics.MEASURED_TWIST_TOPICS, topics.FEEDBACK_JOINT_STATES):
        assert run.counts[topic] == N + 1, topic


@pytest.mark.slow
def test_the_recorded_command_is_the_core_controller_on_the_recorded_inputs(run: RunResult) -> None:
    from octopod_ros.nodes.controller_node import BALANCE_INPUTS, balance_inputs

    msgs = {t: _by_stamp(run.bag, t) for t in BALANCE_INPUTS}
    commands = _by_stamp(run.bag, topics.JOINT_COMMAND)
    ctl = BalanceController(build_model(default_params()))
    normals = plan_normals(_plan())
    for k in (0, 57, 149):
        t_ns = k * 10_000_000
        ref, meas = balance_inputs(t_ns, {t: msgs[t][t_ns] for t in BALANCE_INPUTS}, normals[k])
        out = ctl.step(ref, meas)
        cmd = commands[t_ns]
        assert np.array_equal(np.asarray(cmd.effort), out.tau_ff)
        assert np.array_equal(np.asarray(cmd.position), out.q_ref)
        assert np.array_equal(np.asarray(cmd.velocity), out.qd_ref)


@pytest.mark.slow
def test_the_graph_tracks_as_the_library_loop_on_the_same_ticks(run: RunResult) -> None:
    model = build_model(default_params())
    # the graph's default touchdown = 'plan': stance on the plan's clock (no touchdown rules)
    lib = run_closed_loop(model, _plan(), balance=BalanceController(model, rules=TouchdownRules(sensed=False)),
                          gains=DriveGains(kp=30.0, kd=1.0), ticks=N).run
    graph = load_plant_run(run.bag)
    assert graph.t.shape == lib.t.shape == (N,)
    # the node reads the measured poses through quaternion messages (rounding ~1e-16); the plant
    # contacts turn that into sub-micrometre differences over 1.5 s, not more
    np.testing.assert_allclose(graph.x_meas, lib.x_meas, rtol=0, atol=1e-6)
    np.testing.assert_allclose(graph.tau_cmd, lib.tau_cmd, rtol=0, atol=1e-3)
    a, b = plant_metrics(graph), plant_metrics(lib)
    for key in ('rms_error', 'max_error', 'final_error', 'max_stance_slip'):
        assert abs(a[key] - b[key]) < 1e-6, key
    assert a['max_error'] < 0.5e-3  # the balance controller holds the plan to well under 1 mm
    report = load_control_report(run.bag)
    assert report is not None and report.t.shape == (N,)
    assert (report.status == 0).all() and 0.0 < report.required_mu.max() < 0.2


def _tick_messages(k: int) -> dict[str, Any]:
    """The controller's inputs of tick k with the measured state equal to the plan's."""
    from geometry_msgs.msg import Twist, TwistStamped

    from closed_chain_sim.runtime.wire.messages import header, joint_state, pose_stamped, vector3
    from closed_chain_sim_msgs.msg import GaitPhase
    from octopod_ros.core import JOINT_NAMES
    from octopod_ros.nodes.common import foot_targets_msg, module_references_msg, quat_xyzw

    plan = _plan()
    model = build_model(default_params())
    ik, rates = walk_joints(model, plan)
    t_ns = int(plan.t_ns[k])
    quat = quat_xyzw(plan.R[k])
    g: dict[str, Any] = {
        topics.MODULE_REFERENCES: module_references_msg(t_ns, plan.x[k], quat, plan.v[k], plan.omega[k], plan.a[k],
                                                        plan.alpha[k], (0.0, 0.0, 0.0), 'line'),
        topics.FOOT_TARGETS: foot_targets_msg(t_ns, plan.feet_p[k], plan.feet_v[k], plan.feet_a[k]),
        topics.GAIT_PHASE: GaitPhase(header=header(t_ns), step_index=0, leg_name=list(topics.LEG_NAMES),
                                     stance=[bool(s) for s in plan.stance[k]], swing_progress=[0.0] * 8),
        topics.JOINT_STATES: joint_state(t_ns, JOINT_NAMES, ik.theta[k].ravel(), rates.theta_dot[k].ravel()),
        topics.FEEDBACK_JOINT_STATES: joint_state(t_ns, JOINT_NAMES, ik.theta[k].ravel(), rates.theta_dot[k].ravel()),
    }
    for j, (pose_topic, twist_topic) in enumerate(zip(topics.MEASURED_POSE_TOPICS, topics.MEASURED_TWIST_TOPICS,
                                                      strict=True)):
        g[pose_topic] = pose_stamped(t_ns, plan.x[k, j].tolist(), quat[j].tolist())
        g[twist_topic] = TwistStamped(header=header(t_ns), twist=Twist(linear=vector3(plan.v[k, j].tolist()),
                                                                       angular=vector3(plan.omega[k, j].tolist())))
    return g


def _controller(ctx: Any) -> Any:
    from rclpy.parameter import Parameter

    from octopod_ros.nodes.controller_node import OctopodControllerNode

    return OctopodControllerNode(context=ctx, parameter_overrides=[Parameter('law', value='balance'),
                                                                    Parameter('gait_style', value='balanced')])


@pytest.mark.parametrize('k', [1200, 2043])
def test_zero_error_through_the_node_gives_the_plans_contact_qp_torques(ros_context: Any, k: int) -> None:
    node = _controller(ros_context)
    sent: list[tuple[Any, Any]] = []
    node.publish = lambda pub, msg: sent.append((pub, msg))
    try:
        for topic, msg in _tick_messages(k).items():
            node._collect(topic, msg)
        commands = [m for p, m in sent if p is node.pub]
        assert len(commands) == 1 and node.diagnostics.errors == 0
        model, plan = build_model(default_params()), _plan()
        kin = walk_kinematics(model, plan)
        blocks = assemble_blocks(model, BodyKinematics(*(np.asarray(f)[k] for f in kin)), plan.stance[k])
        plan_qp = solve_contact_qp(blocks, plan_normals(plan)[k], node.balance.controller.config.contact_model(),
                                   warm=False, first_index=None)
        np.testing.assert_allclose(np.asarray(commands[0].effort), plan_qp.solution.tau.reshape(24), rtol=0,
                                   atol=1e-9)
        report = next(m for p, m in sent if p is node.pub_report)
        assert report.vector.z == 0.0  # status ok
    finally:
        node.destroy_node()


def test_a_controller_failure_is_a_failed_tick_naming_it(ros_context: Any) -> None:
    node = _controller(ros_context)
    reports: list[str] = []
    original = node.diagnostics.error
    node.diagnostics.error = lambda msg, stamp, **kw: (reports.append(msg), original(msg, stamp, **kw))
    sent: list[Any] = []
    node.publish = lambda _pub, msg: sent.append(msg)
    try:
        k = 1200
        g = _tick_messages(k)
        fb = g[topics.FEEDBACK_JOINT_STATES]
        fb.position = [3.0] * 72  # a measured configuration no leg can close
        for topic, msg in g.items():
            node._collect(topic, msg)
        assert node.diagnostics.errors == 1
        assert reports[0].startswith('octopod controller at t = 12.000 s (tick 1200): the controller failed'), reports
        g = _tick_messages(k + 1)
        measured = np.linspace(-0.5, 0.5, 72)
        g[topics.FEEDBACK_JOINT_STATES].position = list(measured)
        for topic, msg in g.items():  # it stays stopped: every later tick fails too
            node._collect(topic, msg)
        assert node.diagnostics.errors == 2 and reports[1] == reports[0]
        # each tick still gets a command, so the plant goes on to its outcome (no stalled graph): the
        # drives released, no torque, targets the measured actuated angles at rest
        assert [type(m).__name__ for m in sent] == ['JointState', 'JointState']
        released = sent[1]
        assert list(released.name) == list(ACTUATED_JOINT_NAMES)
        np.testing.assert_array_equal(released.position, measured.reshape(8, 9)[:, ACTUATED_INDEX].ravel())
        assert not np.any(released.velocity) and not np.any(released.effort)
        np.testing.assert_array_equal(sent[0].position, np.full(24, 3.0))
    finally:
        node.destroy_node()


@pytest.mark.slow
def test_a_run_whose_controller_fails_exits_non_zero_naming_the_tick(tmp_path: Path) -> None:
    """Torque limits no distribution can meet (|tau| <= 0.01 N m: the robot's weight needs ~4 N m)
    make every tick infeasible: an ERROR per tick naming it, the run ends with failed ticks (exit 3)
    and its summary names the first. (A 1000 N push for 0.1 s does not: the controller relaxes the
    motion and the robot stands.)"""
    from helpers.rosutil import next_domain_id, run_runner

    domain = next_domain_id()
    proc = run_runner(['octopod', '--graph', 'plant', '--stop-after', '0.2', '--tau-max', '0.01', '--output-dir',
                       str(tmp_path), '--domain-id', str(domain)], domain, timeout=900.0)
    assert proc.returncode == 3, proc.stdout[-2000:] + proc.stderr[-2000:]
    summary = next(line for line in proc.stdout.splitlines() if 'failed tick' in line)
    assert '21 failed ticks, first at t = 0.000 s: ' in summary, summary
    assert 'octopod controller at t = 0.000 s (tick 0): ' in summary and 'infeasible' in summary, summary

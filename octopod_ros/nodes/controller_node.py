"""Octopod controller: the drives' command from the plan and the measured robot (cores in
:mod:`octopod_ros.core.control` and :mod:`octopod_ros.core.plant.feedback`).

``law = 'balance'`` (the plant graph's default, docs/octopod-balance.md): per tick, one
:meth:`~octopod_ros.core.control.BalanceController.step` from the plan's tick —
``/octopod/module_references``, ``/octopod/foot_targets``, ``/octopod/gait_phase``,
``/octopod/joint_states`` (the plan's IK angles and rates), the ground normals at the footholds
(the ``surface`` parameter) — and the plant's state at the same tick, published before the plant
needs this tick's command: ``/octopod/module{1,2}/measured_pose``, ``/octopod/module{1,2}/measured_twist``,
``/octopod/feedback_joint_states``; all paired by header stamp. It publishes

* ``/octopod/joint_command`` (``sensor_msgs/JointState``: the 24 ``ACTUATED_JOINT_NAMES``; effort
  τ_ff [N m], position q* [rad], velocity q̇* [rad/s]; the plant runs ``drive_targets = 'controller'``);
* ``/octopod/control_dynamics`` (``DynamicsResult``: τ_ff and the F07 of the controller's QP);
* ``/octopod/control_report`` (``Vector3Stamped``: the plan's required μ at the tick
  (:class:`~.plan_friction.PlanFriction`, in blocks of ticks, by default computed ahead in a
  helper process: ``friction_ahead``); the stance feet at the edge of their
  cone in the QP; the status 0 ok, 1 relaxed, 2 infeasible).

With ``touchdown = 'sensed'`` (docs/decisions/terrain-touchdown-rules.md) the node also subscribes
the plant's ``/octopod/contacts``: the command of tick k waits for the reports of t_k−1 and t_k−2
and passes the feet down on either (:class:`ContactReports`) with the plan's swing phases of
tick k, so stance begins at the detected touchdown, as in the library loop
(:func:`~octopod_ros.core.control.loop.run_closed_loop`); ``'plan'`` keeps stance on the plan's clock.

A relaxed tick (the desired motion did not fit the cones) is a WARN on ``/diagnostics``; an
infeasible tick an ERROR (a failed tick). A measured state the controller cannot solve
(:class:`~octopod_ros.core.control.ControlError`, e.g. after a fall) is an ERROR naming the tick;
the controller then stops: every later tick gets the drives released (zero torque, targets = the
measured angles) and reports the same error, so the plant goes on to its outcome (usually fell,
exit 5) and the run never stalls; it exits non-zero either way.

``law = 'joint_targets'`` (the baseline with a feedback): subscribes ``/octopod/joint_states``,
``/octopod/gait_phase``, ``/octopod/foot_targets`` and ``/octopod/module{1,2}/measured_pose`` and
publishes the drives' targets q*, q̇* on ``/octopod/joint_command`` (τ_ff from the dynamics node,
``drive_targets = 'joint_command'``). ``feedback = 'swing_pose'``: a swing leg's targets are its
IK at the *measured* module poses and its planned foot target; ``'none'`` passes the plan's
targets through. A swing leg out of reach from the measured pose keeps the plan's angles for that
tick, and a swing leg that would switch assembly mode makes the whole tick fall back to the
plan's targets; both with a warning, the run goes on.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped
from numpy.typing import NDArray
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import BranchJumpError, ShapeError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import check_names
from closed_chain_sim.runtime.clock.ticks import stamp, stamp_ns
from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.nodes.stamps import StampCollector, report_drop
from closed_chain_sim.runtime.wire.messages import float64_seq, header, joint_state, vector3_stamped
from closed_chain_sim.spec.param import ParamValue, ParamValues
from closed_chain_sim_msgs.msg import BodyReferences, DynamicsResult, FootContacts, FootTargets, GaitPhase
from octopod_ros import specs
from octopod_ros.core import ACTUATED_INDEX, ACTUATED_JOINT_NAMES, JOINT_NAMES, ModuleState, OctopodModel, build_model
from octopod_ros.core.control import STATUSES, BalanceConfig, BalanceController, ControlError, MeasuredState, Reference
from octopod_ros.core.control.landing import TouchdownRules
from octopod_ros.core.control.loop import CONTACT_DEBOUNCE, debounced
from octopod_ros.core.control.reference import swing_phase_at
from octopod_ros.core.planning.plan import Plan
from octopod_ros.core.plant.feedback import swing_pose_targets
from octopod_ros.topics import LEG_NAMES, MEASURED_POSE_TOPICS, MEASURED_TWIST_TOPICS, TOPICS

from .common import WALK_PARAMS, foot_arrays, module_arrays, plan_tick, pose_arrays, robot_params, walk_plan
from .plan_friction import PlanFriction

INPUTS = (TOPICS['joint_states'], TOPICS['gait_phase'], TOPICS['foot_targets'], *MEASURED_POSE_TOPICS)
BALANCE_INPUTS = (TOPICS['module_references'], *INPUTS, *MEASURED_TWIST_TOPICS, TOPICS['feedback_joint_states'])
F07_NAMES = tuple(f'{leg}_F07' for leg in LEG_NAMES)


def plan_friction(values: ParamValues) -> PlanFriction:
    """The :class:`PlanFriction` of the node parameters' walk and robot, shared by the controllers
    of one process that run the same walk (the demo's workers run several graphs one after the
    other): μ* is a function of the plan and the robot alone, computed in the same blocks of ticks
    from tick 0, so each tick is solved once per process and every run gets the same bits
    (docs/decisions/octopod-demo-pool.md); with ``friction_ahead`` the helper process computes
    the next ticks (:mod:`.plan_friction`)."""
    table = _plan_friction(tuple((s.name, values.get(s)) for s in (*WALK_PARAMS, specs.ROBOT_DESCRIPTION)))
    table.ahead = bool(values.get(specs.FRICTION_AHEAD))
    return table


@functools.lru_cache(maxsize=4)
def _plan_friction(key: tuple[tuple[str, ParamValue], ...]) -> PlanFriction:
    values = ParamValues(dict(key))
    return PlanFriction(robot_params(values), walk_plan(values))


class BalanceCore(NamedTuple):
    """What the balance law needs beside the messages: the controller, the plan (its ground normals
    at the footholds and its tick period) and the controller's settings."""

    controller: BalanceController
    plan: Plan
    sensed: bool = False


class ControllerCore(NamedTuple):
    """The robot model, whether the swing legs get body-pose feedback (``joint_targets``), and the
    balance law's core (None for ``joint_targets``)."""

    model: OctopodModel
    feedback: bool
    balance: BalanceCore | None = None


def balance_config(values: ParamValues) -> BalanceConfig:
    """The balance controller's settings of the node parameters (one task gain pair for the CG,
    the orientations and the swing feet; ``tau_max`` 0 = no limit)."""
    kp, kd, tau_max = values[specs.BODY_KP], values[specs.BODY_KD], values[specs.TAU_MAX]
    return BalanceConfig(kp_x=kp, kd_x=kd, kp_r=kp, kd_r=kd, kp_sw=kp, kd_sw=kd, mu=values[specs.CTRL_MU],
                         margin=values[specs.CTRL_MARGIN], tau_max=None if tau_max == 0.0 else tau_max)


class OctopodControllerNode(SimNode[ControllerCore]):
    """One command per complete tick of plan and measurement, stamped like them."""

    DECL = specs.CONTROLLER

    @classmethod
    def build_core(cls, values: ParamValues) -> ControllerCore:
        """The robot model, the feedback switch and, for the balance law, the controller and the plan.

        Raises:
            ParameterError: a bad parameter (named) or a plan the planner refuses.
        """
        model = build_model(robot_params(values))
        feedback = values[specs.FEEDBACK] != 'none'
        if values[specs.CONTROL_LAW] != 'balance':
            return ControllerCore(model, feedback)
        sensed = values[specs.TOUCHDOWN] == 'sensed'
        return ControllerCore(model, feedback, BalanceCore(
            BalanceController(model, balance_config(values), TouchdownRules(sensed=sensed)), walk_plan(values),
            sensed))

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.model, self.feedback, self.balance = self.core
        self.previous: np.ndarray | None = None
        self.failed: str | None = None
        if self.balance is not None:
            self.friction = plan_friction(self.values)
            self.normals = self.friction.normals
        topics = INPUTS if self.balance is None else BALANCE_INPUTS
        self.inputs = StampCollector(topics, on_drop=report_drop(self))
        self.pub = self.create_publisher(JointState, TOPICS['joint_command'], GRAPH_QOS)
        types = {TOPICS['module_references']: BodyReferences, TOPICS['joint_states']: JointState,
                 TOPICS['gait_phase']: GaitPhase, TOPICS['foot_targets']: FootTargets,
                 **dict.fromkeys(MEASURED_POSE_TOPICS, PoseStamped),
                 **dict.fromkeys(MEASURED_TWIST_TOPICS, TwistStamped), TOPICS['feedback_joint_states']: JointState}
        if self.balance is not None:
            self.pub_dyn = self.create_publisher(DynamicsResult, TOPICS['control_dynamics'], GRAPH_QOS)
            self.pub_report = self.create_publisher(Vector3Stamped, TOPICS['control_report'], GRAPH_QOS)
        for topic in topics:
            self.subscribe(types[topic], topic, functools.partial(self._collect, topic))
        self.touchdowns: ContactReports | None = None
        if self.balance is not None and self.balance.sensed:
            self.touchdowns = ContactReports(self.balance.plan.config.dt_ns, self.balance_command)
            self.subscribe(FootContacts, TOPICS['contacts'], self._contacts)

    def destroy_node(self) -> None:
        """Also drop the helper's μ* tasks not started yet (:meth:`PlanFriction.cancel`)."""
        if self.balance is not None:
            self.friction.cancel()
        super().destroy_node()

    def _collect(self, topic: str, msg: Any) -> None:
        done = self.inputs.add(topic, msg)
        if done is None:
            return
        t_ns, g = done
        if self.touchdowns is not None:
            self.touchdowns.tick(t_ns, g)
        elif self.balance is not None:
            self.balance_command(t_ns, g)
        else:
            self.command(t_ns, g[TOPICS['joint_states']], g[TOPICS['gait_phase']], g[TOPICS['foot_targets']],
                         [g[t] for t in MEASURED_POSE_TOPICS])

    def _contacts(self, msg: FootContacts) -> None:
        try:
            check_names('contacts', msg.name, LEG_NAMES)
        except ShapeError as err:
            self.diagnostics.error(f'octopod controller: {err}', msg.header.stamp)
            return
        assert self.touchdowns is not None
        self.touchdowns.report(stamp_ns(msg.header.stamp), np.array(msg.in_contact, dtype=bool))

    # ------------------------------------------------------------------------------ balance
    def balance_command(self, t_ns: int, g: dict[str, Any], contact: NDArray[np.bool_] | None = None) -> None:
        """Publish the balance controller's command of tick ``t_ns`` (module docstring); with
        ``touchdown = 'sensed'`` the feet down (``contact``) and the plan's swing phases go with it."""
        core = self.balance
        assert core is not None
        where = f'octopod controller at t = {t_ns * 1e-9:.3f} s'
        if self.failed is not None:
            self.release_drives(t_ns, g)
            return
        k = plan_tick(core.plan, t_ns)
        try:
            if k is None:
                msg = f'off the plan ({core.plan.n} ticks of {core.plan.config.dt_ns} ns)'
                raise ShapeError(msg)
            ref, measured = balance_inputs(t_ns, g, self.normals[k])
            if core.sensed:  # the touchdown rules: what the library loop passes (core.control.loop)
                ref = ref._replace(swing_phase=swing_phase_at(core.plan.stance, k))
                measured = measured._replace(contact=contact)
            out = core.controller.step(ref, measured)
        except ShapeError as err:
            self.diagnostics.error(f'{where}: {err}', stamp(t_ns))
            return
        except ControlError as err:
            self.failed = f'{where} (tick {k}): the controller failed, it stops (drives released): {err}'
            self.release_drives(t_ns, g)
            return
        self.publish(self.pub, joint_state(t_ns, ACTUATED_JOINT_NAMES, out.q_ref, out.qd_ref, out.tau_ff))
        forces = np.asarray(out.F07, dtype=np.float64)
        self.publish(self.pub_dyn, DynamicsResult(
            header=header(t_ns), joint_name=list(ACTUATED_JOINT_NAMES), effort=float64_seq(out.tau_ff),
            reaction_name=list(F07_NAMES), reaction_force=float64_seq(forces),
            reaction_moment=float64_seq(np.zeros_like(forces)), force_distribution='balance_qp',
            contact_violation=float(np.linalg.norm(out.delta_nu))))
        status = STATUSES.index(out.status)
        self.publish(self.pub_report, vector3_stamped(t_ns, (self.friction.at(k),
                                                             float(np.count_nonzero(out.active)), float(status))))
        if out.status == 'relaxed':
            self.diagnostics.warn(f'{where} (tick {k}): {out.message}', stamp(t_ns))
        elif out.status != 'ok':
            self.diagnostics.error(f'{where} (tick {k}): {out.message}', stamp(t_ns))

    def release_drives(self, t_ns: int, g: dict[str, Any]) -> None:
        """Tick ``t_ns`` after the controller failed: the drives released (no feedforward torque,
        target = the measured angles at zero rate: the inner PD only damps), so the plant goes on, the plant's outcome
        (:mod:`octopod_ros.core.plant.outcome`) says what becomes of the robot, and the tick is an
        ERROR naming the first failure (the run exits non-zero)."""
        self.diagnostics.error(self.failed or 'octopod controller failed', stamp(t_ns))
        q = _joints(g[TOPICS['feedback_joint_states']].position)[:, ACTUATED_INDEX].ravel()
        self.publish(self.pub, joint_state(t_ns, ACTUATED_JOINT_NAMES, q, np.zeros_like(q), np.zeros_like(q)))

    # ------------------------------------------------------------------------------ joint targets
    def command(self, t_ns: int, joints: JointState, gait: GaitPhase, feet: FootTargets,
                measured: list[PoseStamped]) -> None:
        """Publish the drives' targets of tick ``t_ns`` (``law = 'joint_targets'``)."""
        try:
            check_names('joint_states', joints.name, JOINT_NAMES)
            check_names('gait_phase', gait.leg_name, LEG_NAMES)
        except ShapeError as err:
            self.diagnostics.error(f'octopod controller at t = {t_ns * 1e-9:.3f} s: {err}', joints.header.stamp)
            return
        theta = np.asarray(joints.position, dtype=np.float64).reshape(8, 9)
        if self.feedback:
            x, R = pose_arrays(measured)
            try:
                out = swing_pose_targets(self.model, ModuleState(x_c=x, R=R), foot_arrays(feet)[0],
                                         np.array(gait.stance, dtype=bool), theta, previous=self.previous)
            except (BranchJumpError, ShapeError) as err:
                self.get_logger().warn(f't = {t_ns * 1e-9:.3f} s: swing feedback off for this tick, the plan\'s '
                                       f'targets sent: {err}')
            else:
                theta = out.theta
                if out.fallback.any():
                    legs = [LEG_NAMES[i] for i in np.flatnonzero(out.fallback)]
                    self.get_logger().warn(f't = {t_ns * 1e-9:.3f} s: {legs} out of reach from the measured '
                                           f'pose: the plan\'s targets sent for them')
        self.previous = theta
        rates = np.asarray(joints.velocity, dtype=np.float64).reshape(8, 9)
        self.publish(self.pub, joint_state(t_ns, ACTUATED_JOINT_NAMES, theta[:, ACTUATED_INDEX].ravel(),
                                           rates[:, ACTUATED_INDEX].ravel()))


class ContactReports:
    """The plant's contact reports a tick's command waits for (``touchdown = 'sensed'``): tick k ≥ 2
    gets the feet reported down at t_k−1 or t_k−2 (:func:`~octopod_ros.core.control.loop.debounced`,
    what the library loop passes), ticks 0 and 1 none (the plan's stance). The plant publishes the
    report of t_k−1 after its measured state of t_k, on another topic: a tick whose other inputs
    are complete waits here for it, and ticks are released in order."""

    def __init__(self, dt_ns: int, release: Callable[[int, dict[str, Any], NDArray[np.bool_] | None], None]) -> None:
        self.dt_ns, self.release = dt_ns, release
        self.reports: dict[int, NDArray[np.bool_]] = {}
        self.waiting: dict[int, dict[str, Any]] = {}

    def tick(self, t_ns: int, inputs: dict[str, Any]) -> None:
        """The messages of tick ``t_ns`` are complete."""
        self.waiting[t_ns] = inputs
        self._flush()

    def report(self, t_ns: int, in_contact: NDArray[np.bool_]) -> None:
        """The plant's contact report of ``t_ns``."""
        self.reports[t_ns] = in_contact
        self._flush()

    def _flush(self) -> None:
        for t_ns in sorted(self.waiting):
            before = [t_ns - j * self.dt_ns for j in range(1, CONTACT_DEBOUNCE + 1)]
            if t_ns < CONTACT_DEBOUNCE * self.dt_ns:
                contact = None
            elif all(t in self.reports for t in before):
                contact = debounced([self.reports[t] for t in reversed(before)])
            else:
                return
            self.release(t_ns, self.waiting.pop(t_ns), contact)
            for t in [t for t in self.reports if t < t_ns - CONTACT_DEBOUNCE * self.dt_ns]:
                del self.reports[t]


def balance_inputs(t_ns: int, g: dict[str, Any], normals: F64) -> tuple[Reference, MeasuredState]:
    """The balance controller's typed inputs of one tick from its messages (by topic, as
    :data:`BALANCE_INPUTS`) and the plan's ground normals at the footholds (8, 3).

    Raises:
        ShapeError: names or sizes not the robot's (the topic named).
    """
    joints, gait, fb = g[TOPICS['joint_states']], g[TOPICS['gait_phase']], g[TOPICS['feedback_joint_states']]
    check_names('joint_states', joints.name, JOINT_NAMES)
    check_names('gait_phase', gait.leg_name, LEG_NAMES)
    check_names('feedback_joint_states', fb.name, JOINT_NAMES)
    mod = module_arrays(g[TOPICS['module_references']])
    feet_p, feet_v, feet_a = foot_arrays(g[TOPICS['foot_targets']])
    ref = Reference(t_ns=t_ns, x=mod.x, v=mod.v, a=mod.a, R=mod.R, omega=mod.omega, alpha=mod.alpha,
                    feet_p=feet_p, feet_v=feet_v, feet_a=feet_a, stance=np.array(gait.stance, dtype=bool),
                    normals=normals, theta=_joints(joints.position), theta_dot=_joints(joints.velocity))
    x, R = pose_arrays([g[t] for t in MEASURED_POSE_TOPICS])
    twists = [g[t].twist for t in MEASURED_TWIST_TOPICS]
    v = np.array([[tw.linear.x, tw.linear.y, tw.linear.z] for tw in twists])
    omega = np.array([[tw.angular.x, tw.angular.y, tw.angular.z] for tw in twists])
    return ref, MeasuredState(x=x, R=R, v=v, omega=omega, theta=_joints(fb.position), theta_dot=_joints(fb.velocity))


def _joints(values: Any) -> F64:
    """72 joint values (IK order) -> (8, 9)."""
    return np.asarray(values, dtype=np.float64).reshape(8, 9)


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_controller``."""
    return run_node(OctopodControllerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

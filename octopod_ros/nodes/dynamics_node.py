"""Octopod dynamics node: actuator torques and reactions of the reference walk (Silva Rico 2009, ch. III).

Subscribes ``/octopod/module_references``, ``/octopod/joint_kinematics`` (θ, θ̇, θ̈ of
the IK node) and ``/octopod/gait_phase`` (stance), paired by stamp. Per tick: body kinematics
(thesis §3.2) -> Newton–Euler blocks (§3.2–3.3.2) -> force distribution, static or dynamic (parameter
``mode``): the thesis' minimum-norm solution (eq. 3.68, ``force_distribution = 'min_norm'``) or the
contact QP (``'contact_qp'``: no stance foot pulls, friction pyramid of coefficient ``mu``, normal
force ≥ ``f_min``; :mod:`octopod_ros.core.dynamics.contact_qp`), the normals taken from ``surface`` at the
feet. A tick without a contact-feasible distribution is reported on ``/diagnostics`` (ERROR)
and published with the least-violation fallback, so the graph keeps running. Publishes
``/octopod/torque_command`` (``sensor_msgs/JointState``: the 24 :data:`ACTUATED_JOINT_NAMES`,
effort = τ [N·m]) and ``/octopod/dynamics`` (``closed_chain_sim_msgs/DynamicsResult``: the same
torques; reactions ``leg1_F07``..``leg8_F07`` (ground -> foot) and ``F12`` (module 1 -> module 2),
forces in ``world`` axes [N] as flat x, y, z per reaction, moments zero (point feet, spherical
joint); residual ‖A x − b‖;
``force_distribution``; ``contact_violation`` [N], the largest violation of the contact
conditions, for either distribution). The complete ticks queued in the clock window are solved in one
batch call (``max_batch``; the same bits as one tick at a time: docs/decisions/speed-batching-nodes.md).
With the contact QP the ticks are solved one by one, each by the fast path of
:mod:`octopod_ros.core.control.fast_feedforward` where it applies (the QP's equality-constrained
optimum where it keeps every contact row: ~0.7 ms instead of ~2.2 ms a tick, equal to 1e-9), else
by the batch call alone (docs/decisions/live-driven-pace.md).
"""

from __future__ import annotations

import functools
from typing import Any, NamedTuple

import numpy as np
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import ClosedChainError, ParameterError
from closed_chain_sim.core.validate import check_names
from closed_chain_sim.runtime.nodes.batching import Tick, TickBatcher
from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.nodes.stamps import StampCollector, report_drop
from closed_chain_sim.runtime.wire.messages import float64_seq, header, joint_state
from closed_chain_sim.spec.nodes import MAX_BATCH
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import BodyReferences, DynamicsResult, GaitPhase, JointKinematics
from octopod_ros import specs
from octopod_ros.core import (
    ACTUATED_JOINT_NAMES,
    FOOT,
    JOINT_NAMES,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    OctopodModel,
    Surface,
    assemble_blocks,
    body_kinematics_from_joints,
    build_model,
)
from octopod_ros.core.control.fast_feedforward import contact_feedforward
from octopod_ros.core.control.fast_qp import FastQP
from octopod_ros.core.dynamics.contact_qp import ContactModel, solve_force_distribution
from octopod_ros.topics import LEG_NAMES, TOPICS

from .common import module_arrays_many, robot_params

REACTION_NAMES = (*(f'{leg}_F07' for leg in LEG_NAMES), 'F12')
MODULE_REFERENCES, JOINT_KINEMATICS, GAIT_PHASE = (TOPICS[t] for t in ('module_references', 'joint_kinematics',
                                                                      'gait_phase'))


class DynamicsCore(NamedTuple):
    """What the dynamics node solves with: the robot model, the mode, the force distribution, its
    contact conditions and the walking surface (the normals at the feet)."""

    model: OctopodModel
    static: bool
    distribution: str
    contact: ContactModel
    surface: Surface


class OctopodDynamicsNode(SimNode[DynamicsCore]):
    """One torque command per complete tick of inputs, stamped like them."""

    DECL = specs.DYNAMICS

    @classmethod
    def build_core(cls, values: ParamValues) -> DynamicsCore:
        """The robot model, mode, force distribution, contact model and walking surface."""
        text = values[specs.SURFACE]
        try:
            surface = Surface(text)
        except ParameterError as err:
            msg = f'parameter surface = {text!r}: {err}'
            raise ParameterError(msg) from err
        return DynamicsCore(build_model(robot_params(values)), values[specs.MODE] == 'static',
                            values[specs.FORCE_DISTRIBUTION],
                            ContactModel(mu=values[specs.MU], f_min=values[specs.F_MIN]), surface)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.model, self.static, self.distribution, self.contact, self.surface = self.core
        self.optimum = FastQP() if self.distribution == 'contact_qp' else None  # the fast path's kept parts
        types = {MODULE_REFERENCES: BodyReferences, JOINT_KINEMATICS: JointKinematics, GAIT_PHASE: GaitPhase}
        self.inputs = StampCollector(tuple(types), on_drop=report_drop(self))
        self.batcher = TickBatcher(self, self.command_batch, self.values[MAX_BATCH])
        self.pub_cmd = self.create_publisher(JointState, TOPICS['torque_command'], GRAPH_QOS)
        self.pub_dyn = self.create_publisher(DynamicsResult, TOPICS['dynamics'], GRAPH_QOS)
        for topic, msg_type in types.items():
            self.subscribe(msg_type, topic, functools.partial(self._collect, topic))

    def _collect(self, topic: str, msg: Any) -> None:
        done = self.inputs.add(topic, msg)
        if done is not None:
            self.batcher.add(*done)

    def _arrays(self, ticks: list[Tick]) -> tuple[Any, ...]:
        """The ticks' inputs as core arrays with a leading tick axis: module references, θ, θ̇, θ̈
        (N, 8, 9), stance (N, 8)."""
        m = module_arrays_many([g[MODULE_REFERENCES] for _, g in ticks])
        for _, g in ticks:
            check_names('joint_kinematics', g[JOINT_KINEMATICS].name, JOINT_NAMES)
            check_names('gait_phase', g[GAIT_PHASE].leg_name, LEG_NAMES)
        q, qd, qdd = (np.stack([np.asarray(getattr(g[JOINT_KINEMATICS], f), dtype=np.float64).reshape(8, 9)
                                for _, g in ticks]) for f in ('position', 'velocity', 'acceleration'))
        return m, q, qd, qdd, np.stack([np.array(g[GAIT_PHASE].stance, dtype=bool) for _, g in ticks])

    def command_batch(self, ticks: list[Tick]) -> None:
        """The queued ticks. The minimum-norm distribution: in one call of the readable core. The
        contact QP: tick by tick, by the fast path where it solves the tick, else by the readable
        core (module docstring)."""
        if self.optimum is None:
            self._readable(ticks)
            return
        for tick in ticks:
            fast = self._fast(tick)
            if fast is None:
                self._readable([tick])
            else:
                self._publish(*fast)

    def _fast(self, tick: Tick) -> tuple[int, BodyReferences, np.ndarray, Any] | None:
        """The tick by the fast path, or None where it declines (or an input is malformed: the
        readable core names it)."""
        t_ns, g = tick
        assert self.optimum is not None
        try:
            m, q, qd, qdd, stance = self._arrays([tick])
        except (ClosedChainError, ValueError):
            return None
        res = contact_feedforward(self.model, self.optimum, ModuleState(x_c=m.x[0], R=m.R[0]),
                                  ModuleTwist(v_c=m.v[0], omega=m.omega[0]), ModuleAccel(a_c=m.a[0], alpha=m.alpha[0]),
                                  q[0], qd[0], qdd[0], stance[0], self.surface, self.contact, self.static)
        return None if res is None else (t_ns, g[MODULE_REFERENCES], m.R[0, 0], res)

    def _readable(self, ticks: list[Tick]) -> None:
        """The ticks in one call of the readable core: body kinematics -> Newton–Euler blocks ->
        force distribution; if any of them fails, tick by tick instead (the failing one reported
        and skipped, as alone)."""
        try:
            m, q, qd, qdd, stance = self._arrays(ticks)
            ms, ac = ModuleState(x_c=m.x, R=m.R), ModuleAccel(a_c=m.a, alpha=m.alpha)
            kin = body_kinematics_from_joints(self.model, ms, q, ModuleTwist(v_c=m.v, omega=m.omega), qd, ac, qdd)
            blocks = assemble_blocks(self.model, kin, stance, static=self.static)
            normals = self.surface.normal(kin.points[..., FOOT, :])
            # every tick solved cold: a warm start saves no measurable time here
            # (docs/decisions/octopod-dynamics-contact-qp.md) and would make a tick's bits depend on the
            # tick before (docs/decisions/runtime-stamp-keyed-nodes.md)
            res = solve_force_distribution(blocks, self.distribution, normals, self.contact, warm=False,
                                           times=[t * 1e-9 for t, _ in ticks], first_index=None)
        except (ClosedChainError, ValueError) as err:
            if len(ticks) == 1:
                t_ns, g = ticks[0]
                self.diagnostics.error(f'octopod dynamics at t = {t_ns * 1e-9:.3f} s: {err}',
                                       g[MODULE_REFERENCES].header.stamp)
                return
            for tick in ticks:
                self._readable([tick])
            return
        for j, (t_ns, g) in enumerate(ticks):
            self._publish(t_ns, g[MODULE_REFERENCES], m.R[j, 0], res.sample(j))

    def command(self, t_ns: int, modules: BodyReferences, joints: JointKinematics, gait: GaitPhase) -> None:
        """Solve the Newton–Euler system of tick ``t_ns`` and publish torques and reactions."""
        self.command_batch([(t_ns, {MODULE_REFERENCES: modules, JOINT_KINEMATICS: joints, GAIT_PHASE: gait})])

    def _publish(self, t_ns: int, modules: BodyReferences, R_c1: np.ndarray, res: Any) -> None:
        if self.distribution == 'contact_qp' and not res.feasible:
            self.diagnostics.error(f'octopod dynamics: {res.message}', modules.header.stamp)
        sol = res.solution
        tau = sol.tau.ravel()
        forces = np.vstack((sol.F07, R_c1 @ sol.F12))  # F12 from the axes of c1 to world
        self.publish(self.pub_cmd, joint_state(t_ns, ACTUATED_JOINT_NAMES, effort=tau))
        self.publish(self.pub_dyn, DynamicsResult(
            header=header(t_ns), joint_name=list(ACTUATED_JOINT_NAMES), effort=float64_seq(tau),
            reaction_name=list(REACTION_NAMES), reaction_force=float64_seq(forces),
            reaction_moment=float64_seq(np.zeros_like(forces)), residual=float(sol.residual),
            force_distribution=self.distribution,
            contact_violation=float(max(res.normal_violation.max(), res.friction_violation.max()))))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_dynamics``."""
    return run_node(OctopodDynamicsNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

"""Octopod IK node: module references + foot targets -> 72 joint angles, rates, accelerations
(Silva Rico 2009, §2.2–2.4).

Subscribes ``/octopod/module_references`` and ``/octopod/foot_targets`` and pairs the two
messages of a tick by stamp. Publishes ``/octopod/joint_states`` (``sensor_msgs/JointState``:
the 72 :data:`JOINT_NAMES`, leg-major in IK order; rad, unwrapped along the run via ``previous=``
of :func:`leg_ik`; rad/s) and ``/octopod/joint_kinematics`` (the same plus rad/s²), stamped like
the inputs. The complete ticks queued in the clock window are solved in one batch call
(``max_batch``; the same bits as one tick at a time: docs/decisions/speed-batching-nodes.md). An
unreachable foot (or a branch jump / singular rate) is reported naming the leg (log +
``/diagnostics``) and the tick is skipped; the node keeps running.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import BranchJumpError, ShapeError, SingularityError, UnreachableError
from closed_chain_sim.runtime.nodes.batching import Tick, TickBatcher
from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.nodes.stamps import StampCollector, report_drop
from closed_chain_sim.runtime.wire.messages import float64_seq, header, joint_state
from closed_chain_sim.spec.nodes import MAX_BATCH
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import BodyReferences, FootTargets, JointKinematics
from octopod_ros import specs
from octopod_ros.core import (
    JOINT_NAMES,
    LegIK,
    LegRates,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    OctopodModel,
    build_model,
    leg_ik,
    leg_rates_accelerations,
)
from octopod_ros.topics import FOOT_TARGETS, MODULE_REFERENCES, TOPICS

from .common import ModuleArrays, foot_arrays, module_arrays, module_arrays_many, robot_params

IK_ERRORS = (UnreachableError, BranchJumpError, SingularityError, ShapeError)


class OctopodIKNode(SimNode[OctopodModel]):
    """Event-driven: one IK solution per complete tick of inputs, stamped like them."""

    DECL = specs.IK

    @classmethod
    def build_core(cls, values: ParamValues) -> OctopodModel:
        """The robot model (built once from the description)."""
        return build_model(robot_params(values))

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.theta_prev: np.ndarray | None = None
        self.inputs = StampCollector((MODULE_REFERENCES, FOOT_TARGETS), on_drop=report_drop(self))
        self.batcher = TickBatcher(self, self.solve_batch, self.values[MAX_BATCH])
        self.pub_js = self.create_publisher(JointState, TOPICS['joint_states'], GRAPH_QOS)
        self.pub_kin = self.create_publisher(JointKinematics, TOPICS['joint_kinematics'], GRAPH_QOS)
        self.subscribe(BodyReferences, MODULE_REFERENCES, lambda m: self._collect(MODULE_REFERENCES, m))
        self.subscribe(FootTargets, FOOT_TARGETS, lambda m: self._collect(FOOT_TARGETS, m))

    def _collect(self, topic: str, msg: Any) -> None:
        done = self.inputs.add(topic, msg)
        if done is not None:
            self.batcher.add(*done)

    def solve_batch(self, ticks: list[Tick]) -> None:
        """The queued ticks in one call of the core, streamed from the last solved tick; if any of
        them fails, tick by tick instead (the failing one reported and skipped, as alone)."""
        if self.theta_prev is None:  # the first tick has no predecessor to stream from
            self.solve(ticks[0][0], ticks[0][1][MODULE_REFERENCES], ticks[0][1][FOOT_TARGETS])
            ticks = ticks[1:]
        if not ticks:
            return
        try:
            feet = (np.stack(f) for f in zip(*(foot_arrays(g[FOOT_TARGETS]) for _, g in ticks), strict=True))
            ik, rates = self._joints(module_arrays_many([g[MODULE_REFERENCES] for _, g in ticks]), *feet)
        except IK_ERRORS:
            for t_ns, g in ticks:
                self.solve(t_ns, g[MODULE_REFERENCES], g[FOOT_TARGETS])
            return
        self.theta_prev = ik.theta[-1]
        for j, (t_ns, _) in enumerate(ticks):
            self._publish(t_ns, ik.theta[j], rates.theta_dot[j], rates.theta_ddot[j])

    def solve(self, t_ns: int, modules: BodyReferences, feet: FootTargets) -> None:
        """IK + rates + accelerations of one tick; publish, or report the failing leg (or input)."""
        try:
            ik, rates = self._joints(module_arrays(modules), *foot_arrays(feet))
        except IK_ERRORS as err:
            self.diagnostics.error(f'octopod IK at t = {t_ns * 1e-9:.3f} s: {err}', modules.header.stamp)
            return
        self.theta_prev = ik.theta
        self._publish(t_ns, ik.theta, rates.theta_dot, rates.theta_ddot)

    def _joints(self, m: ModuleArrays, p: np.ndarray, v: np.ndarray, a: np.ndarray) -> tuple[LegIK, LegRates]:
        """IK, rates and accelerations of one tick or a batch, streamed from the last solved tick."""
        ik = leg_ik(self.core, ModuleState(x_c=m.x, R=m.R), p, previous=self.theta_prev)
        return ik, leg_rates_accelerations(self.core, ik, ModuleTwist(v_c=m.v, omega=m.omega), v,
                                           ModuleAccel(a_c=m.a, alpha=m.alpha), a)

    def _publish(self, t_ns: int, theta: np.ndarray, omega: np.ndarray, alpha: np.ndarray) -> None:
        theta, omega, alpha = theta.ravel(), omega.ravel(), alpha.ravel()
        self.publish(self.pub_js, joint_state(t_ns, JOINT_NAMES, theta, omega))
        self.publish(self.pub_kin, JointKinematics(header=header(t_ns, ''), name=list(JOINT_NAMES),
                                                   position=float64_seq(theta), velocity=float64_seq(omega),
                                                   acceleration=float64_seq(alpha)))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_ik``."""
    return run_node(OctopodIKNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

"""Diamond dynamics node: feedforward actuator torques of the reference (García Gálvez 2008, (T4.149)), plus a
feedback correction from the measured state when a controller is on (docs/decisions/diamond-controllers.md,
docs/decisions/diamond-ideal-actuators.md [A]).

Subscribes ``/diamond/reference_point`` and, with a controller, ``/diamond/measured_point``
(paired by stamp: the command of tick k uses the state measured at tick k).  Publishes
``/diamond/torque_command`` (``sensor_msgs/JointState``: theta2, theta4; effort = τ2, τ4 [N·m])
and ``/diamond/dynamics`` (``closed_chain_sim_msgs/DynamicsResult``: D, K q̇, G, feedforward τ).
"""

from __future__ import annotations

import functools
from typing import Any, NamedTuple

import numpy as np
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import ClosedChainError
from closed_chain_sim.runtime.clock.ticks import stamp
from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.nodes.stamps import StampCollector, report_drop
from closed_chain_sim.runtime.wire.messages import float64_seq, header, joint_state
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import DynamicsResult, ReferencePoint
from diamond_ros import specs
from diamond_ros.core import ACTUATED_JOINT_NAMES, ComputedTorque, DiamondParams, JointPD, dynamics_terms
from diamond_ros.core import ReferencePoint as CoreRef
from diamond_ros.topics import TOPICS

from .common import PlanePoint, plane_point, robot_params

#: the feedback law of each controller (specs.CONTROLLERS); none: the feedforward alone
FEEDBACK_LAWS: dict[str, type[JointPD] | type[ComputedTorque]] = {'pd': JointPD, 'computed_torque': ComputedTorque}


class DynamicsCore(NamedTuple):
    """The robot description and the feedback law (None: open loop)."""

    p: DiamondParams
    controller: JointPD | ComputedTorque | None


class DiamondDynamicsNode(SimNode[DynamicsCore]):
    """One torque command per reference point (and measured state, with a controller)."""

    DECL = specs.DYNAMICS

    @classmethod
    def build_core(cls, values: ParamValues) -> DynamicsCore:
        """The robot description and the controller."""
        p = robot_params(values)
        law = FEEDBACK_LAWS.get(values[specs.CONTROLLER])
        return DynamicsCore(p, None if law is None else law(values[specs.KP], values[specs.KD], p))

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.p, self.controller = self.core
        inputs = [TOPICS['reference_point']] + ([TOPICS['measured_point']] if self.controller is not None else [])
        self.inputs = StampCollector(tuple(inputs), on_drop=report_drop(self))
        self.pub_cmd = self.create_publisher(JointState, TOPICS['torque_command'], GRAPH_QOS)
        self.pub_dyn = self.create_publisher(DynamicsResult, TOPICS['dynamics'], GRAPH_QOS)
        for topic in inputs:  # serialized: the points are read in place (plane_point)
            self.create_subscription(ReferencePoint, topic, functools.partial(self._collect, topic), self.input_qos,
                                     raw=True)

    def _collect(self, topic: str, data: bytes) -> None:
        point = plane_point(data)
        done = self.inputs.add(topic, point, point.t_ns)
        if done is not None:
            t_ns, group = done
            self.command(t_ns, group[TOPICS['reference_point']], group.get(TOPICS['measured_point']))

    def command(self, t_ns: int, ref: PlanePoint, measured: PlanePoint | None) -> None:
        """Publish τ = τ_ff(reference) [+ τ_fb(measured, reference)] for tick ``t_ns``."""
        q, qd, qdd = ref.q, ref.qd, ref.qdd
        try:
            terms = dynamics_terms(self.p, q, qd, qdd)
            tau = terms.tau
            if measured is not None and self.controller is not None:
                sample = CoreRef(np.asarray(t_ns * 1e-9), q, qd, qdd, *(np.asarray(v) for v in ref[4:]))
                tau = tau + self.controller(t_ns * 1e-9, measured.q, measured.qd, sample)
        except ClosedChainError as err:
            self.diagnostics.error(f'diamond dynamics at t = {t_ns * 1e-9:.3f} s, q = ({q[0]:.4f}, '
                                   f'{q[1]:.4f}) m: {err}', stamp(t_ns))
            return
        self.publish(self.pub_cmd, joint_state(t_ns, ACTUATED_JOINT_NAMES, effort=tau))
        self.publish(self.pub_dyn, DynamicsResult(
            header=header(t_ns), joint_name=list(ACTUATED_JOINT_NAMES), effort=float64_seq(terms.tau),
            mass_matrix=float64_seq(terms.D), velocity_term=float64_seq(terms.Kqd),
            gravity=float64_seq(terms.G), residual=0.0))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim diamond_dynamics``."""
    return run_node(DiamondDynamicsNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

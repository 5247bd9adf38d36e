"""Diamond IK node: reference point -> joint angles, rates, accelerations (García Gálvez 2008, §3.3).

Publishes ``/diamond/joint_states`` (``sensor_msgs/JointState``: θ2, θ3, θ4, θ5 in rad, unwrapped
along the run, and rad/s) and ``/diamond/joint_kinematics`` (with the accelerations, rad/s²).
An unreachable or singular reference is reported (log + ``/diagnostics``) and skipped.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import SingularityError, UnreachableError
from closed_chain_sim.runtime.clock.ticks import stamp
from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.wire.messages import float64_seq, header, joint_state
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import JointKinematics, ReferencePoint
from diamond_ros import specs
from diamond_ros.core import (
    JOINT_NAMES,
    DiamondParams,
    check_configuration,
    ik_acceleration,
    ik_position,
    ik_velocity,
    wrap_angle,
)
from diamond_ros.topics import TOPICS

from .common import plane_point, robot_params


class DiamondIKNode(SimNode[DiamondParams]):
    """Event-driven: one IK solution per reference point, stamped like its input."""

    DECL = specs.IK

    @classmethod
    def build_core(cls, values: ParamValues) -> DiamondParams:
        """The robot description."""
        return robot_params(values)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.theta_prev: np.ndarray | None = None
        self.pub_js = self.create_publisher(JointState, TOPICS['joint_states'], GRAPH_QOS)
        self.pub_kin = self.create_publisher(JointKinematics, TOPICS['joint_kinematics'], GRAPH_QOS)
        # serialized: the three vectors are read in place (plane_point)
        self.sub = self.create_subscription(ReferencePoint, TOPICS['reference_point'], self.on_reference,
                                            self.input_qos, raw=True)

    def on_reference(self, data: bytes) -> None:
        """Solve the IK of one reference point (CDR bytes) and publish it."""
        t_ns, q, qd, qdd = plane_point(data)[:4]
        try:
            ik = ik_position(self.core, q)
            check_configuration(self.core, ik, where=f'reference at t = {t_ns * 1e-9:.3f} s')
        except (UnreachableError, SingularityError) as err:
            self.diagnostics.error(f'diamond IK, reference q = ({q[0]:.4f}, {q[1]:.4f}) m at '
                                   f't = {t_ns * 1e-9:.3f} s: {err}', stamp(t_ns))
            return
        omega = ik_velocity(self.core, ik, qd)
        alpha = ik_acceleration(self.core, ik, omega, qdd)
        theta = ik.theta
        if self.theta_prev is not None:  # continue the unwrapped branch of the previous sample
            theta = self.theta_prev + wrap_angle(theta - self.theta_prev)
        self.theta_prev = theta
        self.publish(self.pub_js, joint_state(t_ns, JOINT_NAMES, theta, omega))
        self.publish(self.pub_kin, JointKinematics(header=header(t_ns, ''), name=list(JOINT_NAMES),
                                                   position=float64_seq(theta), velocity=float64_seq(omega),
                                                   acceleration=float64_seq(alpha)))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim diamond_ik``."""
    return run_node(DiamondIKNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

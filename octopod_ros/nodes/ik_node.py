"""Octopod IK node: module references + foot targets -> 72 joint angles, rates, accelerations
(spec octopod §2, §3).

Subscribes ``/octopod/module{1,2}/reference_point`` and ``/octopod/leg<i>/foot_target`` and pairs
the ten messages of a tick by stamp. Publishes ``/octopod/joint_states`` (``sensor_msgs/JointState``:
the 72 :data:`JOINT_NAMES`, leg-major in IK order; rad, unwrapped along the run via ``previous=``
of :func:`leg_ik`; rad/s) and ``/octopod/joint_kinematics`` (the same plus rad/s²), stamped like
the inputs. An unreachable foot (or a branch jump / singular rate) is reported naming the leg
(log + ``/diagnostics``) and the tick is skipped; the node keeps running.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from sensor_msgs.msg import JointState

from closed_chain_sim.core.errors import BranchJumpError, ShapeError, SingularityError, UnreachableError
from closed_chain_sim.runtime.messages import header, joint_state
from closed_chain_sim.runtime.node_main import run_node
from closed_chain_sim.runtime.qos import GRAPH_QOS
from closed_chain_sim.runtime.sim_node import SimNode
from closed_chain_sim.runtime.stamps import StampCollector, report_drop
from closed_chain_sim_msgs.msg import JointKinematics, ReferencePoint
from octopod_ros.core import (
    JOINT_NAMES,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    build_model,
    leg_ik,
    leg_rates_accelerations,
)
from octopod_ros.topics import FOOT_TARGET_TOPICS, MODULE_POINT_TOPICS, TOPICS

from .common import ROBOT_PARAMS, foot_arrays, module_arrays, robot_params

IK_ERRORS = (UnreachableError, BranchJumpError, SingularityError, ShapeError)


class OctopodIKNode(SimNode):
    """Event-driven: one IK solution per complete tick of inputs, stamped like them."""

    NODE_NAME = 'octopod_ik'
    PARAMS = ROBOT_PARAMS

    @classmethod
    def build_core(cls, values: dict[str, Any]) -> Any:
        """The robot model (built once from the description)."""
        return build_model(robot_params(values))

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.theta_prev: np.ndarray | None = None
        self.inputs = StampCollector((*MODULE_POINT_TOPICS, *FOOT_TARGET_TOPICS), on_drop=report_drop(self))
        self.pub_js = self.create_publisher(JointState, TOPICS['joint_states'], GRAPH_QOS)
        self.pub_kin = self.create_publisher(JointKinematics, TOPICS['joint_kinematics'], GRAPH_QOS)
        for topic in self.inputs.topics:
            self.subscribe(ReferencePoint, topic, lambda m, t=topic: self._collect(t, m))

    def _collect(self, topic: str, msg: ReferencePoint) -> None:
        done = self.inputs.add(topic, msg)
        if done is not None:
            t_ns, group = done
            self.solve(t_ns, [group[t] for t in MODULE_POINT_TOPICS], [group[t] for t in FOOT_TARGET_TOPICS])

    def solve(self, t_ns: int, modules: list[ReferencePoint], feet: list[ReferencePoint]) -> None:
        """IK + rates + accelerations of one tick; publish, or report the failing leg."""
        m = module_arrays(modules)
        p, v, a = foot_arrays(feet)
        try:
            ik = leg_ik(self.core, ModuleState(x_c=m.x, R=m.R), p, previous=self.theta_prev)
            rates = leg_rates_accelerations(self.core, ik, ModuleTwist(v_c=m.v, omega=m.omega), v,
                                            ModuleAccel(a_c=m.a, alpha=m.alpha), a)
        except IK_ERRORS as err:
            self.diagnostics.error(f'octopod IK at t = {t_ns * 1e-9:.3f} s: {err}', modules[0].header.stamp)
            return
        self.theta_prev = ik.theta
        theta, omega, alpha = ik.theta.ravel(), rates.theta_dot.ravel(), rates.theta_ddot.ravel()
        self.publish(self.pub_js, joint_state(t_ns, JOINT_NAMES, theta, omega))
        self.publish(self.pub_kin, JointKinematics(header=header(t_ns, ''), name=list(JOINT_NAMES),
                                                   position=theta.tolist(), velocity=omega.tolist(),
                                                   acceleration=alpha.tolist()))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_ik``."""
    return run_node(OctopodIKNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

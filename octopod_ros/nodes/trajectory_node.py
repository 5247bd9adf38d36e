"""Octopod trajectory generator: the two module CG references at every tick (Silva Rico 2009, ch. IV).

Plans the whole walk once at start-up (:func:`octopod_ros.core.plan_walk`) and samples it per
``/clock`` tick. Publishes ``/octopod/module{1,2}/pose`` (``geometry_msgs/PoseStamped``: CG and
orientation R_cj^0 as a quaternion, for viewers) and ``/octopod/module_references``
(``closed_chain_sim_msgs/BodyReferences``: both modules' CG position, orientation, linear and
angular velocity and acceleration in ``world`` as flat arrays; s, s_dot, s_ddot = module-1 arc
length [m] and its derivatives). One message for both modules: the IK and the dynamics need both
at once (docs/decisions/speed-lean-messages.md).
"""

from __future__ import annotations

from typing import Any

from geometry_msgs.msg import PoseStamped

from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.wire.messages import pose_stamped
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import BodyReferences
from octopod_ros import specs
from octopod_ros.core import Plan
from octopod_ros.topics import MODULE_NAMES, TOPICS

from .common import module_references_msg, plan_tick_or_report, quat_xyzw, run_name_of, walk_plan


class OctopodTrajectoryNode(SimNode[Plan]):
    """One module-reference sample per tick of ``/clock``."""

    DECL = specs.TRAJECTORY

    @classmethod
    def build_core(cls, values: ParamValues) -> Plan:
        """The validated whole-walk plan."""
        return walk_plan(values)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.name = run_name_of(self.values)
        self.quat = quat_xyzw(self.core.R)  # (N, 2, 4) once, as the plan: the same values as per tick
        self.pub_poses = [self.create_publisher(PoseStamped, TOPICS[f'{m}_pose'], GRAPH_QOS) for m in MODULE_NAMES]
        self.pub_refs = self.create_publisher(BodyReferences, TOPICS['module_references'], GRAPH_QOS)

    def on_tick(self, t_ns: int) -> None:
        """Sample the plan at the tick and publish both modules."""
        k = plan_tick_or_report(self, self.core, t_ns, 'octopod trajectory')
        if k is None:
            return
        p = self.core
        for j, pub in enumerate(self.pub_poses):
            self.publish(pub, pose_stamped(t_ns, p.x[k, j], self.quat[k, j]))
        self.publish(self.pub_refs, module_references_msg(t_ns, p.x[k], self.quat[k], p.v[k], p.omega[k], p.a[k],
                                                          p.alpha[k], (p.s[k], p.s_d[k], p.s_dd[k]), self.name))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_trajectory``."""
    return run_node(OctopodTrajectoryNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

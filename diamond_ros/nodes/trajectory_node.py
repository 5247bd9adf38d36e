"""Diamond trajectory generator: the quintic semi-ellipse reference at every tick (García Gálvez 2008, §5.2.1),
or, in cycle mode (``mode: cycle``), the planned pick-and-place cycles (docs/diamond-pick-and-place.md):
dwell at A, go, dwell at B, back, ``cycles`` times; the path is checked against the working
rectangle when the node is built (refused with the first offending point named).

Publishes ``/diamond/reference`` (``geometry_msgs/PoseStamped``, the desired tool point) and
``/diamond/reference_point`` (``closed_chain_sim_msgs/ReferencePoint``: pose, velocity,
acceleration and the quintic parameter).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped

from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.wire.messages import pose_stamped
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import ReferencePoint
from diamond_ros import specs
from diamond_ros.core import ReferencePoint as CoreRef
from diamond_ros.core import SemiEllipse
from diamond_ros.core.pick_place import CyclePlan
from diamond_ros.topics import TOPICS

from .common import point_msg, reference_cycles, reference_trajectory, robot_params, to_world


class DiamondTrajectoryNode(SimNode[SemiEllipse | CyclePlan]):
    """One reference sample per tick of ``/clock``."""

    DECL = specs.TRAJECTORY

    @classmethod
    def build_core(cls, values: ParamValues) -> SemiEllipse | CyclePlan:
        """The validated semi-ellipse plan, or the planned cycles in cycle mode."""
        p = robot_params(values)
        return reference_cycles(values, p) or reference_trajectory(values, p)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        core = self.core
        self.name = (f'cycle_{core.config.shape}' if isinstance(core, CyclePlan)
                     else f'{self.values[specs.TRAJECTORY_SET]}_{core.direction}')
        self.pub_pose = self.create_publisher(PoseStamped, TOPICS['reference'], GRAPH_QOS)
        self.pub_point = self.create_publisher(ReferencePoint, TOPICS['reference_point'], GRAPH_QOS)

    def on_tick(self, t_ns: int) -> None:
        """Sample the plan at the tick and publish it."""
        core = self.core
        if isinstance(core, CyclePlan):
            point = core.reference(np.array([t_ns]))
            ref = CoreRef(point.t[0], point.q[0], point.qd[0], point.qdd[0], point.s[0], point.sd[0], point.sdd[0])
        else:
            ref = core.sample(t_ns * 1e-9)
        msg = point_msg(t_ns, ref.q, ref.qd, ref.qdd, self.name, (float(ref.s), float(ref.sd), float(ref.sdd)))
        self.publish(self.pub_pose, pose_stamped(t_ns, to_world(ref.q)))
        self.publish(self.pub_point, msg)


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim diamond_trajectory``."""
    return run_node(DiamondTrajectoryNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

"""Diamond trajectory generator: the quintic semi-ellipse reference at every tick (García Gálvez 2008, §5.2.1).

Publishes ``/diamond/reference`` (``geometry_msgs/PoseStamped``, the desired tool point) and
``/diamond/reference_point`` (``closed_chain_sim_msgs/ReferencePoint``: pose, velocity,
acceleration and the quintic parameter).
"""

from __future__ import annotations

from typing import Any

from geometry_msgs.msg import PoseStamped

from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.wire.messages import pose_stamped
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import ReferencePoint
from diamond_ros import specs
from diamond_ros.core import SemiEllipse
from diamond_ros.topics import TOPICS

from .common import point_msg, reference_trajectory, robot_params, to_world


class DiamondTrajectoryNode(SimNode[SemiEllipse]):
    """One reference sample per tick of ``/clock``."""

    DECL = specs.TRAJECTORY

    @classmethod
    def build_core(cls, values: ParamValues) -> SemiEllipse:
        """The validated semi-ellipse plan."""
        return reference_trajectory(values, robot_params(values))

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.name = f'{self.values[specs.TRAJECTORY_SET]}_{self.core.direction}'
        self.pub_pose = self.create_publisher(PoseStamped, TOPICS['reference'], GRAPH_QOS)
        self.pub_point = self.create_publisher(ReferencePoint, TOPICS['reference_point'], GRAPH_QOS)

    def on_tick(self, t_ns: int) -> None:
        """Sample the plan at the tick and publish it."""
        ref = self.core.sample(t_ns * 1e-9)
        msg = point_msg(t_ns, ref.q, ref.qd, ref.qdd, self.name, (float(ref.s), float(ref.sd), float(ref.sdd)))
        self.publish(self.pub_pose, pose_stamped(t_ns, to_world(ref.q)))
        self.publish(self.pub_point, msg)


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim diamond_trajectory``."""
    return run_node(DiamondTrajectoryNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

"""Octopod gait scheduler: contact state and foot-tip targets at every tick (docs/decisions/octopod-planning-*.md).

Plans the same walk as the trajectory node (same plan parameters, plus the gait's stride, h_sw,
beta) once at start-up and samples it per ``/clock`` tick. Publishes ``/octopod/gait_phase``
(``closed_chain_sim_msgs/GaitPhase``: step index, leg1..leg8, stance, swing progress σ) and
``/octopod/foot_targets`` (``closed_chain_sim_msgs/FootTargets``: the eight foot-tip positions,
linear velocities and accelerations in ``world``, flat x, y, z per leg). One message for the eight
feet, not one topic per leg: the IK needs all eight at once, and eight messages cost eight times the
building, sending and decoding (docs/decisions/speed-lean-messages.md).
"""

from __future__ import annotations

from typing import Any

from closed_chain_sim.runtime.nodes.node_main import run_node
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.sim_node import SimNode
from closed_chain_sim.runtime.wire.messages import float64_seq, header
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import FootTargets, GaitPhase
from octopod_ros import specs
from octopod_ros.core import Plan
from octopod_ros.topics import LEG_NAMES, TOPICS

from .common import foot_targets_msg, plan_tick_or_report, walk_plan


class OctopodGaitNode(SimNode[Plan]):
    """One gait phase and one foot-targets message per tick of ``/clock``."""

    DECL = specs.GAIT

    @classmethod
    def build_core(cls, values: ParamValues) -> Plan:
        """The validated whole-walk plan with this gait."""
        return walk_plan(values)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.pub_phase = self.create_publisher(GaitPhase, TOPICS['gait_phase'], GRAPH_QOS)
        self.pub_feet = self.create_publisher(FootTargets, TOPICS['foot_targets'], GRAPH_QOS)

    def on_tick(self, t_ns: int) -> None:
        """Sample the gait at the tick and publish it."""
        k = plan_tick_or_report(self, self.core, t_ns, 'octopod gait')
        if k is None:
            return
        p = self.core
        self.publish(self.pub_phase, GaitPhase(
            header=header(t_ns), step_index=int(p.step[k]), leg_name=list(LEG_NAMES),
            stance=p.stance[k].tolist(), swing_progress=float64_seq(p.progress[k])))
        self.publish(self.pub_feet, foot_targets_msg(t_ns, p.feet_p[k], p.feet_v[k], p.feet_a[k]))


def main(args: list[str] | None = None) -> int:
    """``ros2 run closed_chain_sim octopod_gait``."""
    return run_node(OctopodGaitNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

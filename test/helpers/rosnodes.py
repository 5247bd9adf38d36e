"""Small ROS nodes and constructors shared by the clock tests (imported as ``rosnodes``)."""

from __future__ import annotations

from typing import Any

from geometry_msgs.msg import PointStamped
from rclpy.parameter import Parameter

from closed_chain_sim.runtime.clock.clock_node import SimClockNode
from closed_chain_sim.runtime.clock.ticks import stamp
from closed_chain_sim.runtime.nodes.diagnostics import DiagnosticsReporter
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.ticked_node import TickedNode
from closed_chain_sim.runtime.wire.messages import header


class Echo(TickedNode):
    """Answers every tick on /echo, except the ticks in ``fail`` (reported on /diagnostics)."""

    def __init__(self, fail: set[int] | frozenset[int] = frozenset(), **kwargs: Any) -> None:
        super().__init__('echo', **kwargs)
        self.fail, self.ticks = fail, []
        self.pub = self.create_publisher(PointStamped, '/echo', GRAPH_QOS)
        self.diagnostics = DiagnosticsReporter(self)

    def on_tick(self, t_ns: int) -> None:
        self.ticks.append(t_ns)
        if t_ns in self.fail:
            self.diagnostics.error(f'cannot do tick {t_ns}', stamp(t_ns))
        else:
            self.publish(self.pub, PointStamped(header=header(t_ns)))


def sim_clock(ctx: Any, **params: Any) -> SimClockNode:
    """A :class:`SimClockNode` in ``ctx`` with these parameters."""
    return SimClockNode(context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])

"""Description of a node graph the runner can start: nodes, parameters, clock, recording."""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

from closed_chain_sim.spec.nodes import NodeDecl
from closed_chain_sim.spec.param import ParamValue

__all__ = ['GraphSpec', 'NodeSpec', 'RosValue', 'ros_value']

#: a parameter value as rclpy takes it
RosValue = float | int | str | bool | list[float] | list[str]


def ros_value(value: ParamValue) -> RosValue:
    """A parameter value as rclpy takes it (tuples as lists)."""
    if isinstance(value, tuple):
        return list(value)  # type: ignore[return-value]  # a tuple of one kind: floats or strs
    return value


@dataclass(frozen=True)
class NodeSpec:
    """One node of a graph: its declaration and its parameter values for this run.

    Attributes:
        decl: the node's declaration (name, ``'package.module:Class'``, parameters).
        parameters: ROS parameters (floats as floats: ``100.0``, not ``100``; lists as lists).
    """

    decl: NodeDecl
    parameters: dict[str, RosValue] = field(default_factory=dict)

    @property
    def factory(self) -> str:
        """``'package.module:Class'``; the module also has ``main()`` for a process of its own."""
        return self.decl.factory

    @property
    def module(self) -> str:
        """Module path, e.g. ``'diamond_ros.nodes.ik_node'``."""
        return self.decl.module

    @property
    def name(self) -> str:
        """The ROS node name."""
        return self.decl.name

    def node_class(self) -> type:
        """Import and return the node class (this imports rclpy)."""
        module, cls = self.factory.split(':')
        node_class: type = getattr(importlib.import_module(module), cls)
        return node_class


@dataclass(frozen=True)
class GraphSpec:
    """A whole run: the robot's nodes, the sim clock and the recorder.

    Attributes:
        run_name: e.g. ``'T2_right_to_left'``; the bag goes to ``<output_dir>/<run_name>``.
        lockstep_topics: topics whose stamped messages gate each tick (the ends of the chain).
        record_topics: topics the recorder must have subscribed before the clock starts.
        latched_topics: transient-local topics published once at start (``/robot_description``):
            the clock starts after the recorder has them, so their bag time is 0 in every run.
    """

    run_name: str
    nodes: tuple[NodeSpec, ...]
    rate_hz: float
    duration: float
    lockstep_topics: tuple[str, ...]
    record_topics: tuple[str, ...]
    latched_topics: tuple[str, ...] = ()

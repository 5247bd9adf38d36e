"""Description of a node graph the runner can start: nodes, parameters, clock, recording."""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class NodeSpec:
    """One node of a graph.

    Attributes:
        factory: ``'package.module:Class'``; the module also has ``main()`` for a process of its own.
        parameters: ROS parameters (floats as floats: ``100.0``, not ``100``).
    """

    factory: str
    parameters: dict[str, Any] = field(default_factory=dict)

    @property
    def module(self) -> str:
        """Module path, e.g. ``'diamond_ros.nodes.ik_node'``."""
        return self.factory.split(':')[0]

    def node_class(self) -> type:
        """Import and return the node class."""
        module, cls = self.factory.split(':')
        return getattr(importlib.import_module(module), cls)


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

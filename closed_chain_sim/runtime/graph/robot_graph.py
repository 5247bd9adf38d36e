"""Assemble a robot's :class:`~closed_chain_sim.runtime.graph.graph.GraphSpec` from a chain of nodes.

A robot graph is a tuple of :class:`GraphNode` entries (a node declaration + the topics it
publishes) and the values of a run spec. Every node receives the run's values of the parameters
it declares (:class:`~closed_chain_sim.spec.nodes.NodeDecl`), so one name has one meaning in a
robot's graph and adding a node is one entry in the chain: its parameters reach it, its topics
are recorded. An entry may also fix some of its node's parameters for that chain (``fixed``,
e.g. which joint states a visuals node draws) and name the topics it publishes once at start,
transient-local (``latched``, e.g. ``/robot_description``): the runner starts the clock once the
recorder has those, so they are recorded at sim time 0 in every run. No node module is imported.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.spec.nodes import NodeDecl
from closed_chain_sim.spec.param import ParamValue
from closed_chain_sim.spec.run import RunSpec, items

from .graph import GraphSpec, NodeSpec, ros_value

__all__ = ['CLOCK_TOPIC', 'GraphNode', 'assemble', 'latched_topics', 'node_values', 'record_topics', 'tick_topics']

CLOCK_TOPIC = '/clock'


@dataclass(frozen=True)
class GraphNode:
    """One node of a robot graph.

    Attributes:
        decl: the node's declaration (name, class, parameters).
        publishes: the topics it publishes, recorded in this order after ``/clock``.
        latched: the topics it publishes once at start, transient-local (recorded after
            ``publishes``, at sim time 0).
        fixed: parameter values of this node in this chain (over the run values).
    """

    decl: NodeDecl
    publishes: tuple[str, ...]
    latched: tuple[str, ...] = ()
    fixed: Mapping[str, ParamValue] = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        unknown = sorted(set(self.fixed) - self.decl.param_names())
        if unknown:
            valid = sorted(self.decl.param_names())
            msg = f'{self.decl.name}: fixed parameter(s) {unknown} not declared; valid: {valid}'
            raise ParameterError(msg)

    def spec(self, values: Mapping[str, ParamValue]) -> NodeSpec:
        """The node with the run values it declares, then its :attr:`fixed` values."""
        names = self.decl.param_names()
        chosen = {**{k: v for k, v in values.items() if k in names}, **self.fixed}
        return NodeSpec(self.decl, {k: ros_value(v) for k, v in chosen.items()})


def node_values(run: RunSpec) -> dict[str, ParamValue]:
    """The run's values of its fields that are node parameters (those not derived: not None)."""
    return {f.name: v for f, v in items(run) if f.info.node and v is not None}


def assemble(run_name: str, chain: Sequence[GraphNode], values: Mapping[str, ParamValue], *, rate_hz: float,
             duration: float, lockstep_topics: tuple[str, ...]) -> GraphSpec:
    """The graph of ``chain`` for one run: each node with the values it declares (the run spec
    has checked that the values no node of this chain declares are at their defaults)."""
    return GraphSpec(run_name=run_name, nodes=tuple(node.spec(values) for node in chain), rate_hz=float(rate_hz),
                     duration=float(duration), lockstep_topics=lockstep_topics, record_topics=record_topics(chain),
                     latched_topics=latched_topics(chain))


def record_topics(chain: Sequence[GraphNode]) -> tuple[str, ...]:
    """``/clock`` and every topic the chain publishes, per tick or latched (what its graphs record)."""
    out = [CLOCK_TOPIC]
    for node in chain:
        out += [t for t in (*node.publishes, *node.latched) if t not in out]
    return tuple(out)


def latched_topics(chain: Sequence[GraphNode]) -> tuple[str, ...]:
    """The topics the chain publishes once at start (:attr:`GraphNode.latched`)."""
    return tuple(dict.fromkeys(t for node in chain for t in node.latched))


def tick_topics(chain: Sequence[GraphNode]) -> tuple[str, ...]:
    """The recorded topics with one message per tick: :func:`record_topics` without the latched."""
    latched = set(latched_topics(chain))
    return tuple(t for t in record_topics(chain) if t not in latched)

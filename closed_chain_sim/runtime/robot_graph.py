"""Assemble a robot's :class:`~closed_chain_sim.runtime.graph.GraphSpec` from a chain of nodes.

A robot graph is a tuple of :class:`GraphNode` entries (node class + the topics it publishes) and
one dict of run values. Every node receives the run values it declares (its
:class:`~closed_chain_sim.runtime.params.ParamSpec` names), so one name has one meaning in a
robot's graph and adding a node is one entry in the chain: its parameters reach it, its topics
are recorded. An entry may also fix some of its node's parameters for that chain (``fixed``,
e.g. which joint states a visuals node draws) and name the topics it publishes once at start,
transient-local (``latched``, e.g. ``/robot_description``): the runner starts the clock once the
recorder has those, so they are recorded at sim time 0 in every run. Run names encode what was
asked (:func:`run_name`), so two different runs never share a bag directory.
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from closed_chain_sim.core.errors import ParameterError

from .graph import GraphSpec, NodeSpec

CLOCK_TOPIC = '/clock'


@dataclass(frozen=True)
class GraphNode:
    """One node of a robot graph.

    Attributes:
        factory: ``'package.module:Class'`` of a :class:`~closed_chain_sim.runtime.sim_node.SimNode`.
        publishes: the topics it publishes, recorded in this order after ``/clock``.
        latched: the topics it publishes once at start, transient-local (recorded after
            ``publishes``, at sim time 0).
        fixed: parameter values of this node in this chain (over the run values).
    """

    factory: str
    publishes: tuple[str, ...]
    latched: tuple[str, ...] = ()
    fixed: Mapping[str, Any] = field(default_factory=dict, hash=False)

    def param_names(self) -> set[str]:
        """Names of the parameters the node declares (imports the node class)."""
        cls: Any = NodeSpec(self.factory).node_class()  # a SimNode subclass
        return {spec.name for spec in cls.all_params()}

    def spec(self, values: Mapping[str, Any]) -> NodeSpec:
        """The node with the run values it declares, then its :attr:`fixed` values.

        Raises:
            ParameterError: a fixed value the node does not declare.
        """
        names = self.param_names()
        unknown = sorted(set(self.fixed) - names)
        if unknown:
            msg = f'{self.factory}: fixed parameter(s) {unknown} not declared; valid: {sorted(names)}'
            raise ParameterError(msg)
        return NodeSpec(self.factory, {**{k: v for k, v in values.items() if k in names}, **self.fixed})


def assemble(run_name: str, chain: Sequence[GraphNode], values: Mapping[str, Any], *, rate_hz: float,
             duration: float, lockstep_topics: tuple[str, ...]) -> GraphSpec:
    """The graph of ``chain`` for one run.

    Raises:
        ParameterError: a run value that no node of the chain declares (the declared names listed).
    """
    declared = set().union(*(node.param_names() for node in chain))
    unused = sorted(set(values) - declared)
    if unused:
        msg = f'{run_name}: no node of this graph has parameter(s) {unused}; valid: {sorted(declared)}'
        raise ParameterError(msg)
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


# ---------------------------------------------------------------------- run names
_PLAIN = re.compile(r'[A-Za-z0-9.+-]{1,24}')


def digest(text: str) -> str:
    """A short stable hash of free text (an expression, a path): 8 hex digits of its SHA-256."""
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def name_token(value: Any) -> str:
    """A value as a short, stable, file-name-safe piece of a run name: numbers in ``%.12g``,
    short plain words as they are, anything else (expressions, paths, lists) as a :func:`digest`."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (int, float)):
        return f'{float(value):.12g}'
    text = value if isinstance(value, str) else json.dumps(value)
    return text if _PLAIN.fullmatch(text) else digest(text)


def run_name(*parts: str, extras: Mapping[str, Any] | None = None, defaults: Mapping[str, Any] | None = None,
             last: str = '') -> str:
    """``'_'.join(parts)``, then ``<key><value>`` for each extra that differs from its default
    (sorted by key), then ``last``: e.g. ``run_name('line', 'plane', '10s', extras={'gamma_f': 0.75},
    defaults={'gamma_f': 3.0}, last='dynamic') == 'line_plane_10s_gamma_f0.75_dynamic'``."""
    defaults = defaults or {}
    changed = {k: v for k, v in (extras or {}).items() if k not in defaults or v != defaults[k]}
    pieces = [*parts, *(f'{k}{name_token(v)}' for k, v in sorted(changed.items())), *([last] if last else [])]
    return '_'.join(pieces)

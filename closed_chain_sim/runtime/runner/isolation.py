"""The ROS domain of one run: a free id leased for it (the default), or the one the user forced,
checked for another graph before anything is created.

A run without ``--domain-id`` holds a free id of ``--domain-pool`` for its whole life
(:func:`~closed_chain_sim.runtime.graph.domains.domain_lease`): two runs on one machine never
share a domain, so neither sees the other's messages. A run that waits for outside observers
(``--observers``) runs on the environment's ``ROS_DOMAIN_ID``, where those observers are. A forced
or environment domain is probed first (:func:`probe_domain`): if any node already publishes
``/clock`` or one of the graph's topics there, the run is refused naming those nodes and topics
(docs/decisions/reliability-run-isolation.md). Discovery on loopback took 0.02 to 2.4 s in our
measurements, so the runner looks again until tick 0 (a second ``/clock`` publisher) and refuses
then too, removing the bag it had begun.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from rclpy.context import Context
from rclpy.node import Node

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.spec.execution import Execution

from ..graph.domains import domain_lease, parse_domains

__all__ = ['PROBE_TIME', 'DomainBusyError', 'RunDomain', 'busy_error', 'foreign_publishers', 'probe_domain',
           'run_domain']

#: wall seconds a forced domain is watched for another graph's publishers before anything is created
#: (discovery of a running graph took over 1 s on a 2-core machine running two plant graphs)
PROBE_TIME = 2.5
UNKNOWN_NODE = '_NODE_NAME_UNKNOWN_'  # what rmw names a node whose name is not discovered yet


class DomainBusyError(ParameterError):
    """The forced ROS domain already carries another graph's topics (a user error: exit 2)."""


@dataclass(frozen=True)
class RunDomain:
    """The domain of a run and how it was chosen: ``'leased'`` (free id of the pool, held),
    ``'forced'`` (``--domain-id``) or ``'environment'`` (``ROS_DOMAIN_ID``, for observers)."""

    domain_id: int
    how: str

    @property
    def probe(self) -> bool:
        """Another graph may be on it: look before starting."""
        return self.how != 'leased'

    def describe(self) -> str:
        """E.g. ``'ROS domain 71 (leased)'``."""
        return f'ROS domain {self.domain_id} ({self.how})'


@contextlib.contextmanager
def run_domain(execution: Execution, *, timeout: float = 600.0) -> Iterator[RunDomain]:
    """The run's domain for the block: forced, the environment's (observers) or a leased free id.

    Raises:
        ParameterError: ``--domain-pool`` is not ``A-B`` within 0..232 (checked in every case).
        TimeoutError: no id of the pool was free for ``timeout`` s.
    """
    pool = parse_domains(execution.domain_pool, '--domain-pool')
    if execution.domain_id is not None:
        yield RunDomain(execution.domain_id, 'forced')
    elif execution.observers:
        yield RunDomain(int(os.environ.get('ROS_DOMAIN_ID', '0') or 0), 'environment')
    else:
        with domain_lease(pool, timeout=timeout) as domain:
            yield RunDomain(domain, 'leased')


def foreign_publishers(node: Node, topics: Iterable[str]) -> dict[str, list[str]]:
    """Topic -> the nodes publishing it on ``node``'s domain (``node`` itself publishes none of them)."""
    found: dict[str, list[str]] = {}
    for topic in topics:
        names = sorted({info.node_name for info in node.get_publishers_info_by_topic(topic)})
        if names:
            found[topic] = names
    return found


def probe_domain(ctx: Context, domain: RunDomain, topics: Iterable[str], wait: float = PROBE_TIME) -> None:
    """Watch ``domain`` for ``wait`` wall seconds with a node of no endpoints; refuse the run if any
    node there publishes ``/clock`` or one of ``topics``.

    Raises:
        DomainBusyError: naming the domain, the other graph's nodes and the shared topics.
    """
    topics = ['/clock', *(t for t in topics if t != '/clock')]
    node = Node('run_domain_probe', context=ctx, start_parameter_services=False, enable_rosout=False)
    try:
        end = time.monotonic() + wait
        found: dict[str, list[str]] = {}
        while not found and time.monotonic() < end:
            time.sleep(0.05)
            found = foreign_publishers(node, topics)
        named = time.monotonic() + 0.5  # the other nodes' names follow their endpoints shortly
        while found and UNKNOWN_NODE in str(found) and time.monotonic() < named:
            time.sleep(0.05)
            found = foreign_publishers(node, topics)
    finally:
        node.destroy_node()
    if found:
        raise busy_error(domain, found)


def busy_error(domain: RunDomain, found: dict[str, list[str]]) -> DomainBusyError:
    """The refusal of a run whose domain carries another graph (``found``: topic -> its nodes)."""
    nodes = sorted({n for names in found.values() for n in names})
    shown = sorted(found)[:4]
    more = f' and {len(found) - len(shown)} more' if len(found) > len(shown) else ''
    where = (f'another graph runs on ROS domain {domain.domain_id} '
             f'(nodes {", ".join(nodes)} publish {", ".join(shown)}{more})')
    if domain.how == 'environment':
        return DomainBusyError(f'ROS_DOMAIN_ID={domain.domain_id}: {where}: set another ROS_DOMAIN_ID or --domain-id '
                               'for the run and its observers')
    return DomainBusyError(f'--domain-id {domain.domain_id}: {where}: leave --domain-id unset (a free id is leased) '
                           'or choose another')

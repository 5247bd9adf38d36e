"""The periodic OK status on /diagnostics: level OK (0), one per node and sim second, stamped on
sim time, and it changes nothing else the graph records (the sim clock may release a lockstep
tick on any report until it listens to ERROR reports only; the payloads must not depend on it)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from closed_chain_sim.runtime.graph.graph import GraphSpec
from closed_chain_sim.runtime.runner import run_graph
from closed_chain_sim.spec.execution import Execution
from diamond_ros.graph import diamond_graph
from diamond_ros.runspec import DiamondRun

pytestmark = [pytest.mark.ros]


def _without_ok(graph: GraphSpec) -> GraphSpec:
    nodes = tuple(replace(n, parameters={**n.parameters, 'diagnostics_period': 0.0}) for n in graph.nodes)
    return replace(graph, nodes=nodes)


def _payloads(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    with AnyReader([bag]) as reader:
        for c, t, raw in reader.messages():
            out.setdefault(c.topic, []).append((t, bytes(raw)))
    return {k: sorted(v) for k, v in out.items()}


def test_ok_status_is_periodic_and_changes_no_other_payload(tmp_path: Path, domain_id: int) -> None:
    graph = diamond_graph(DiamondRun.of(controller='pd', duration=2.0))
    execution = Execution(domain_id=domain_id, timeout=300.0)
    with_ok = run_graph(graph, tmp_path / 'ok', execution=execution)
    silent = run_graph(_without_ok(graph), tmp_path / 'silent', execution=execution)
    a, b = _payloads(with_ok.bag), _payloads(silent.bag)
    assert '/diagnostics' not in b and with_ok.errors == silent.errors == 0
    assert {k: v for k, v in a.items() if k != '/diagnostics'} == b
    with AnyReader([with_ok.bag]) as reader:
        conns = [c for c in reader.connections if c.topic == '/diagnostics']
        reports = [(t, s.level, s.name, s.message, [(kv.key, kv.value) for kv in s.values])
                   for c, t, raw in reader.messages(connections=conns)
                   for s in reader.deserialize(raw, c.msgtype).status]
    names = ('/diamond_trajectory', '/diamond_ik', '/diamond_dynamics', '/diamond_plant', '/diamond_visuals')
    assert sorted(reports) == sorted((k * 10**9, 0, n, 'ok', [('errors', '0')]) for k in range(3) for n in names)

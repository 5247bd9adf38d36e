"""Deterministic by construction: two runs of a graph with the same parameters record the same
bag contents (every topic, every stamp, every payload byte), whatever the executor."""

from __future__ import annotations

from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from closed_chain_sim.runtime.runner import run_spec
from closed_chain_sim.spec.run import RunSpec
from diamond_ros.runspec import DiamondRun
from octopod_ros.runspec import OctopodRun

pytestmark = [pytest.mark.ros]


def _payloads(bag: Path) -> list[tuple[str, int, bytes]]:
    with AnyReader([bag]) as reader:
        return sorted((c.topic, t, bytes(raw)) for c, t, raw in reader.messages())


@pytest.mark.parametrize(('run', 'second_executor'), [
    (DiamondRun.of(controller='pd', duration=1.0), 'single'),
    (OctopodRun.of(duration=1.0, gamma_f=0.075), 'events'),
    (OctopodRun.of(graph='plant', stop_after=0.3, push=5.0, push_at=0.1), 'events'),
], ids=['diamond_closed_loop', 'octopod_walk', 'octopod_balance_plant'])
def test_two_runs_record_identical_bags(tmp_path: Path, domain_id: int, run: RunSpec,
                                        second_executor: str) -> None:
    first = run_spec(run.with_values(output_dir=str(tmp_path / 'a'), domain_id=domain_id, timeout=900.0))
    second = run_spec(run.with_values(output_dir=str(tmp_path / 'b'), domain_id=domain_id, timeout=900.0,
                                      executor=second_executor))
    a, b = _payloads(first.bag), _payloads(second.bag)
    assert len(a) == first.total > 10 * first.ticks
    assert a == b

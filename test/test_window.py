"""The lockstep window changes no recorded byte (docs/decisions/runtime-lockstep-window.md).

Each graph is run with window 1 (strict lockstep), window 8 and the default window, and every
topic's recorded payloads and log times must be the same: in order for the topics one node
publishes, as a set for ``/diagnostics`` (several nodes publish it, so reports of one stamp may
interleave either way). The diamond closed loop carries the plant -> dynamics feedback edge (the
command of tick k needs the state the plant measured at tick k) and, with the octopod walk (whose
IK, dynamics and visuals nodes solve the queued ticks in batches), is also run with one process
per node, where deliveries from different processes interleave freely; samples that crossed a
process boundary arrive padded to a multiple of 4 bytes (Fast DDS's transport; the padding carries no
value and every CDR reader skips it), so those are compared without their trailing padding.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers.bagcompare import payloads as _payloads
from helpers.bagcompare import same_payloads
from helpers.bagcompare import unpadded as _unpadded

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.runner import run_spec
from closed_chain_sim.spec.execution import DEFAULT_REFILL, DEFAULT_WINDOW
from closed_chain_sim.spec.run import RunSpec
from diamond_ros.runspec import DiamondRun
from octopod_ros.runspec import OctopodRun

pytestmark = [pytest.mark.slow, pytest.mark.ros]

NARROW = 8  # the former default (docs/decisions/runtime-lockstep-window.md)


@pytest.mark.parametrize(('run', 'runs'), [
    (DiamondRun.of(duration=1.0), [(NARROW, False), (DEFAULT_WINDOW, False)]),
    (DiamondRun.of(controller='pd', duration=1.0),
     [(NARROW, False), (DEFAULT_WINDOW, False), (DEFAULT_WINDOW, True)]),
    # the octopod's IK, dynamics and visuals nodes solve the ticks queued in the window in batches
    # whose sizes depend on timing (in one process and across processes): the same bytes
    (OctopodRun.of(duration=1.0, gamma_f=0.075), [(NARROW, False), (DEFAULT_WINDOW, False), (DEFAULT_WINDOW, True)]),
], ids=['diamond_open_loop', 'diamond_closed_loop', 'octopod_walk'])
def test_every_window_records_the_same_payloads(tmp_path: Path, domain_id: int, run: RunSpec,
                                                runs: list[tuple[int, bool]]) -> None:
    strict = run_spec(run.with_values(output_dir=str(tmp_path / 'w1'), domain_id=domain_id, timeout=300.0, window=1))
    want = _payloads(strict.bag)
    assert sum(len(v) for v in want.values()) == strict.total > 10 * strict.ticks and strict.ok
    for window, processes in runs:
        other = run_spec(run.with_values(output_dir=str(tmp_path / f'w{window}_{processes}'), domain_id=domain_id,
                                         timeout=300.0, window=window, processes=processes))
        got = _payloads(other.bag)
        assert sorted(got) == sorted(want)
        for topic in want:
            same = _unpadded(got[topic], want[topic]) if processes else got[topic]
            assert same == want[topic], (topic, window, processes)


def test_the_balance_plant_graph_records_the_same_for_every_refill_and_process_layout(tmp_path: Path,
                                                                                     domain_id: int) -> None:
    """The clock's bursts (``refill``), the required-μ helper process (``friction_ahead``, on by
    default) and a leaf node in a process of its own (``process_nodes``) change no recorded value."""
    run = OctopodRun.of(graph='plant', stop_after=0.6)
    strict = run_spec(run.with_values(output_dir=str(tmp_path / 'w1'), domain_id=domain_id, timeout=300.0,
                                      window=1, refill=1))
    want = _payloads(strict.bag)
    assert strict.ok and strict.ticks == 61 and len(want['/octopod/control_report']) == 61
    for refill, nodes in [(DEFAULT_REFILL, ('',)), (DEFAULT_REFILL, ('octopod_visuals',))]:
        other = run_spec(run.with_values(output_dir=str(tmp_path / f'r{refill}_{nodes[0]}'), domain_id=domain_id,
                                         timeout=300.0, refill=refill, process_nodes=nodes))
        assert same_payloads(other.bag, strict.bag, processes=bool(nodes[0])) == [], (refill, nodes)


def test_an_unknown_process_node_is_refused_naming_the_option(tmp_path: Path) -> None:
    run = OctopodRun.of(graph='plant', stop_after=0.1)
    with pytest.raises(ParameterError, match=r'--process-nodes octopod_nope: not a node of this graph; its nodes: '
                                             r'octopod_trajectory, .*octopod_visuals'):
        run_spec(run.with_values(output_dir=str(tmp_path), process_nodes=('octopod_nope',)))
    assert not any(tmp_path.iterdir())  # nothing created

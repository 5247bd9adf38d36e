"""The driven plant graph (the live command's, ``octopod_ros.driven``) records the same bytes for any
lockstep window and process layout: its dynamics node solves a tick by the fast contact QP or by
the readable batch call, one tick at a time, so no tick's bits depend on timing
(docs/decisions/live-driven-pace.md, docs/decisions/runtime-lockstep-window.md). Compared as in
``test/test_window.py``: every topic's payloads and log times, in order (``/diagnostics``, which
several nodes publish, as a set), without the transport's padding across processes."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers.bagcompare import payloads, same_payloads

from closed_chain_sim.runtime.runner import run_spec
from closed_chain_sim.spec.execution import DEFAULT_WINDOW
from octopod_ros.driven import DRIVEN
from octopod_ros.nodes.cmdvel import write_script
from octopod_ros.runspec import OctopodRun

pytestmark = [pytest.mark.slow, pytest.mark.ros, pytest.mark.plant]


def test_the_driven_plant_graph_records_the_same_bytes_for_every_window_and_layout(tmp_path: Path,
                                                                                   domain_id: int) -> None:
    script = write_script(tmp_path / 'arc.yaml', [(0.0, 0.075, 0.0, 0.1), (0.6, 0.0, 0.05, 0.2)])
    run = OctopodRun.of(**DRIVEN, commands=str(script), duration=1.2, domain_id=domain_id, timeout=300.0)
    strict = run_spec(run.with_values(output_dir=str(tmp_path / 'w1'), window=1))
    want = payloads(strict.bag)
    assert strict.ok and len(want['/octopod/dynamics']) == strict.ticks == 61
    for window, processes in ((DEFAULT_WINDOW, False), (DEFAULT_WINDOW, True)):
        other = run_spec(run.with_values(output_dir=str(tmp_path / f'w{window}_{processes}'), window=window,
                                         processes=processes))
        assert other.ok
        assert same_payloads(other.bag, strict.bag, processes=processes) == [], (window, processes)

"""The octopod demo's pool (octopod_ros.demo_pool): reports in the order given whatever ends first;
real graphs in two spawned workers, a run that cannot start reported beside the ones that ran."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from octopod_ros.demo import demo_run
from octopod_ros.demo_pool import InOrder, PoolRun, loaded_machine, run_pool


def _run(name: str) -> Any:
    class Spec:
        def bag_path(self) -> Path:
            return Path('out') / name

    return PoolRun(Spec(), None, 0.0, 0.0)  # type: ignore[arg-type]


def test_reports_follow_the_given_order_whatever_ends_first() -> None:
    reported: list[int] = []
    lines: list[str] = []
    order = InOrder([lambda _run, i=i: reported.append(i) for i in range(4)], lines.append)
    order.add(2, _run('c'))
    assert reported == []  # 0 and 1 are still running
    order.add(0, _run('a'))
    assert reported == [0]
    order.add(3, _run('d'))
    assert reported == [0]
    order.add(1, _run('b'))
    assert reported == [0, 1, 2, 3]
    assert [line.split(':')[0] for line in lines] == ['[demo] c', '[demo] a', '[demo] d', '[demo] b']


@pytest.mark.ros
def test_graphs_run_in_two_workers_and_a_failed_start_is_reported(tmp_path: Path) -> None:
    """Two short thesis-computation graphs (0.3 s of the walk) and one whose output directory is a
    file: two bags of 31 ticks with their CPU time, and the third run's error, in the order given."""
    blocked = tmp_path / 'not_a_directory'
    blocked.write_text('')
    specs = [loaded_machine(demo_run(0.3, 'dynamic', 'min_norm', 'dynamics', tmp_path / 'a')),
             loaded_machine(demo_run(0.3, 'static', 'min_norm', 'dynamics', tmp_path / 'b')),
             demo_run(0.3, 'dynamic', 'min_norm', 'dynamics', blocked)]
    order: list[str] = []
    runs = run_pool(specs, [lambda run: order.append(run.bag.name)] * 3, workers=2)
    assert order == [s.run_name() for s in specs]
    for run in runs[:2]:
        assert run.error == '' and run.result is not None and run.result.ok
        assert run.result.ticks == 31 and (run.result.bag / 'metadata.yaml').exists()
        assert run.result.bag.parent == Path(run.spec.output.output_dir or '')
        assert run.cpu > 0.0 and run.wall > 0.0
    assert runs[0].spec.execution.timeout == 3600.0  # the limits for a loaded machine
    assert runs[2].result is None and str(blocked) in runs[2].error

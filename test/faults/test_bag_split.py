"""Long recordings split into parts, as ``ros2 bag record --max-bag-size / --max-bag-duration``
(docs/decisions/reliability-bag-splitting.md).

Before: a run wrote one ``.mcap`` file however long it ran. Now ``--max-bag-size`` and
``--max-bag-duration`` start a new file past their bound: each part is a whole MCAP file with its
own summary (readable alone), and the set, listed in ``metadata.yaml``, reads back as one bag with
the project's reader and plays back as one with its player: message for message the run unsplit.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml
from helpers.bagcompare import payloads
from helpers.rosutil import spin_until
from mcap.reader import make_reader
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from closed_chain_sim.runtime.bags.bag_reader import check_bag, read_serialized
from closed_chain_sim.runtime.bags.player_node import BagPlayerNode
from closed_chain_sim.runtime.bags.recorder_node import BagRecorderNode
from closed_chain_sim.runtime.runner import run_spec
from diamond_ros.runspec import DiamondRun

pytestmark = pytest.mark.ros
RUN = DiamondRun.of(duration=1.0)


@pytest.fixture(scope='module')
def whole(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[tuple[int, bytes]]]:
    return payloads(run_spec(RUN.with_values(output_dir=str(tmp_path_factory.mktemp('whole')))).bag)


def _parts(bag: Path) -> list[Path]:
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    files = [bag / f['path'] for f in info['files']]
    assert [f.name for f in files] == [f'{bag.name}_{i}.mcap' for i in range(len(files))]
    assert sorted(bag.glob('*.mcap')) == sorted(files)
    assert sum(f['message_count'] for f in info['files']) == info['message_count']
    return files


def _read_alone(part: Path) -> list[int]:
    """The log times of a part read by itself through its own summary."""
    with part.open('rb') as f:
        reader = make_reader(f)
        assert reader.get_summary() is not None
        return [m.log_time for _, _, m in reader.iter_messages()]


@pytest.mark.parametrize('split', [{'max_bag_duration': 0.3},
                                   pytest.param({'max_bag_size': 200_000}, marks=pytest.mark.slow)],
                         ids=['duration', 'size'])
def test_a_split_bag_reads_as_the_run_unsplit(tmp_path: Path, split: dict[str, Any],
                                              whole: dict[str, list[tuple[int, bytes]]]) -> None:
    bag = run_spec(RUN.with_values(output_dir=str(tmp_path), **split)).bag
    parts = _parts(bag)
    times = [_read_alone(p) for p in parts]  # each part alone
    assert sum(map(len, times)) == sum(map(len, whole.values()))
    if 'max_bag_duration' in split:  # 1 s in parts of 0.3 s (a few late messages go to the next part)
        assert 3 <= len(parts) <= 5
    else:  # 0.7 MB in parts of 0.2 MB at least (checked as each chunk goes to disk)
        assert len(parts) >= 2
        assert all(p.stat().st_size >= 200_000 for p in parts[:-1])
    assert payloads(bag) == whole
    assert len(list(read_serialized(bag))) == sum(map(len, whole.values()))
    assert set(check_bag(bag)) == set(whole)


def test_the_player_plays_a_split_bag_as_one(tmp_path: Path, ros_context: Any,
                                             whole: dict[str, list[tuple[int, bytes]]]) -> None:
    source = run_spec(RUN.with_values(output_dir=str(tmp_path / 'split'), max_bag_duration=0.25)).bag
    assert len(_parts(source)) >= 4
    total = sum(map(len, whole.values()))
    rec = BagRecorderNode(context=ros_context, parameter_overrides=[
        Parameter('output', value=str(tmp_path / 'again')), Parameter('topics', value=sorted(whole))])
    player = BagPlayerNode(context=ros_context, parameter_overrides=[Parameter('bag', value=str(source)),
                                                                     Parameter('rate', value=0.0)])
    ex = SingleThreadedExecutor(context=ros_context)
    for node in (rec, player):
        ex.add_node(node)
    try:
        spin_until(ex, lambda: player.done, timeout=120.0)
        spin_until(ex, lambda: sum(rec.counts.values()) == total, timeout=60.0)
    finally:
        rec.close()
        ex.shutdown()
        rec.destroy_node()
        player.destroy_node()
    again = payloads(tmp_path / 'again')
    assert {t: [d for _, d in v] for t, v in again.items()} == {t: [d for _, d in v] for t, v in whole.items()}

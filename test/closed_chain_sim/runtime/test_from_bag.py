"""Every bag says how it was made (``run_spec.yaml`` beside ``metadata.yaml``), and
``run_graph --from-bag <bag>`` re-runs it to an identical bag."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from helpers.rosutil import run_runner
from rosbags.highlevel import AnyReader

from closed_chain_sim.runtime.bags.output import bag_files, check_output
from closed_chain_sim.spec.files import SPEC_FILE, read_spec_file, spec_from_data
from diamond_ros.runspec import DiamondRun
from octopod_ros.runspec import OctopodRun

pytestmark = [pytest.mark.slow, pytest.mark.ros]


def _messages(bag: Path) -> list[tuple[str, int, bytes]]:
    with AnyReader([bag]) as reader:
        return [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]


@pytest.mark.parametrize(('argv', 'run'), [
    (['diamond', '--controller', 'pd', '--duration', '0.5', '--kp', '6'],
     DiamondRun.of(controller='pd', duration=0.5, kp=6.0)),
    (['octopod', '--graph', 'plant', '--controller', 'closed_loop', '--duration', '0.3', '--gamma-f', '0.0225',
      '--friction', '0.8'],
     OctopodRun.of(graph='plant', controller='closed_loop', duration=0.3, gamma_f=0.0225, friction=0.8)),
], ids=['diamond_closed_loop', 'octopod_plant'])
def test_a_bag_re_runs_from_its_spec_to_an_identical_bag(tmp_path: Path, domain_id: int, argv: list[str],
                                                         run: DiamondRun | OctopodRun) -> None:
    first = run_runner([*argv, '--output-dir', str(tmp_path / 'a')], domain_id)
    assert first.returncode == 0, first.stderr
    bag = tmp_path / 'a' / run.run_name()
    assert SPEC_FILE in bag_files(bag)  # part of the bag: an --overwrite removes it with the bag
    data = read_spec_file(bag)
    assert data['run_name'] == run.run_name() and data['robot'] == run.ROBOT
    assert spec_from_data(type(run), data) == run.with_values(output_dir=str(tmp_path / 'a'))

    again = run_runner(['--from-bag', str(bag), '--output-dir', str(tmp_path / 'b')], domain_id)
    assert again.returncode == 0, again.stderr
    copy = tmp_path / 'b' / run.run_name()
    assert _messages(copy) == _messages(bag)  # message by message: topic, stamp and bytes
    redone = yaml.safe_load((copy / SPEC_FILE).read_text())
    assert redone['spec']['output'] == {'output_dir': str(tmp_path / 'b'), 'storage': 'mcap', 'max_bag_size': 0,
                                        'max_bag_duration': 0.0}
    assert {k: v for k, v in redone['spec'].items() if k != 'output'} == {
        k: v for k, v in data['spec'].items() if k != 'output'}
    check_output(bag, overwrite=True)  # still a bag the runner may replace


def test_from_bag_options_on_top_and_errors(tmp_path: Path, domain_id: int) -> None:
    first = run_runner(['diamond', '--graph', 'kinematics', '--duration', '0.2', '--output-dir', str(tmp_path)],
                       domain_id)
    assert first.returncode == 0, first.stderr
    bag = tmp_path / 'T2_right_to_left_0.2s'
    other = run_runner(['--from-bag', str(bag), '--duration', '0.3'], domain_id)  # same output dir, another run
    assert other.returncode == 0, other.stderr
    assert (tmp_path / 'T2_right_to_left_0.3s' / SPEC_FILE).is_file()
    same = run_runner(['--from-bag', str(bag)], domain_id)  # the same run into the same place: refused
    assert same.returncode == 2 and 'already holds a bag: not replacing it without --overwrite' in same.stderr
    missing = run_runner(['--from-bag', str(tmp_path / 'nothing')], domain_id)
    assert missing.returncode == 2 and 'run_graph: error:' in missing.stderr and 'nothing' in missing.stderr
    assert 'Traceback' not in missing.stderr + same.stderr

"""BagWriter: version-9 rosbag2 bags that rosbags (no typestore) and the mcap library both read."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.highlevel import AnyReader

from closed_chain_sim.runtime.bag_reader import read_bag
from closed_chain_sim.runtime.bag_writer import BagWriter


def _write(path: Path, storage: str) -> list[object]:
    from sensor_msgs.msg import JointState

    from closed_chain_sim_msgs.msg import ReferencePoint

    writer = BagWriter(path, storage)
    writer.add_topic('/js', 'sensor_msgs/msg/JointState')
    writer.add_topic('/ref', 'closed_chain_sim_msgs/msg/ReferencePoint')
    rng = np.random.default_rng(7)
    sent = []
    for k in range(50):
        js = JointState(name=['theta2', 'theta4'], position=rng.normal(size=2).tolist())
        js.header.stamp.nanosec = k * 10_000_000
        ref = ReferencePoint(s=k / 49.0, trajectory='T2_right_to_left')
        ref.header.stamp.nanosec = k * 10_000_000
        writer.write('/js', js, k * 10_000_000)
        writer.write('/ref', ref, k * 10_000_000)
        sent += [js, ref]
    assert writer.close() == {'/js': 50, '/ref': 50}
    return sent


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_bag_round_trip_field_by_field(tmp_path: Path, storage: str) -> None:
    bag = tmp_path / 'bag'
    sent = _write(bag, storage)
    got = [rec.msg for rec in read_bag(bag)]
    assert got == sent                                              # same order, same fields
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9
    assert meta['storage_identifier'] == storage
    qos = meta['topics_with_message_count'][0]['topic_metadata']['offered_qos_profiles']
    assert (qos[0]['reliability'], qos[0]['durability'], qos[0]['depth']) == ('reliable', 'transient_local', 1000)
    with AnyReader([bag]) as reader:                                # no typestore given
        custom = next(c for c in reader.connections if c.topic == '/ref')
        assert 'float64 s_ddot' in custom.msgdef.data
        assert reader.message_count == 100


def test_mcap_library_decodes_the_bag_independently(tmp_path: Path) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    bag = tmp_path / 'bag'
    sent = _write(bag, 'mcap')
    with (bag / 'bag.mcap').open('rb') as f:
        decoded = [(ch.topic, msg.log_time, dec) for _, ch, msg, dec in
                   make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages()]
    assert len(decoded) == 100
    js = [d for topic, _, d in decoded if topic == '/js']
    np.testing.assert_array_equal([list(m.position) for m in js], [list(m.position) for m in sent[::2]])
    refs = [d for topic, _, d in decoded if topic == '/ref']
    assert [r.trajectory for r in refs] == ['T2_right_to_left'] * 50
    assert [t for topic, t, _ in decoded if topic == '/ref'] == [k * 10_000_000 for k in range(50)]


def test_writer_refuses_unknown_storage_and_existing_path(tmp_path: Path) -> None:
    from rosbags.rosbag2 import WriterError

    with pytest.raises(ValueError, match=r"storage = 'zip': expected one of \['mcap', 'sqlite3'\]"):
        BagWriter(tmp_path / 'x', 'zip')
    (tmp_path / 'exists').mkdir()
    with pytest.raises(WriterError, match='exists already'):
        BagWriter(tmp_path / 'exists')

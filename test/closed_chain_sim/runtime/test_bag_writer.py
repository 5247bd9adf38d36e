"""BagWriter: version-9 rosbag2 bags that rosbags (no typestore) and the mcap library both read."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.highlevel import AnyReader

from closed_chain_sim.runtime.bags.bag_paths import BagPathError
from closed_chain_sim.runtime.bags.bag_reader import read_bag
from closed_chain_sim.runtime.bags.bag_writer import BagWriter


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


def test_writer_refuses_bad_options_and_any_existing_path(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"storage = 'zip': expected one of \['mcap', 'sqlite3'\]"):
        BagWriter(tmp_path / 'x', 'zip')
    with pytest.raises(ValueError, match=r"compression = 'gzip': expected one of \['none', 'zstd', 'lz4'\]"):
        BagWriter(tmp_path / 'x', compression='gzip')
    with pytest.raises(ValueError, match=r'chunk_span = 0.0 s, chunk_size = 1 bytes: both must be > 0'):
        BagWriter(tmp_path / 'x', chunk_span=0.0, chunk_size=1)
    (tmp_path / 'dir').mkdir()
    (tmp_path / 'file').write_text('x')
    _write(tmp_path / 'bag', 'mcap')
    crashed = tmp_path / 'crashed'
    crashed.mkdir()
    (crashed / 'crashed.mcap').write_bytes(b'\x89MCAP0\r\n')
    for path, match in [
        ('dir', r'dir: exists already \(a directory\): not overwriting'),
        ('file', r'file: exists already \(a file\): not overwriting'),
        ('bag', r'bag: holds a bag already: not overwriting'),
        ('crashed', r'crashed: holds a half-written bag \(no metadata.yaml: the recording was killed\); recover '
                    r'it with `python -m closed_chain_sim.runtime.bags.bag_recover .*crashed`.*; or choose another '
                    r'output'),
        ('missing/bag', r'bag: parent directory .*missing does not exist'),
        ('file/bag', r'bag: parent .*file is not a directory'),
    ]:
        with pytest.raises(BagPathError, match=match):
            BagWriter(tmp_path / path)
    assert (tmp_path / 'file').read_text() == 'x' and not any((tmp_path / 'dir').iterdir())  # untouched


def test_a_bag_being_written_is_told_apart_from_a_killed_one(tmp_path: Path) -> None:
    writer = BagWriter(tmp_path / 'live')
    with pytest.raises(BagPathError, match='a recording is writing a bag there now; or choose another output'):
        BagWriter(tmp_path / 'live')
    writer.close()


# -- crash safety ------------------------------------------------------------------------------

SPAN_NS = 200_000_000  # 0.2 s chunks in these tests


def _stream(n: int) -> list[tuple[str, object, int]]:
    """n ticks of 10 ms: a JointState and a PoseStamped per tick, (topic, msg, t_ns)."""
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import JointState

    rng = np.random.default_rng(3)
    out: list[tuple[str, object, int]] = []
    for k in range(n):
        t = k * 10_000_000
        js = JointState(name=['a', 'b'], position=rng.normal(size=2).tolist())
        js.header.stamp.sec, js.header.stamp.nanosec = t // 10**9, t % 10**9
        pose = PoseStamped()
        pose.header.stamp = js.header.stamp
        pose.pose.position.x = float(k)
        out += [('/js', js, t), ('/pose', pose, t)]
    return out


def _open_writer(path: Path) -> BagWriter:
    writer = BagWriter(path, chunk_span=SPAN_NS * 1e-9)
    writer.add_topic('/js', 'sensor_msgs/msg/JointState')
    writer.add_topic('/pose', 'geometry_msgs/msg/PoseStamped')
    return writer


def _snapshot(bag: Path, dst: Path) -> Path:
    """What a SIGKILL would leave on disk now: a copy of the bag directory's files."""
    dst.mkdir()
    (dst / f'{dst.name}.mcap').write_bytes((bag / f'{bag.name}.mcap').read_bytes())
    return dst


def test_header_is_on_disk_at_once_and_chunks_follow_the_log_time(tmp_path: Path) -> None:
    from closed_chain_sim.runtime.bags.bag_recover import recover

    stream = _stream(300)
    writer = _open_writer(tmp_path / 'bag')
    assert (tmp_path / 'bag' / 'bag.mcap').read_bytes()[:8] == b'\x89MCAP0\r\n'   # before any message
    for i, (topic, msg, t) in enumerate(stream):
        writer.write(topic, msg, t)
        if i % 97 == 0:                     # a "kill" now: recover what is on disk
            snap = recover(_snapshot(tmp_path / 'bag', tmp_path / f'snap{i}'))
            recovered = [r.msg for r in read_bag(snap.bag)]
            assert recovered == [m for _, m, _ in stream[:len(recovered)]]        # an exact prefix...
            assert snap.end_ns >= t - SPAN_NS                                       # ...lacking < 1 chunk
            assert snap.damaged_tail
    writer.close()


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_recovery_of_a_file_cut_anywhere_is_an_exact_prefix(tmp_path: Path, seed: int) -> None:
    from closed_chain_sim.runtime.bags.bag_recover import recover

    stream = _stream(200)
    writer = _open_writer(tmp_path / 'bag')
    for topic, msg, t in stream:
        writer.write(topic, msg, t)
    writer.close()
    data = (tmp_path / 'bag' / 'bag.mcap').read_bytes()
    for j, cut in enumerate(np.random.default_rng(seed).integers(0, len(data), size=8)):
        bag = tmp_path / f'cut{j}'
        bag.mkdir()
        (bag / 'cut.mcap').write_bytes(data[:cut])
        result = recover(bag)
        got = list(read_bag(bag))
        assert [r.msg for r in got] == [m for _, m, _ in stream[:len(got)]]
        meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
        assert meta['message_count'] == len(got) == sum(result.counts.values())
        with AnyReader([bag]) as reader:
            assert reader.message_count == len(got)


def test_recovery_leaves_a_complete_bag_alone_and_refuses_what_it_cannot_read(tmp_path: Path) -> None:
    from closed_chain_sim.runtime.bags.bag_recover import recover

    bag = tmp_path / 'bag'
    _write(bag, 'mcap')
    before = (bag / 'bag.mcap').read_bytes()
    result = recover(bag)
    assert not result.rebuilt and result.counts == {'/js': 50, '/ref': 50}
    assert (bag / 'bag.mcap').read_bytes() == before
    assert 'a complete bag (100 messages): nothing to do' in result.summary()
    junk = tmp_path / 'junk'
    junk.mkdir()
    (junk / 'junk.mcap').write_bytes(np.random.default_rng(0).bytes(4000))
    with pytest.raises(BagPathError, match=r'junk.mcap is not an MCAP file: nothing to recover'):
        recover(junk)
    (tmp_path / 'none').mkdir()
    with pytest.raises(BagPathError, match=r'none: no .mcap file: only a one-file MCAP bag can be recovered'):
        recover(tmp_path / 'none')

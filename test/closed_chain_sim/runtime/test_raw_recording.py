"""Recording CDR bytes as delivered gives the same bag as re-encoding from field values.

Two recorders listen to the same publishers at once: one writes the bytes the middleware delivered
(the default), the other re-encodes every message from its field values (``reencode``, the former
path).  Both bags are read with two independent readers (rosbags' ``AnyReader`` and the ``mcap``
library's ROS 2 decoder) and compared field by field, with their log times.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers.rosutil import spin_until
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader

from closed_chain_sim.runtime.bags.recorder_node import BagRecorderNode
from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS
from closed_chain_sim.runtime.nodes.stamps import message_stamp_ns
from closed_chain_sim.runtime.wire.convert import cdr_stamp_reader, serialize, to_bag_message, typename_of
from closed_chain_sim.runtime.wire.messages import joint_state
from closed_chain_sim.runtime.wire.typestore import suite_typestore

from .test_convert import sample_messages

pytestmark = [pytest.mark.ros]

OCTOPOD_JOINTS = [f'leg{i}_theta{k}' for i in range(1, 9) for k in range(1, 10)]


def _stamped(msg: Any, k: int) -> Any:
    """``msg`` with its own time set to tick k (10 ms), where it has one."""
    if hasattr(msg, 'header'):
        msg.header.stamp.sec, msg.header.stamp.nanosec = k // 100, (k % 100) * 10_000_000
    elif hasattr(msg, 'clock'):
        msg.clock.sec, msg.clock.nanosec = k // 100, (k % 100) * 10_000_000
    return msg


def _sample() -> dict[str, list[Any]]:
    """topic -> messages: every type of the suite (one with empty sequences) and JointState(72)."""
    per_type = {f'/t{i}': [_stamped(copy.deepcopy(m), k) for k in range(5)] for i, m in enumerate(sample_messages())}
    rng = np.random.default_rng(7)
    per_type['/octopod/joint_states'] = [joint_state(k * 10_000_000, OCTOPOD_JOINTS, rng.normal(size=72),
                                                     rng.normal(size=72), rng.normal(size=72)) for k in range(50)]
    return per_type


def _recorder(ctx: Any, bag: Path, topics: list[str], *, reencode: bool) -> BagRecorderNode:
    return BagRecorderNode(context=ctx, parameter_overrides=[
        Parameter('output', value=str(bag)), Parameter('topics', value=topics),
        Parameter('reencode', value=reencode), Parameter('use_sim_time', value=False)])


def _record_both(tmp_path: Path, ctx: Any, per_topic: dict[str, list[Any]], publish: Any = None) -> list[Path]:
    """Publish ``per_topic`` once to a raw and a re-encoding recorder; return both bags."""
    import rclpy

    bags = [tmp_path / 'raw', tmp_path / 'reencoded']
    recorders = [_recorder(ctx, bag, list(per_topic), reencode=r) for bag, r in zip(bags, (False, True), strict=True)]
    talker = rclpy.create_node('talker', context=ctx)
    pubs = {t: talker.create_publisher(type(msgs[0]), t, GRAPH_QOS) for t, msgs in per_topic.items()}
    ex = SingleThreadedExecutor(context=ctx)
    for node in (*recorders, talker):
        ex.add_node(node)
    try:
        spin_until(ex, lambda: all(r.subscribed() == set(per_topic) for r in recorders)
                   and all(p.get_subscription_count() == 2 for p in pubs.values()))
        for topic, msgs in per_topic.items():
            for msg in msgs:
                (publish or (lambda pub, m: pub.publish(m)))(pubs[topic], msg)
        total = sum(len(m) for m in per_topic.values())
        spin_until(ex, lambda: all(sum(r.counts.values()) == total for r in recorders))
    finally:
        for r in recorders:
            r.close()
        ex.shutdown()
        for node in (*recorders, talker):
            node.destroy_node()
    return bags


def _rosbags_view(bag: Path) -> list[tuple[str, int, Any]]:
    with AnyReader([bag]) as reader:  # no typestore: the definitions embedded in the bag
        return [(c.topic, t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages()]


def _mcap_view(bag: Path) -> list[tuple[str, int, str]]:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with (bag / f'{bag.name}.mcap').open('rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(ch.topic, msg.log_time, repr(dec)) for _, ch, msg, dec in reader.iter_decoded_messages()]


def _by_topic(view: list[tuple[str, int, Any]]) -> dict[str, list[tuple[int, Any]]]:
    out: dict[str, list[tuple[int, Any]]] = {}
    for topic, t, value in view:
        out.setdefault(topic, []).append((t, value))
    return out


def _same(a: Any, b: Any) -> bool:
    """Field-by-field equality of two rosbags messages (numpy arrays compared element-wise)."""
    if hasattr(a, '__dataclass_fields__'):
        return a.__msgtype__ == getattr(b, '__msgtype__', None) and all(
            _same(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__)
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


def test_raw_and_reencoded_bags_are_equal_field_by_field(tmp_path: Path, ros_context: Any) -> None:
    per_topic = _sample()
    raw, reencoded = _record_both(tmp_path, ros_context, per_topic)
    store = suite_typestore()
    for view in (_rosbags_view, _mcap_view):
        got_raw, got_old = _by_topic(view(raw)), _by_topic(view(reencoded))
        assert sorted(got_raw) == sorted(per_topic)
        for topic, msgs in per_topic.items():
            want_t = [message_stamp_ns(m) for m in msgs]   # log time = the message's own stamp
            assert [t for t, _ in got_raw[topic]] == want_t, topic
            assert [t for t, _ in got_old[topic]] == want_t, topic
            for (_, a), (_, b), sent in zip(got_raw[topic], got_old[topic], msgs, strict=True):
                if view is _rosbags_view:
                    assert _same(a, b), topic
                    assert _same(a, to_bag_message(store, sent)), topic    # and equal to what was sent
                else:
                    assert a == b, topic
    with AnyReader([raw]) as r1, AnyReader([reencoded]) as r2:  # even the bytes agree
        assert [bytes(d) for _, _, d in r1.messages()] == [bytes(d) for _, _, d in r2.messages()]


def test_typed_publishers_deliver_exact_cdr(tmp_path: Path, ros_context: Any) -> None:
    """The pitfall: rclpy's serialize_message can append junk (empty sequences); what a typed
    publisher sends is exact, so the raw bag holds exactly the field-value bytes."""
    from sensor_msgs.msg import JointState

    store = suite_typestore()
    empty = [JointState(name=['theta2'], position=[1.0]), JointState()]
    assert any(len(serialize_message(m)) > len(serialize(store, m)) for m in empty)  # the pitfall is real here
    raw, _ = _record_both(tmp_path, ros_context, {'/js': empty})
    with AnyReader([raw]) as reader:
        stored = [bytes(d) for _, _, d in reader.messages()]
    assert stored == [bytes(serialize(store, m)) for m in empty]


def test_publisher_of_junk_bytes_is_recorded_readable(tmp_path: Path, ros_context: Any) -> None:
    """A publisher that sends serialize_message output (junk at the end): its topic is re-encoded
    from field values (found on its first message), so rosbags reads the bag."""
    from sensor_msgs.msg import JointState

    msgs = [_stamped(JointState(name=['theta2'], position=[float(k)]), k) for k in range(10)]
    raw, _ = _record_both(tmp_path, ros_context, {'/junk': msgs},
                          publish=lambda pub, m: pub.publish(serialize_message(m)))
    store = suite_typestore()
    got = _rosbags_view(raw)
    assert [t for _, t, _ in got] == [message_stamp_ns(m) for m in msgs]
    assert all(_same(m, to_bag_message(store, s)) for (_, _, m), s in zip(got, msgs, strict=True))


@pytest.mark.parametrize('little_endian', [True, False], ids=['LE', 'BE'])
@pytest.mark.parametrize('msg', [_stamped(m, 12_345) for m in sample_messages()], ids=lambda m: type(m).__name__)
def test_stamp_from_cdr_bytes_equals_the_message_stamp(msg: Any, little_endian: bool) -> None:
    store = suite_typestore()
    name = typename_of(msg)
    data = bytes(store.serialize_cdr(to_bag_message(store, msg), name, little_endian=little_endian))
    reader = cdr_stamp_reader(store, name)
    assert reader is not None and reader(data) == message_stamp_ns(msg) == 123_450_000_000


@pytest.mark.parametrize('little_endian', [True, False], ids=['LE', 'BE'])
def test_marker_array_is_stamped_by_its_first_marker(little_endian: bool) -> None:
    """MarkerArray has no header: the visuals nodes stamp every marker at the tick, the bag the
    array by its first marker (an empty array has no stamp: the recorder's sim time then)."""
    from visualization_msgs.msg import Marker, MarkerArray

    store = suite_typestore()
    name = 'visualization_msgs/msg/MarkerArray'
    reader = cdr_stamp_reader(store, name)
    assert reader is not None
    markers = [_stamped(Marker(ns='a', text='x' * k), 12_345 + k) for k in range(3)]
    for msg, want in ((MarkerArray(markers=markers), 123_450_000_000), (MarkerArray(), None)):
        data = bytes(store.serialize_cdr(to_bag_message(store, msg), name, little_endian=little_endian))
        assert reader(data) == want


def test_types_without_a_leading_stamp_have_no_stamp_reader() -> None:
    store = suite_typestore()
    assert cdr_stamp_reader(store, 'std_msgs/msg/String') is None
    assert cdr_stamp_reader(store, 'geometry_msgs/msg/Pose') is None
    assert cdr_stamp_reader(store, 'geometry_msgs/msg/PoseArray') is not None  # a header of its own
    assert cdr_stamp_reader(store, 'std_msgs/msg/Float64MultiArray') is None  # a sequence of unstamped


def test_best_effort_volatile_publishers_are_recorded_with_their_qos(tmp_path: Path, ros_context: Any) -> None:
    """A sensor-data publisher (best effort, volatile) matches the recorder, as with rosbag2, and
    its offered QoS goes into metadata.yaml."""
    import rclpy
    import yaml
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import JointState

    talker = rclpy.create_node('sensor', context=ros_context)
    pub = talker.create_publisher(JointState, '/sensor', qos_profile_sensor_data)
    rec = _recorder(ros_context, tmp_path / 'bag', ['/sensor'], reencode=False)
    ex = SingleThreadedExecutor(context=ros_context)
    for node in (rec, talker):
        ex.add_node(node)
    sent = [_stamped(JointState(name=['a'], position=[float(k)]), k) for k in range(20)]
    try:
        spin_until(ex, lambda: rec.subscribed() == {'/sensor'} and pub.get_subscription_count() == 1)
        for msg in sent:
            pub.publish(msg)
        spin_until(ex, lambda: rec.counts['/sensor'] == len(sent))
    finally:
        rec.close()
        ex.shutdown()
        for node in (rec, talker):
            node.destroy_node()
    store = suite_typestore()
    assert all(_same(m, to_bag_message(store, s)) for (_, _, m), s in zip(_rosbags_view(tmp_path / 'bag'), sent,
                                                                           strict=True))
    meta = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    qos = meta['topics_with_message_count'][0]['topic_metadata']['offered_qos_profiles']
    assert [(q['reliability'], q['durability']) for q in qos] == [('best_effort', 'volatile')]

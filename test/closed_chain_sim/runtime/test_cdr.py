"""The CDR writer and reader compiled from the type store equal rosbags' own serialisers, for every
message type of the suite's store (random field values, both byte orders), and say what is wrong
with bad input."""

from __future__ import annotations

import operator
import zlib
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.runtime.wire.cdr_plan import fields, type_plan
from closed_chain_sim.runtime.wire.cdr_reader import CdrReader, leaf_paths
from closed_chain_sim.runtime.wire.cdr_writer import CdrWriter, as_plain
from closed_chain_sim.runtime.wire.typestore import default_message, suite_typestore

STORE = suite_typestore()
TYPES = sorted(STORE.fielddefs)
KEY_VALUE = STORE.types['diagnostic_msgs/msg/KeyValue']
_INTS = {'byte': np.int8, 'char': np.uint8}  # rosbags: a single byte is an int8, a char a uint8


def random_message(rng: np.random.Generator, typename: str) -> Any:
    """A rosbags message of ``typename``: every field random, strings of 0..8 characters (every
    alignment after them), sequences of 0..3 elements."""
    values: dict[str, Any] = {}
    for f in fields(STORE, typename):
        n = (f.length if f.length is not None else int(rng.integers(0, 4))) if f.array else 1
        if f.message:
            items = [random_message(rng, f.kind) for _ in range(n)]
        elif f.kind == 'string':
            items = ['é' * int(rng.integers(0, 3)) + 'x' * int(rng.integers(0, 7)) for _ in range(n)]
        elif f.array:  # primitive arrays are numpy arrays in rosbags' messages
            dtype = np.dtype(np.uint8 if f.kind in _INTS else f.kind if f.kind != 'bool' else np.bool_)
            items = rng.normal(size=n).astype(dtype) if dtype.kind == 'f' else \
                rng.integers(0, 2 if dtype.kind == 'b' else 100, size=n).astype(dtype)
        elif f.kind == 'bool':
            items = [bool(rng.integers(0, 2))]
        elif f.kind.startswith('float'):
            items = [float(np.float32(rng.normal())) if f.kind == 'float32' else float(rng.normal())]
        else:
            dtype = np.dtype(_INTS.get(f.kind, f.kind))
            info = np.iinfo(dtype)
            items = [int(rng.integers(info.min, info.max, endpoint=True, dtype=dtype))]
        values[f.name] = items if f.array else items[0]
    return STORE.types[typename](**values)


def _equal(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b)
    return bool(a == b)


@pytest.mark.parametrize('typename', TYPES)
def test_writer_and_reader_equal_rosbags_for_every_type(typename: str) -> None:
    rng = np.random.default_rng(zlib.crc32(typename.encode()))
    writer = CdrWriter(STORE, typename)
    top = [p for p in leaf_paths(type_plan(STORE, typename)) if '[i]' not in p]
    reader = CdrReader(STORE, typename, top)
    for _ in range(4):
        msg = random_message(rng, typename)
        assert writer(msg) == bytes(STORE.serialize_cdr(msg, typename))
        for little in (True, False):
            got = reader(bytes(STORE.serialize_cdr(msg, typename, little_endian=little)))
            assert got is not None
            assert all(_equal(operator.attrgetter(p)(msg), v) for p, v in zip(top, got, strict=True)), typename


def test_reader_takes_elements_of_message_sequences_by_index() -> None:
    """A field of the k-th element (the elements before it skipped), None beyond the sequence."""
    name = 'diagnostic_msgs/msg/DiagnosticArray'
    msg = random_message(np.random.default_rng(3), name)
    rng = np.random.default_rng(4)
    msg.status = [random_message(rng, 'diagnostic_msgs/msg/DiagnosticStatus') for _ in range(3)]
    for k, status in enumerate(msg.status):
        status.values = [KEY_VALUE(key=f'k{k}{j}', value='v' * j) for j in range(k + 1)]
    reader = CdrReader(STORE, name, ('status[2].values[1].value', 'status[0].name', 'status[1].level',
                                     'header.frame_id'))
    data = bytes(STORE.serialize_cdr(msg, name))
    assert reader(data) == ('v', msg.status[0].name, msg.status[1].level, msg.header.frame_id)
    msg.status = msg.status[:2]
    assert reader(bytes(STORE.serialize_cdr(msg, name))) is None


def test_reader_reads_fields_after_an_element_it_read() -> None:
    name = 'visualization_msgs/msg/InteractiveMarker'  # ..., menu_entries[], controls[]
    rng = np.random.default_rng(5)
    msg = random_message(rng, name)
    msg.menu_entries = [random_message(rng, 'visualization_msgs/msg/MenuEntry') for _ in range(2)]
    msg.controls = [random_message(rng, 'visualization_msgs/msg/InteractiveMarkerControl')]
    reader = CdrReader(STORE, name, ('menu_entries[0].id', 'controls[0].name', 'menu_entries[1].title'))
    assert reader(bytes(STORE.serialize_cdr(msg, name))) == (msg.menu_entries[0].id, msg.controls[0].name,
                                                             msg.menu_entries[1].title)


def test_writer_takes_numpy_rows_for_sequences_of_one_primitive_kind() -> None:
    marker = default_message(STORE, 'visualization_msgs/msg/Marker')
    marker.ns, marker.text = 'links', 'abc'
    marker.points = np.arange(12.0).reshape(4, 3)
    marker.colors = np.linspace(0, 1, 16, dtype=np.float32).reshape(4, 4)
    writer = CdrWriter(STORE, 'visualization_msgs/msg/Marker')
    plain = as_plain(STORE, 'visualization_msgs/msg/Marker', marker)
    assert [(p.x, p.y, p.z) for p in plain.points] == [(0.0, 1.0, 2.0), (3.0, 4.0, 5.0), (6.0, 7.0, 8.0),
                                                      (9.0, 10.0, 11.0)]
    assert writer(marker) == writer(plain) == bytes(STORE.serialize_cdr(plain, 'visualization_msgs/msg/Marker'))
    assert 'def write(msg, buf)' in writer.source


def test_bad_input_is_named() -> None:
    marker = default_message(STORE, 'visualization_msgs/msg/Marker')
    marker.points = np.zeros((2, 2))
    with pytest.raises(ValueError, match=r'field points: numpy rows need shape \(K, 3\), got \(2, 2\)'):
        CdrWriter(STORE, 'visualization_msgs/msg/Marker')(marker)
    pose = default_message(STORE, 'geometry_msgs/msg/PoseWithCovariance')
    pose.covariance = np.zeros(35)
    with pytest.raises(ValueError, match='field covariance: a fixed array of 36 elements, got 35'):
        CdrWriter(STORE, 'geometry_msgs/msg/PoseWithCovariance')(pose)
    with pytest.raises(ValueError, match=r"has no field 'pose.postion.x' \(its fields: header.stamp.sec, "):
        CdrReader(STORE, 'geometry_msgs/msg/PoseStamped', ('pose.postion.x',))
    reader = CdrReader(STORE, 'closed_chain_sim_msgs/msg/ReferencePoint', ('trajectory',))
    data = bytes(STORE.serialize_cdr(random_message(np.random.default_rng(1),
                                                    'closed_chain_sim_msgs/msg/ReferencePoint'),
                                     'closed_chain_sim_msgs/msg/ReferencePoint'))
    with pytest.raises(ValueError, match='encapsulation 00070000 is not CDR'):
        reader(b'\x00\x07' + data[2:])
    with pytest.raises(ValueError, match='bytes end too early'):
        reader(data[:40])

"""The MarkerArray CDR bytes written from numpy arrays equal rosbags' serialisation of the same
message built as rclpy objects (an independent CDR writer), and rclpy reads them back equal."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message
from visualization_msgs.msg import MarkerArray

from closed_chain_sim.runtime.wire.convert import cdr_stamp_reader, serialize
from closed_chain_sim.runtime.wire.marker_cdr import MarkerFields, marker_array_cdr, marker_array_message
from closed_chain_sim.runtime.wire.markers import MarkerSet
from closed_chain_sim.runtime.wire.typestore import suite_typestore

STORE = suite_typestore()
TYPE = 'visualization_msgs/msg/MarkerArray'
FLOATS = st.floats(-1e6, 1e6, allow_nan=False)
# any length modulo 4, multi-byte UTF-8 too; ROS strings hold no NUL
TEXT = st.text(st.characters(codec='utf-8', exclude_characters='\x00'), max_size=9)


@st.composite
def marker(draw: st.DrawFn) -> MarkerFields:
    n = draw(st.integers(0, 5))
    points = np.array(draw(st.lists(st.tuples(FLOATS, FLOATS, FLOATS), min_size=n, max_size=n)), dtype=np.float64)
    colors = None
    if draw(st.booleans()):
        colors = np.array(draw(st.lists(st.tuples(*[st.floats(0, 1, width=32)] * 4), min_size=n, max_size=n)),
                          dtype=np.float32).reshape(n, 4)
    return MarkerFields(ns=draw(TEXT), id=draw(st.integers(-2**31, 2**31 - 1)), type=draw(st.integers(0, 12)),
                        frame_id=draw(TEXT), stamp_ns=draw(st.integers(0, 2**31 * 10**9 - 1)),
                        position=tuple(draw(st.tuples(FLOATS, FLOATS, FLOATS))),
                        orientation=tuple(draw(st.tuples(FLOATS, FLOATS, FLOATS, FLOATS))),
                        scale=tuple(draw(st.tuples(FLOATS, FLOATS, FLOATS))),
                        color=tuple(draw(st.tuples(*[st.floats(0, 1, width=32)] * 4))),
                        points=points.reshape(n, 3), colors=colors, text=draw(TEXT))


@settings(max_examples=100, deadline=None)
@given(st.lists(marker(), max_size=4))
def test_bytes_equal_rosbags_of_the_rclpy_message(markers: list[MarkerFields]) -> None:
    data = marker_array_cdr(markers)
    msg = marker_array_message(markers)
    assert data == bytes(serialize(STORE, msg, TYPE))
    assert deserialize_message(data, MarkerArray) == msg
    reader = cdr_stamp_reader(STORE, TYPE)
    assert reader is not None
    assert reader(data) == (markers[0].stamp_ns if markers else None)  # the bag's log time


def test_a_tick_of_the_marker_set() -> None:
    """Every kind a visuals node draws, through the MarkerSet, round trips field by field."""
    m = MarkerSet()
    segs = np.arange(24.0).reshape(4, 2, 3) * 0.1
    out = [m.line_list(7, 'links', segs, (1.0, 0.0, 0.0, 1.0), 0.01,
                       np.linspace(0, 1, 32, dtype=np.float32).reshape(8, 4)),
           m.sphere_list(7, 'joints', segs[:, 0], (0.0, 1.0, 0.0, 1.0), 0.02),
           m.line_strip(7, 'path', segs[:, 1], (0.0, 0.0, 1.0, 1.0), 0.005),
           m.triangle_list(7, 'surface', segs.reshape(-1, 3)[:6], (0.5, 0.5, 0.5, 0.6)),
           *m.cubes(7, 'modules', segs[:2, 0], np.array([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.6, 0.8]]),
                    np.ones((2, 3)), (0.3, 0.3, 0.3, 1.0)),
           m.text(7, 'sim_time', 't = 0.000 s', (0.0, 0.0, 0.1), 0.02)]
    back = deserialize_message(marker_array_cdr(out), MarkerArray).markers
    assert [(b.ns, b.id, b.type, b.header.frame_id) for b in back] == [
        ('links', 0, 5, 'world'), ('joints', 0, 7, 'world'), ('path', 0, 4, 'world'), ('surface', 0, 11, 'world'),
        ('modules', 0, 1, 'world'), ('modules', 1, 1, 'world'), ('sim_time', 0, 9, 'world')]
    assert all(b.header.stamp.sec == 0 and b.header.stamp.nanosec == 7 for b in back)
    np.testing.assert_array_equal([[p.x, p.y, p.z] for p in back[0].points], segs.reshape(-1, 3))
    assert len(back[0].colors) == 8 and back[0].colors[1].a == pytest.approx(7 / 31, abs=1e-7)
    assert (back[5].pose.orientation.z, back[5].pose.orientation.w) == (0.6, 0.8)
    assert back[6].text == 't = 0.000 s' and back[6].scale.z == 0.02
    assert marker_array_cdr(out) == bytes(serialize(STORE, marker_array_message(out), TYPE))

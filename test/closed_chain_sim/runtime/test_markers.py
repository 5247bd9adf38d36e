"""A visuals node's MarkerArray bytes (numpy rows for the points and colours) equal rosbags'
serialisation of the same message with a Point / ColorRGBA message per row, rclpy reads them back
to the same message, and an rclpy publisher of that message sends the very same bytes."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message
from visualization_msgs.msg import MarkerArray

from closed_chain_sim.runtime.wire.convert import cdr_stamp_reader, from_bag_message
from closed_chain_sim.runtime.wire.markers import MARKER_ARRAY, Marker, MarkerSet, marker_array_cdr, plain_marker_array
from closed_chain_sim.runtime.wire.typestore import default_message, suite_typestore

STORE = suite_typestore()
FLOATS = st.floats(-1e6, 1e6, allow_nan=False)
UNIT = st.floats(0, 1, width=32)
# any length modulo 4 (and 8), multi-byte UTF-8 too; ROS strings hold no NUL
TEXT = st.text(st.characters(codec='utf-8', exclude_characters='\x00'), max_size=9)


@st.composite
def marker(draw: st.DrawFn) -> Marker:
    """A Marker with every field a visuals node sets random, as numpy rows."""
    n = draw(st.integers(0, 5))
    m: Any = default_message(STORE, 'visualization_msgs/msg/Marker')
    m.ns, m.id, m.type, m.text, m.header.frame_id = (draw(TEXT), draw(st.integers(-2**31, 2**31 - 1)),
                                                     draw(st.integers(0, 12)), draw(TEXT), draw(TEXT))
    m.header.stamp.sec, m.header.stamp.nanosec = draw(st.integers(0, 2**31 - 1)), draw(st.integers(0, 10**9 - 1))
    p, o, s, c = m.pose.position, m.pose.orientation, m.scale, m.color
    p.x, p.y, p.z, o.x, o.y, o.z, o.w, s.x, s.y, s.z = draw(st.tuples(*[FLOATS] * 10))
    c.r, c.g, c.b, c.a = draw(st.tuples(*[UNIT] * 4))
    m.points = np.array(draw(st.lists(st.tuples(FLOATS, FLOATS, FLOATS), min_size=n, max_size=n)),
                        dtype=np.float64).reshape(n, 3)
    if draw(st.booleans()):
        m.colors = np.array(draw(st.lists(st.tuples(*[UNIT] * 4), min_size=n, max_size=n)),
                            dtype=np.float32).reshape(n, 4)
    return m


@settings(max_examples=100, deadline=None)
@given(st.lists(marker(), max_size=4))
def test_bytes_equal_rosbags_of_the_plain_message_and_rclpy_reads_them(markers: list[Marker]) -> None:
    data = marker_array_cdr(markers)
    plain = plain_marker_array(markers)
    assert data == bytes(STORE.serialize_cdr(plain, MARKER_ARRAY))
    assert deserialize_message(data, MarkerArray) == from_bag_message(STORE, plain, MARKER_ARRAY)
    reader = cdr_stamp_reader(STORE, MARKER_ARRAY)
    assert reader is not None
    first = markers[0].header.stamp if markers else None
    assert reader(data) == (None if first is None else first.sec * 10**9 + first.nanosec)  # the bag's log time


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
    assert all(b.header.stamp.sec == 0 and b.header.stamp.nanosec == 7 and b.action == 0 for b in back)
    np.testing.assert_array_equal([[p.x, p.y, p.z] for p in back[0].points], segs.reshape(-1, 3))
    assert len(back[0].colors) == 8 and back[0].colors[1].a == pytest.approx(7 / 31, abs=1e-7)
    assert (back[5].pose.orientation.z, back[5].pose.orientation.w) == (0.6, 0.8)
    assert back[1].pose.orientation.w == 1.0 and len(back[1].colors) == 0
    assert back[6].text == 't = 0.000 s' and back[6].scale.z == 0.02
    assert marker_array_cdr(out) == bytes(STORE.serialize_cdr(plain_marker_array(out), MARKER_ARRAY))


@pytest.mark.ros
def test_an_rclpy_publisher_sends_the_same_bytes(ros_context: Any) -> None:
    """The bytes a visuals node publishes are those rclpy's own serialiser puts on the wire for the
    same message (received in one process, as the middleware delivers them: no transport padding)."""
    import rclpy
    from helpers.rosutil import spin_until
    from rclpy.executors import SingleThreadedExecutor

    from closed_chain_sim.runtime.nodes.qos import GRAPH_QOS

    ms = MarkerSet()
    ticks = [[ms.line_list(t, 'links', np.random.default_rng(t).normal(size=(t % 5, 2, 3)), (1.0, 0.5, 0.0, 1.0),
                           0.01),
              ms.text(t, 'sim_time' + 'x' * t, f't = {t} ns', (0.0, 0.0, 0.1), 0.02)] for t in range(1, 9)]
    ours = [marker_array_cdr(markers) for markers in ticks]
    typed = [from_bag_message(STORE, plain_marker_array(markers), MARKER_ARRAY) for markers in ticks]
    node = rclpy.create_node('markers', context=ros_context)
    got: list[bytes] = []
    node.create_subscription(MarkerArray, '/markers', got.append, GRAPH_QOS, raw=True)
    pub = node.create_publisher(MarkerArray, '/markers', GRAPH_QOS)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    try:
        spin_until(ex, lambda: pub.get_subscription_count() == 1)
        for msg in typed:
            pub.publish(msg)
        spin_until(ex, lambda: len(got) == len(typed))
    finally:
        ex.shutdown()
        node.destroy_node()
    assert got == ours

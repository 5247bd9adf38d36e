"""The diamond nodes' in-place reading of a serialized ReferencePoint (a reader compiled from the type store)
equals rclpy's decoding (docs/decisions/runtime-wire-type-store.md)."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from closed_chain_sim.runtime.clock.ticks import stamp_ns
from closed_chain_sim.runtime.wire.convert import to_bag_message
from closed_chain_sim.runtime.wire.messages import header, pose, vector3
from closed_chain_sim.runtime.wire.typestore import suite_typestore
from closed_chain_sim_msgs.msg import ReferencePoint
from diamond_ros.nodes.common import REFERENCE_POINT, PlanePoint, plane_point, plane_vectors, point_msg

pytestmark = [pytest.mark.ros]

RNG = np.random.default_rng(2008)


def random_point(frame_id: str, name: str) -> ReferencePoint:
    """A ReferencePoint with every float field random (also those the diamond ignores)."""
    v = RNG.normal(size=22)
    msg = point_msg(int(RNG.integers(0, 10**12)), v[0:2], v[2:4], v[4:6], name, tuple(v[6:9]))
    msg.header.frame_id = frame_id
    msg.pose.position.y, msg.velocity.linear.y, msg.acceleration.linear.y = v[9:12]
    o, w, a = msg.pose.orientation, msg.velocity.angular, msg.acceleration.angular
    o.x, o.y, o.z, o.w = v[12:16]
    w.x, w.y, w.z = v[16:19]
    a.x, a.y, a.z = v[19:22]
    return msg


def decoded(msg: ReferencePoint) -> PlanePoint:
    """The readable reference: the decoded message's fields."""
    return PlanePoint(stamp_ns(msg.header.stamp), *plane_vectors(msg), msg.s, msg.s_dot, msg.s_ddot)


def same(a: PlanePoint, b: PlanePoint) -> bool:
    return a.t_ns == b.t_ns and all(np.array_equal(x, y) for x, y in zip(a[1:], b[1:], strict=True))


@pytest.mark.parametrize('frame_id', ['', 'w', 'world', 'map_', 'a_longer_frame_name'])  # every alignment case
def test_plane_point_reads_the_values_rclpy_decodes(frame_id):
    for name in ('', 'T2_right_to_left', 'measured'):
        msg = random_point(frame_id, name)
        assert same(plane_point(serialize_message(msg)), decoded(msg))


def big_endian(msg: ReferencePoint) -> bytes:
    """The CDR_BE encoding of ``msg`` (rclpy writes little endian), by rosbags' serialiser."""
    store = suite_typestore()
    return bytes(store.serialize_cdr(to_bag_message(store, msg), REFERENCE_POINT, little_endian=False))


def test_plane_point_reads_big_endian_and_leaves_other_encodings_to_rclpy():
    msg = random_point('world', 'T2')
    assert same(plane_point(big_endian(msg)), decoded(msg))
    raw = serialize_message(msg)
    with pytest.raises(Exception, match=r'failed to deserialize ROS message'):  # not CDR: rclpy's own error
        plane_point(b'\x00\x07' + raw[2:40])


def test_point_msg_has_the_bytes_of_one_built_from_the_standard_sub_messages():
    """point_msg writes into the message's own sub-messages; the bytes are those of one assembled
    from Pose / Vector3 built apart (the former construction)."""
    q, qd, qdd = RNG.normal(size=(3, 2))
    t_ns, s = 1_500_000_000, (0.25, 0.5, -1.0)
    assembled = ReferencePoint(header=header(t_ns), pose=pose((q[0], 0.0, q[1])), trajectory='T2', s=s[0],
                               s_dot=s[1], s_ddot=s[2])
    assembled.velocity.linear = vector3((qd[0], 0.0, qd[1]))
    assembled.acceleration.linear = vector3((qdd[0], 0.0, qdd[1]))
    assert serialize_message(point_msg(t_ns, q, qd, qdd, 'T2', s)) == serialize_message(assembled)

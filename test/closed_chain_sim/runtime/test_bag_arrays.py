"""messages_by_stamp: stamped messages keyed by their header stamp, stamp-less ones left off the grid."""

from __future__ import annotations

from pathlib import Path

from std_msgs.msg import String

from closed_chain_sim.runtime.bags.bag_arrays import messages_by_stamp
from closed_chain_sim.runtime.bags.bag_writer import BagWriter
from closed_chain_sim.runtime.wire.messages import vector3_stamped


def test_messages_keyed_by_header_stamp_and_stampless_left_out(tmp_path: Path) -> None:
    w = BagWriter(tmp_path / 'bag')
    w.add_topic('/error', 'geometry_msgs/msg/Vector3Stamped')
    w.add_topic('/robot_description', 'std_msgs/msg/String')
    w.write('/robot_description', String(data='<robot/>'), 0)
    # receive time (the bag's t) differs from the header stamp: the header stamp is the key
    w.write('/error', vector3_stamped(5_000, (1.0, 0.0, 0.0)), 7_000)
    w.write('/error', vector3_stamped(9_000, (2.0, 0.0, 0.0)), 8_000)
    w.write('/error', vector3_stamped(9_000, (3.0, 0.0, 0.0)), 9_500)  # same stamp: the later one wins
    w.close()
    per_topic = messages_by_stamp(tmp_path / 'bag', ['/error', '/robot_description'])
    assert per_topic['/robot_description'] == {}
    assert sorted(per_topic['/error']) == [5_000, 9_000]
    assert per_topic['/error'][5_000].vector.x == 1.0
    assert per_topic['/error'][9_000].vector.x == 3.0

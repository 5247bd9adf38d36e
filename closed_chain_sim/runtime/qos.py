"""QoS of the simulation graph and its record in the bag's metadata."""

from __future__ import annotations

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

# Reliable, deep and transient-local: a subscriber that matches late (discovery is not instant,
# above all across processes) still receives every sample, so nothing is lost at start-up.
GRAPH_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

_INFINITE = QosTime(sec=2147483647, nsec=4294967295)


def bag_qos(profile: QoSProfile = GRAPH_QOS) -> Qos:
    """The rosbags ``Qos`` record of an rclpy profile (written to ``metadata.yaml``)."""
    return Qos(
        history=QosHistory(int(profile.history)),
        depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=_INFINITE,
        lifespan=_INFINITE,
        liveliness=QosLiveliness(int(profile.liveliness) or 1),
        liveliness_lease_duration=_INFINITE,
        avoid_ros_namespace_conventions=False,
    )


__all__ = ['GRAPH_QOS', 'bag_qos']

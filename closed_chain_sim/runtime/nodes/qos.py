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

# Publishers: reliable, deep and transient-local. A subscriber that matches late (discovery is not
# instant, above all across processes) still receives every sample if it asks for transient-local,
# and a volatile or best-effort subscriber (any standard tool) matches too.
GRAPH_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

# Inputs of the robot nodes: reliable + volatile matches the suite's publishers and default-QoS ones
# (``QoSProfile(depth=10)``, ``ros2 topic pub``). A reliable subscription never matches a best-effort
# publisher (DDS request/offer rules), so best-effort data publishers are not accepted on inputs.
INPUT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

# /clock of the robot nodes: best effort + volatile matches every clock publisher: the suite's
# reliable clock and the best-effort clock of simulators and ``ros2 bag play --clock``
# (``qos_profile_sensor_data``). docs/decisions/runtime-qos.md measures that nothing is lost.
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE,
)


def input_qos(transient_local: bool) -> QoSProfile:
    """QoS of a node's input subscriptions: :data:`INPUT_QOS`, or :data:`GRAPH_QOS` when the node
    must also receive what was published before it matched (the runner's ``--processes`` mode)."""
    return GRAPH_QOS if transient_local else INPUT_QOS


def clock_qos(transient_local: bool) -> QoSProfile:
    """QoS of a node's ``/clock`` subscription: :data:`CLOCK_QOS`, or :data:`GRAPH_QOS` (see
    :func:`input_qos`)."""
    return GRAPH_QOS if transient_local else CLOCK_QOS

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


__all__ = ['CLOCK_QOS', 'GRAPH_QOS', 'INPUT_QOS', 'bag_qos', 'clock_qos', 'input_qos']

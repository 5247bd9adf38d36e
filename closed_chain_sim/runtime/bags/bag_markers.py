"""Read the recorded ``visualization_msgs/MarkerArray`` of a bag as plain arrays, a few frames only.

The animations (:mod:`closed_chain_sim.visuals.animation`) draw what the run's visuals node drew,
from the bag alone. Only the selected ticks are deserialised (rosbags, no rclpy conversion), so
a 40 s walk of 4001 ticks is read in well under a second.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray
from rosbags.highlevel import AnyReader

from closed_chain_sim.core.types import F64


class MarkerData(NamedTuple):
    """One marker as arrays (world frame)."""

    kind: int  # visualization_msgs/Marker type (LINE_LIST = 5, SPHERE_LIST = 7, ...)
    points: F64  # (K, 3)
    colors: F64 | None  # (K, 4) per-vertex colours, or None
    rgba: F64  # (4,)
    scale: F64  # (3,)
    position: F64  # (3,) pose position
    quat: F64  # (4,) pose orientation (x, y, z, w)
    text: str


class MarkerFrames(NamedTuple):
    """The selected ticks of a markers topic."""

    t_ns: NDArray[np.int64]  # (F,) stamps of the frames
    frames: list[dict[str, MarkerData]]  # per frame: 'ns' or 'ns/id' -> marker, as sent at that tick
    static: dict[str, MarkerData]  # every marker of the first message (the path, the surface, ...)
    duration_ns: int  # stamp of the last message


def _marker(m: Any) -> MarkerData:
    pts = np.array([[p.x, p.y, p.z] for p in m.points], dtype=np.float64).reshape(-1, 3)
    colors = np.array([[c.r, c.g, c.b, c.a] for c in m.colors], dtype=np.float64) if len(m.colors) else None
    pos, q = m.pose.position, m.pose.orientation
    return MarkerData(int(m.type), pts, colors, np.array([m.color.r, m.color.g, m.color.b, m.color.a]),
                      np.array([m.scale.x, m.scale.y, m.scale.z]), np.array([pos.x, pos.y, pos.z]),
                      np.array([q.x, q.y, q.z, q.w]), str(m.text))


def _key(m: Any) -> str:
    return m.ns if m.id == 0 else f'{m.ns}/{m.id}'


def read_marker_frames(bag_dir: Path | str, topic: str, max_frames: int) -> MarkerFrames:
    """At most ``max_frames`` evenly spaced messages of ``topic`` (first and last included).

    Raises:
        ValueError: the bag has no ``topic`` messages (the topics it has are listed).
        FileNotFoundError, rosbags errors: ``bag_dir`` is not a readable bag (not converted).
    """
    with AnyReader([Path(bag_dir)]) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        if not conns:
            msg = f'{bag_dir}: no {topic} messages (topics: {sorted({c.topic for c in reader.connections})})'
            raise ValueError(msg)
        raw = [(t_ns, data) for _, t_ns, data in reader.messages(connections=conns)]
        if not raw:
            msg = f'{bag_dir}: no {topic} messages'
            raise ValueError(msg)
        typename = conns[0].msgtype
        pick = np.unique(np.linspace(0, len(raw) - 1, max(1, min(max_frames, len(raw)))).round().astype(int))
        first: Any = reader.deserialize(raw[0][1], typename)
        picked: list[Any] = [reader.deserialize(raw[k][1], typename) for k in pick]
        frames = [{_key(m): _marker(m) for m in msg.markers} for msg in picked]
    return MarkerFrames(np.array([raw[k][0] for k in pick], dtype=np.int64), frames,
                        {_key(m): _marker(m) for m in first.markers}, int(raw[-1][0]))

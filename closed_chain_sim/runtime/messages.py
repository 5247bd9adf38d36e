"""Build the graph's standard messages from core arrays (one place for frames and stamps)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from geometry_msgs.msg import Point, PoseStamped, Quaternion, Vector3, Vector3Stamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from .ticks import stamp

WORLD_FRAME = 'world'


def header(t_ns: int, frame_id: str = WORLD_FRAME) -> Header:
    """Header at sim time ``t_ns`` in ``frame_id``."""
    return Header(stamp=stamp(t_ns), frame_id=frame_id)


def joint_state(t_ns: int, names: Sequence[str], position: Sequence[float] | None = None,
                velocity: Sequence[float] | None = None,
                effort: Sequence[float] | None = None) -> JointState:
    """``sensor_msgs/JointState`` with parallel arrays (omitted arrays stay empty)."""
    def floats(values: Sequence[float] | None) -> list[float]:
        return [] if values is None else [float(v) for v in np.asarray(values).ravel()]

    return JointState(header=header(t_ns, ''), name=list(names), position=floats(position),
                      velocity=floats(velocity), effort=floats(effort))


def vector3(xyz: Sequence[float]) -> Vector3:
    """``geometry_msgs/Vector3`` of three floats."""
    x, y, z = (float(v) for v in xyz)
    return Vector3(x=x, y=y, z=z)


def pose_stamped(t_ns: int, xyz: Sequence[float], quat_xyzw: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
                 frame_id: str = WORLD_FRAME) -> PoseStamped:
    """``geometry_msgs/PoseStamped`` of a position and a unit quaternion (x, y, z, w)."""
    msg = PoseStamped(header=header(t_ns, frame_id))
    x, y, z = (float(v) for v in xyz)
    msg.pose.position = Point(x=x, y=y, z=z)
    qx, qy, qz, qw = (float(v) for v in quat_xyzw)
    msg.pose.orientation = Quaternion(x=qx, y=qy, z=qz, w=qw)
    return msg


def vector3_stamped(t_ns: int, xyz: Sequence[float], frame_id: str = WORLD_FRAME) -> Vector3Stamped:
    """``geometry_msgs/Vector3Stamped``."""
    return Vector3Stamped(header=header(t_ns, frame_id), vector=vector3(xyz))

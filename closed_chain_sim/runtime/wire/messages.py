"""Build the graph's messages from core arrays (one place for frames, stamps and array fields).

Numeric sequence fields (``float64[]``) are filled with ``array.array`` built from the numpy
bytes (:func:`float64_seq`): rclpy stores such fields as ``array.array`` and copies one in C, where
a list or a numpy array would be converted element by element in Python. The values, and so the
CDR bytes on the wire and in the bags, are the same.
"""

from __future__ import annotations

import array
from collections.abc import Sequence
from typing import Any

import numpy as np
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion, Vector3, Vector3Stamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from ..clock.ticks import stamp

WORLD_FRAME = 'world'
IDENTITY_XYZW = (0.0, 0.0, 0.0, 1.0)


def header(t_ns: int, frame_id: str = WORLD_FRAME) -> Header:
    """Header at sim time ``t_ns`` in ``frame_id``."""
    return Header(stamp=stamp(t_ns), frame_id=frame_id)


def float64_seq(values: Any) -> array.array[float]:
    """A ``float64[]`` field value of any array-like (flattened in C order), without a Python loop."""
    return array.array('d', np.asarray(values, dtype=np.float64).tobytes())


def float64_array(field: Any, shape: tuple[int, ...] = (-1,)) -> np.ndarray:
    """A received ``float64[]`` field as a numpy array of ``shape`` (a copy: the message may be reused)."""
    return np.array(field, dtype=np.float64).reshape(shape)


def joint_state(t_ns: int, names: Sequence[str], position: Any = None, velocity: Any = None,
                effort: Any = None) -> JointState:
    """``sensor_msgs/JointState`` with parallel arrays (omitted arrays stay empty)."""
    def floats(values: Any) -> array.array[float]:
        return array.array('d') if values is None else float64_seq(values)

    return JointState(header=header(t_ns, ''), name=list(names), position=floats(position),
                      velocity=floats(velocity), effort=floats(effort))


def vector3(xyz: Sequence[float]) -> Vector3:
    """``geometry_msgs/Vector3`` of three floats."""
    x, y, z = (float(v) for v in xyz)
    return Vector3(x=x, y=y, z=z)


def pose(xyz: Sequence[float], quat_xyzw: Sequence[float] = IDENTITY_XYZW) -> Pose:
    """``geometry_msgs/Pose`` of a position and a unit quaternion (x, y, z, w)."""
    x, y, z = (float(v) for v in xyz)
    qx, qy, qz, qw = (float(v) for v in quat_xyzw)
    return Pose(position=Point(x=x, y=y, z=z), orientation=Quaternion(x=qx, y=qy, z=qz, w=qw))


def pose_stamped(t_ns: int, xyz: Sequence[float], quat_xyzw: Sequence[float] = IDENTITY_XYZW,
                 frame_id: str = WORLD_FRAME) -> PoseStamped:
    """``geometry_msgs/PoseStamped`` of a position and a unit quaternion (x, y, z, w)."""
    return PoseStamped(header=header(t_ns, frame_id), pose=pose(xyz, quat_xyzw))


def vector3_stamped(t_ns: int, xyz: Sequence[float], frame_id: str = WORLD_FRAME) -> Vector3Stamped:
    """``geometry_msgs/Vector3Stamped``."""
    return Vector3Stamped(header=header(t_ns, frame_id), vector=vector3(xyz))

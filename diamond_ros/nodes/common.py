"""Parameters and conversions shared by the diamond nodes (the thesis plane -> REP-103 world).

The thesis works in its (x, y) plane with y up; the world frame is x forward, z up, so the
mechanism lies in the world x-z plane: thesis (x, y) -> world (x, 0, y)
(docs/decisions/runtime-diamond-plane-in-world-xz.md).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from functools import cache
from typing import NamedTuple

import numpy as np
from rclpy.serialization import deserialize_message

from closed_chain_sim.core.types import F64
from closed_chain_sim.runtime.clock.ticks import stamp_ns
from closed_chain_sim.runtime.wire.cdr_reader import CdrReader, cdr_reader
from closed_chain_sim.runtime.wire.messages import header
from closed_chain_sim.runtime.wire.typestore import suite_typestore
from closed_chain_sim.spec.param import ParamValues
from closed_chain_sim_msgs.msg import ReferencePoint
from diamond_ros import specs
from diamond_ros.core import (
    APPENDIX_B,
    DiamondParams,
    SemiEllipse,
    semi_ellipse,
    trajectory_set,
    validate_trajectory,
)

#: a point of the thesis plane (x, y): an array or a pair of floats
Vec2 = F64 | Sequence[float]

REFERENCE_POINT = 'closed_chain_sim_msgs/msg/ReferencePoint'


def robot_params(values: ParamValues) -> DiamondParams:
    """The robot description with the node's overrides (validated by DiamondParams)."""
    return replace(APPENDIX_B, inertia_about=values[specs.INERTIA_ABOUT], payload_mass=values[specs.PAYLOAD_MASS])


def reference_trajectory(values: ParamValues, p: DiamondParams) -> SemiEllipse:
    """The semi-ellipse named by the node parameters, checked against the workspace.

    Raises:
        ParameterError: unknown set.
        UnreachableError, SingularityError: the trajectory leaves the workspace (time named).
    """
    tset = replace(trajectory_set(values[specs.TRAJECTORY_SET]), T=values[specs.DURATION])
    traj = semi_ellipse(tset, values[specs.DIRECTION])
    validate_trajectory(p, traj)
    return traj


def to_world(q: Vec2) -> tuple[float, float, float]:
    """Thesis plane (x, y) -> world (x, 0, y) [m]."""
    return float(q[0]), 0.0, float(q[1])


def point_msg(t_ns: int, q: Vec2, qd: Vec2, qdd: Vec2, name: str, s: tuple[float, float, float] = (0.0, 0.0, 0.0)
              ) -> ReferencePoint:
    """A full point (pose, velocity, acceleration) of the tool in the world frame (identity orientation).

    The three vectors are written into the message's own sub-messages (no Pose, Point or Vector3
    built and copied in: 40 % less time, the same bytes).
    """
    msg = ReferencePoint(header=header(t_ns), trajectory=name, s=float(s[0]), s_dot=float(s[1]), s_ddot=float(s[2]))
    for vec, value in ((msg.pose.position, q), (msg.velocity.linear, qd), (msg.acceleration.linear, qdd)):
        vec.x, vec.z = float(value[0]), float(value[1])  # thesis (x, y) -> world (x, 0, y)
    return msg


def plane_vectors(msg: ReferencePoint) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q̇, q̈ in the thesis plane from a world-frame point (world x-z -> thesis (x, y))."""
    return (np.array([msg.pose.position.x, msg.pose.position.z]),
            np.array([msg.velocity.linear.x, msg.velocity.linear.z]),
            np.array([msg.acceleration.linear.x, msg.acceleration.linear.z]))


class PlanePoint(NamedTuple):
    """A received ``ReferencePoint`` in the thesis plane: stamp, q, q̇, q̈ and the path parameter."""

    t_ns: int          # header stamp [ns]
    q: np.ndarray      # (2,) [m]
    qd: np.ndarray     # (2,) [m/s]
    qdd: np.ndarray    # (2,) [m/s²]
    s: float           # s, ṡ, s̈ of the time scaling
    s_dot: float
    s_ddot: float


#: the fields of a ReferencePoint a diamond node reads (the thesis plane is the world x-z plane)
POINT_FIELDS = ('header.stamp.sec', 'header.stamp.nanosec', 'pose.position.x', 'pose.position.z',
                'velocity.linear.x', 'velocity.linear.z', 'acceleration.linear.x', 'acceleration.linear.z',
                's', 's_dot', 's_ddot')


@cache
def _point_reader() -> CdrReader:
    return cdr_reader(suite_typestore(), REFERENCE_POINT, POINT_FIELDS)


def plane_point(data: bytes) -> PlanePoint:
    """The :class:`PlanePoint` of a ``ReferencePoint`` given as serialized CDR bytes (a raw subscription).

    :data:`POINT_FIELDS` are read in place by a :class:`~closed_chain_sim.runtime.cdr_reader.CdrReader`
    (the offsets from the type store's definition of the message): the same values as the decoded
    message's fields, world x-z -> thesis (x, y) as :func:`plane_vectors`, without the 12 Python
    objects of rclpy's decoding, for each of the four ReferencePoint subscriptions of a
    closed-loop tick (docs/decisions/runtime-wire-type-store.md).  Bytes that are not plain CDR are
    decoded by rclpy (which names what is wrong with them).
    """
    try:
        sec, nanosec, x, z, vx, vz, ax, az, s, s_dot, s_ddot = _point_reader()(data)  # type: ignore[misc]
    except ValueError:
        msg = deserialize_message(data, ReferencePoint)
        return PlanePoint(stamp_ns(msg.header.stamp), *plane_vectors(msg), msg.s, msg.s_dot, msg.s_ddot)
    return PlanePoint(sec * 1_000_000_000 + nanosec, np.array((x, z)), np.array((vx, vz)), np.array((ax, az)),
                      s, s_dot, s_ddot)

"""Parameters and conversions shared by the diamond nodes (the thesis plane -> REP-103 world).

The thesis works in its (x, y) plane with y up; the world frame is x forward, z up, so the
mechanism lies in the world x-z plane: thesis (x, y) -> world (x, 0, y)
(docs/decisions/runtime-diamond-plane-in-world-xz.md).
"""

from __future__ import annotations

import struct
from dataclasses import replace
from typing import Any, NamedTuple

import numpy as np
from rclpy.serialization import deserialize_message

from closed_chain_sim.runtime.messages import header
from closed_chain_sim.runtime.sim_node import ParamSpec
from closed_chain_sim.runtime.ticks import stamp_ns
from closed_chain_sim_msgs.msg import ReferencePoint
from diamond_ros.core import (
    APPENDIX_B,
    DIRECTIONS,
    DiamondParams,
    SemiEllipse,
    semi_ellipse,
    trajectory_set,
    validate_trajectory,
)

ROBOT_PARAMS = (
    ParamSpec('inertia_about', 'cg',
              "Tabulated inertias about the CG (thesis) or the pivot (docs/decisions/diamond-inertia-about.md)",
              choices=('cg', 'pivot')),
    ParamSpec('payload_mass', 0.0, 'Payload held at the tool (docs/decisions/diamond-payload-and-external-force.md)',
              unit='kg', ge=0.0),
)
TRAJECTORY_PARAMS = (
    ParamSpec('trajectory_set', 'T2', "Semi-ellipse parameter set: 'T1' (thesis-literal) or 'T2'"),
    ParamSpec('direction', 'right_to_left', "Traversal: case 1 (right_to_left) or case 2 (left_to_right)",
              choices=DIRECTIONS),
    ParamSpec('duration', 3.0, 'Traversal time T', unit='s', gt=0.0),
)


def robot_params(values: dict[str, Any]) -> DiamondParams:
    """The robot description with the node's overrides (validated by DiamondParams)."""
    return replace(APPENDIX_B, inertia_about=values['inertia_about'], payload_mass=values['payload_mass'])


def reference_trajectory(values: dict[str, Any], p: DiamondParams) -> SemiEllipse:
    """The semi-ellipse named by the node parameters, checked against the workspace.

    Raises:
        ParameterError: unknown set.
        UnreachableError, SingularityError: the trajectory leaves the workspace (time named).
    """
    traj = semi_ellipse(replace(trajectory_set(values['trajectory_set']), T=values['duration']), values['direction'])
    validate_trajectory(p, traj)
    return traj


def to_world(q: Any) -> tuple[float, float, float]:
    """Thesis plane (x, y) -> world (x, 0, y) [m]."""
    return float(q[0]), 0.0, float(q[1])


def point_msg(t_ns: int, q: Any, qd: Any, qdd: Any, name: str, s: tuple[float, float, float] = (0.0, 0.0, 0.0)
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


# CDR of a ReferencePoint (XCDR1, as rmw delivers it): 4 bytes encapsulation (byte 1: 0 big, 1 little
# endian), then, from payload offset 0: stamp (int32 sec, uint32 nanosec), frame_id (uint32 length
# with the NUL, the characters), then 22 float64 aligned to 8: pose (position x y z, orientation
# x y z w), velocity (linear, angular), acceleration (linear, angular), s, s_dot, s_ddot; then the
# trajectory name.
_HEAD = {1: struct.Struct('<iII'), 0: struct.Struct('>iII')}
_DOUBLES = {1: struct.Struct('<22d'), 0: struct.Struct('>22d')}
_X, _Z, _VX, _VZ, _AX, _AZ, _S = 0, 2, 7, 9, 13, 15, 19  # indices in the 22 float64


def plane_point(data: bytes) -> PlanePoint:
    """The :class:`PlanePoint` of a ``ReferencePoint`` given as serialized CDR bytes (a raw subscription).

    The stamp and the 22 float64 are read in place (the same values as the decoded message's fields,
    world x-z -> thesis (x, y) as :func:`plane_vectors`): ~1 µs against ~33 µs for rclpy's decoding
    into 12 Python message objects, for each of the four ReferencePoint subscriptions of a closed-loop
    tick (docs/decisions/speed-diamond-message-reading.md). Any other encapsulation is decoded by rclpy.
    """
    little = data[1] if len(data) >= 4 and data[0] == 0 else -1
    if little in _HEAD:
        try:
            sec, nanosec, n = _HEAD[little].unpack_from(data, 4)
            v = _DOUBLES[little].unpack_from(data, 4 + ((12 + n + 7) & ~7))
        except struct.error:
            pass  # truncated: rclpy's decoding names the problem
        else:
            return PlanePoint(sec * 1_000_000_000 + nanosec, np.array((v[_X], v[_Z])), np.array((v[_VX], v[_VZ])),
                              np.array((v[_AX], v[_AZ])), v[_S], v[_S + 1], v[_S + 2])
    msg = deserialize_message(data, ReferencePoint)
    return PlanePoint(stamp_ns(msg.header.stamp), *plane_vectors(msg), msg.s, msg.s_dot, msg.s_ddot)

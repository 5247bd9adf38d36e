"""Parameters and conversions shared by the diamond nodes (the thesis plane -> REP-103 world).

The thesis works in its (x, y) plane with y up; the world frame is x forward, z up, so the
mechanism lies in the world x-z plane: thesis (x, y) -> world (x, 0, y) (docs/decisions.md).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from closed_chain_sim.runtime.messages import header, pose, vector3
from closed_chain_sim.runtime.sim_node import ParamSpec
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
    ParamSpec('inertia_about', 'cg', "Tabulated inertias about the CG (thesis) or the pivot (docs/decisions.md §2.2)",
              choices=('cg', 'pivot')),
    ParamSpec('payload_mass', 0.0, 'Payload held at the tool (docs/decisions.md §3.9)', unit='kg', ge=0.0),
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
    """A full point (pose, velocity, acceleration) of the tool in the world frame."""
    msg = ReferencePoint(header=header(t_ns), pose=pose(to_world(q)), trajectory=name, s=float(s[0]),
                         s_dot=float(s[1]), s_ddot=float(s[2]))
    msg.velocity.linear = vector3(to_world(qd))
    msg.acceleration.linear = vector3(to_world(qdd))
    return msg


def plane_vectors(msg: ReferencePoint) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q̇, q̈ in the thesis plane from a world-frame point (world x-z -> thesis (x, y))."""
    return (np.array([msg.pose.position.x, msg.pose.position.z]),
            np.array([msg.velocity.linear.x, msg.velocity.linear.z]),
            np.array([msg.acceleration.linear.x, msg.acceleration.linear.z]))

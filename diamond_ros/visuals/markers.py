"""What the diamond's 3D markers and animation draw, as world-frame arrays (numpy only).

Points of every link come from the core's :func:`~diamond_ros.core.joint_points` (thesis §2.1 loop
closure), mapped from the thesis plane to the world x–z plane (docs/decisions/runtime-diamond-plane-in-world-xz.md).
Batch form:
θ (..., 4) gives segments (..., S, 2, 3) per drawing group and points (..., K, 3).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite, check_shape
from diamond_ros.core import DiamondIK, DiamondParams, joint_points

__all__ = ['JOINTS', 'SEGMENTS', 'DiamondScene', 'diamond_scene', 'plane_to_world', 'torque_arrows']

SEGMENTS: dict[str, tuple[tuple[str, str], ...]] = {
    'base': (('O2', 'O4'), ('O2', 'O9')),
    'actuated': (('O2', 'E_L'), ('O4', 'E_R')),                          # bars 2, 4
    'passive': (('E_L', 'P3'), ('E_R', 'P5')),                           # bars 3, 5
    'auxiliary': (('O9', 'E9'), ('E7', 'P7'), ('E_L', 'E9'), ('E_L', 'E7'), ('E9', 'E7')),  # bars 9, 7, body 8
    'effector': (('P3', 'P5'), ('P3', 'P7'), ('P6', 'tool')),            # body 6
}
"""Drawing groups (one colour each) and their segments between :func:`joint_points` keys."""
JOINTS = ('O2', 'O4', 'O9', 'E_L', 'E_R', 'E9', 'E7', 'P3', 'P5', 'P7')
"""Pivots drawn as spheres."""
_POINTS = ('O2', 'O4', 'E_L', 'E_R', 'P3', 'P5', 'P6', 'tool', 'O9', 'E9', 'E7', 'P7')  # joint_points keys
_AT = {name: i for i, name in enumerate(_POINTS)}
_SEGMENT_AT = {group: np.array([[_AT[a], _AT[b]] for a, b in pairs]) for group, pairs in SEGMENTS.items()}
_JOINT_AT = np.array([_AT[k] for k in JOINTS])
_ACTUATED_AT = np.array([[_AT['O2'], _AT['E_L']], [_AT['O4'], _AT['E_R']]])


class DiamondScene(NamedTuple):
    """One configuration (or N) in world coordinates [m]."""

    segments: dict[str, F64]  # group -> (..., S, 2, 3)
    joints: F64  # (..., len(JOINTS), 3)
    actuated: F64  # (..., 2, 2, 3) bars 2 and 4 as (pivot, elbow): O2 → E_L, O4 → E_R
    tool: F64  # (..., 3)


def plane_to_world(q: ArrayLike) -> F64:
    """Thesis plane (x, y) (..., 2) -> world (x, 0, y) (..., 3)."""
    q = np.asarray(q, dtype=np.float64)
    out = np.zeros((*q.shape[:-1], 3))
    out[..., 0], out[..., 2] = q[..., 0], q[..., 1]
    return out


def diamond_scene(p: DiamondParams, theta: ArrayLike) -> DiamondScene:
    """Segments, pivots and tool point of configuration(s) θ = (θ2, θ3, θ4, θ5) (..., 4) [rad].

    Raises:
        ShapeError: θ not (..., 4) or not finite.
    """
    theta = as_array(theta, 'theta')
    check_shape(theta, (4,), 'theta')
    check_finite(theta, 'theta')
    empty = np.empty(0)  # joint_points reads only the angles of its DiamondIK
    ik = DiamondIK(theta, empty, empty, empty, empty, empty)
    plane = joint_points(p, ik)
    pts = plane_to_world(np.stack([plane[k] for k in _POINTS], axis=-2))  # (..., 12, 3)
    segments = {group: pts[..., at, :] for group, at in _SEGMENT_AT.items()}  # (..., S, 2, 3)
    return DiamondScene(segments, pts[..., _JOINT_AT, :], pts[..., _ACTUATED_AT, :], pts[..., _AT['tool'], :])


def torque_arrows(scene: DiamondScene, tau: ArrayLike, scale: float) -> F64:
    """(..., 2, 2, 3) arrows (start, end) of τ2, τ4, drawn in the plane at the elbows E_L, E_R.

    Each arrow is the tangential push of its motor: along e⊥(θ) (a positive τ turns the bar
    counter-clockwise in the thesis plane), ``scale`` · τ long [m/(N·m)].
    """
    tau = np.asarray(tau, dtype=np.float64)
    pivot, elbow = scene.actuated[..., 0, :], scene.actuated[..., 1, :]
    d = elbow - pivot
    perp = np.stack([-d[..., 2], np.zeros(d.shape[:-1]), d[..., 0]], axis=-1)  # thesis (x, y) -> (-y, x)
    perp /= np.linalg.norm(perp, axis=-1, keepdims=True)
    return np.stack([elbow, elbow + scale * tau[..., None] * perp], axis=-2)

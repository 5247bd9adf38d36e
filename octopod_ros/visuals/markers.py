"""What the octopod's 3D markers and animation draw, as world-frame arrays (numpy only).

Leg points come from the core FK :func:`~octopod_ros.core.joint_points` (Silva Rico 2009, eqs. 2.9–2.18), module
boxes from the URDF's sizes (:func:`octopod_ros.visuals.urdf.module_box`), the path and the surface
patch from the walk :class:`~octopod_ros.core.Plan`. Batch form: a leading time axis everywhere.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.types import F64
from octopod_ros.core import (
    FOOT,
    HIP,
    J6,
    J9,
    J12,
    J19,
    J21,
    ModuleState,
    OctopodModel,
    OctopodParams,
    Plan,
    as_model,
    joint_points,
)

from .urdf import module_box

__all__ = ['JOINTS', 'SEGMENTS', 'OctopodScene', 'SceneModel', 'force_arrows', 'octopod_scene', 'path_points',
           'scene_model', 'scene_sample', 'surface_patch', 'triangles']

SEGMENTS: dict[str, tuple[tuple[int, int], ...]] = {
    'hip': ((HIP, J6), (J6, J19)),                 # body 3i
    'actuated': ((J6, J9), (J19, J21)),            # bodies 4i, 5i (θ6, θ19 driven)
    'passive': ((J9, J12), (J12, J21), (J21, FOOT)),  # bodies 6i, 7i
}
"""Drawing groups (one colour each) and their segments between JOINT_POINTS indices, every leg."""
JOINTS = (HIP, J6, J19, J9, J12, J21)
"""Joint points drawn as spheres."""


class OctopodScene(NamedTuple):
    """One tick (or N) in world coordinates [m]."""

    segments: dict[str, F64]  # group -> (..., 8 S, 2, 3), leg-major
    joints: F64  # (..., 8 len(JOINTS), 3)
    feet: F64  # (..., 8, 3)
    bodies: F64  # (..., 2, 2, 3) segments module CG -> spherical joint, modules 1 and 2
    box_centres: F64  # (..., 2, 3) world centres of the module boxes
    box_R: F64  # (..., 2, 3, 3) their orientations (= R_cj)
    box_size: F64  # (2, 3) box sizes


class SceneModel(NamedTuple):
    """What :func:`octopod_scene` needs of the robot, built once (:func:`scene_model`)."""

    model: OctopodModel
    box_centres: F64  # (2, 3) module box centres in c1, c2 [m]
    box_size: F64  # (2, 3) box sizes [m]


def scene_model(robot: OctopodModel | OctopodParams) -> SceneModel:
    """The :class:`SceneModel` of a robot (its model and module boxes)."""
    model = as_model(robot)
    centres, sizes = zip(*(module_box(model.params, j) for j in range(2)), strict=True)
    return SceneModel(model, np.array(centres), np.array(sizes))


def octopod_scene(robot: SceneModel | OctopodModel | OctopodParams, modules: ModuleState,
                  theta: ArrayLike) -> OctopodScene:
    """Everything that moves, from module poses (..., 2, 3), (..., 2, 3, 3) and θ (..., 8, 9)
    (``robot``: a :class:`SceneModel`, built once by a caller that draws every tick, or the robot).

    Raises:
        ShapeError: as :func:`~octopod_ros.core.joint_points`.
    """
    scene = robot if isinstance(robot, SceneModel) else scene_model(robot)
    model = scene.model
    pts = joint_points(model, modules, theta)  # (..., 8, 7, 3)
    lead = pts.shape[:-3]
    segments = {group: pts[..., :, list(pairs), :].reshape(*lead, 8 * len(pairs), 2, 3)
                for group, pairs in SEGMENTS.items()}
    x_c, R = np.asarray(modules.x_c, dtype=np.float64), np.asarray(modules.R, dtype=np.float64)
    r_s = x_c + np.einsum('...mij,mj->...mi', R, model.r_s)  # (..., 2, 3) the spherical joint seen from each module
    bodies = np.stack([np.stack([x_c[..., 0, :], r_s[..., 0, :]], -2), np.stack([x_c[..., 1, :], r_s[..., 1, :]], -2)],
                      axis=-3)
    box_centres = x_c + np.einsum('...mij,mj->...mi', R, scene.box_centres)
    return OctopodScene(segments, pts[..., :, list(JOINTS), :].reshape(*lead, 8 * len(JOINTS), 3),
                        pts[..., :, FOOT, :], bodies, box_centres, R, scene.box_size)


def scene_sample(scene: OctopodScene, k: int) -> OctopodScene:
    """Tick ``k`` of a scene with one leading axis."""
    return OctopodScene({group: seg[k] for group, seg in scene.segments.items()}, scene.joints[k], scene.feet[k],
                        scene.bodies[k], scene.box_centres[k], scene.box_R[k], scene.box_size)


def force_arrows(feet: ArrayLike, F07: ArrayLike, scale: float) -> F64:
    """(..., 8, 2, 3) arrows (start, end) of the ground forces F07 at the feet, ``scale`` [m/N]."""
    feet = np.asarray(feet, dtype=np.float64)
    return np.stack([feet, feet + scale * np.asarray(F07, dtype=np.float64)], axis=-2)


def path_points(plan: Plan, max_points: int = 400) -> F64:
    """(K, 3) module-1 CG along the planned walk, at most ``max_points`` (end included) [m]."""
    k = np.unique(np.linspace(0, plan.n - 1, min(plan.n, max_points)).round().astype(int))
    return np.array(plan.x[k, 0])


def surface_patch(plan: Plan, half_width: float = 0.5, along: int = 60, across: int = 9,
                  margin: float = 0.4) -> F64:
    """(along, across, 3) grid on the walking surface: a ribbon ``2 half_width`` wide centred on
    the planned CG path (from module 2's start through module 1's path), extended by ``margin``
    at both ends, projected onto F = 0 [m].

    Works on any surface of the plan (planes, height fields, cylinders): the lateral direction is
    n × t (normal × path tangent) and every grid point is projected with ``Surface.project``.

    Raises:
        ParameterError: a grid point does not project onto the surface (named by ``project``).
    """
    surface = plan.config.surface
    c = np.concatenate([plan.x[:1, 1], path_points(plan, along)])
    t = np.gradient(c, axis=0)
    norms = np.linalg.norm(t, axis=-1, keepdims=True)
    t = np.where(norms > 1e-12, t / np.maximum(norms, 1e-300), np.array([1.0, 0.0, 0.0]))
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(c, axis=0), axis=-1))])
    u = np.linspace(-margin, s[-1] + margin, along)
    centre = np.stack([np.interp(u, s, c[:, i]) for i in range(3)], axis=-1)
    tangent = np.stack([np.interp(u, s, t[:, i]) for i in range(3)], axis=-1)
    # outside the path, extend straight along the end tangents
    centre = centre + np.where(u < 0.0, u, np.where(u > s[-1], u - s[-1], 0.0))[:, None] * tangent
    n = surface.normal(surface.project(centre))  # type: ignore[union-attr]
    lateral = np.cross(n, tangent)
    lateral /= np.linalg.norm(lateral, axis=-1, keepdims=True)
    w = np.linspace(-half_width, half_width, across)
    grid = centre[:, None, :] + w[None, :, None] * lateral[:, None, :]
    return surface.project(grid)  # type: ignore[union-attr]


def triangles(grid: ArrayLike) -> F64:
    """(2 (A−1)(B−1) · 3, 3) TRIANGLE_LIST vertices of an (A, B, 3) grid."""
    g = np.asarray(grid, dtype=np.float64)
    a, b, c, d = g[:-1, :-1], g[1:, :-1], g[1:, 1:], g[:-1, 1:]
    return np.stack([a, b, c, a, c, d], axis=-2).reshape(-1, 3)

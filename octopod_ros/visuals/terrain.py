"""The ground drawn: the plant's ground (plane, sphere, height field with its bumps) as world-frame
geometry for the markers, the URDF and the video (numpy only).

* :func:`ground_patch`: an (A, B, 3) grid on the ground the plant stands on, a ribbon along the
  planned path like :func:`~octopod_ros.visuals.markers.surface_patch` (which draws the plan's
  smooth surface) but with the unmodelled bumps and sampled finely enough to show them (a quarter
  wavelength); its :func:`~octopod_ros.visuals.markers.triangles` are a TRIANGLE_LIST marker;
* :func:`ground_mesh`: vertices and triangles of the ground over a rectangle (height fields: the
  exact surface at the grid's vertices, bumps included);
* :func:`ground_urdf`, :func:`write_ground_urdf`: a one-link URDF of the ground (a box for a plane,
  a sphere, a binary STL mesh for a height field) for tools that load the world beside the robot.

The drawn ground is the *intended* one, the feet's tips touch it (the plant's geoms are lowered by
the foot radius, an offset no picture shows).
"""

from __future__ import annotations

import math
import struct
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from closed_chain_sim.core.types import F64
from octopod_ros.core import Plan
from octopod_ros.core.planning.surface_forms import Region
from octopod_ros.core.plant import Ground, GroundHeightField, GroundPlane, GroundSphere

from .markers import surface_patch

__all__ = ['GROUND_RGBA', 'ground_mesh', 'ground_patch', 'ground_urdf', 'write_ground_urdf', 'write_stl']

GROUND_RGBA = (0.55, 0.50, 0.42, 1.0)


def _lift(ground: Ground, xyz: F64) -> F64:
    """Points moved onto the ground: vertically onto a height field, along the normal otherwise."""
    if isinstance(ground, GroundHeightField):
        out = xyz.copy()
        out[..., 2] = ground.surface_height(xyz[..., :2])
        return out
    return xyz - ground.height(xyz)[..., None] * ground.normal_at(xyz)


def ground_patch(ground: Ground, plan: Plan, half_width: float = 0.5, margin: float = 0.4) -> F64:
    """(A, B, 3) grid on the plant's ground along the planned path [m] (module docstring).

    The spacing is at most 7.5 cm along and across, and a quarter of the bumps' wavelength on rough
    ground, so that the bumps show.
    """
    step = 0.075
    if isinstance(ground, GroundHeightField) and ground.bumps is not None:
        step = min(step, ground.bumps.roughness.wavelength / 4.0)
    path = np.concatenate([plan.x[:1, 1], plan.x[:, 0]])  # surface_patch's ribbon: from module 2's start
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=-1).sum()) + 2 * margin
    along = max(2, math.ceil(length / step) + 1)
    across = max(2, math.ceil(2 * half_width / step) + 1)
    return _lift(ground, surface_patch(plan, half_width, along, across, margin))


def ground_mesh(ground: Ground, region: Region, spacing: float = 0.05) -> tuple[F64, np.ndarray]:
    """Vertices (V, 3) and triangles (T, 3) (counter-clockwise seen from above) of the ground over
    ``region`` at ``spacing`` [m]: planes and spheres through the grid's points moved onto them
    (a sphere's cap over the region), height fields at their exact surface with the bumps."""
    lx, ly = region.size
    nx, ny = max(2, math.ceil(lx / spacing) + 1), max(2, math.ceil(ly / spacing) + 1)
    X, Y = np.meshgrid(np.linspace(region.x_min, region.x_max, nx), np.linspace(region.y_min, region.y_max, ny))
    flat = np.stack([X, Y, np.zeros_like(X)], axis=-1)
    if isinstance(ground, GroundSphere):  # the cap's point above each (x, y), on the side of the walk
        dz2 = ground.radius**2 - (X - ground.centre[0]) ** 2 - (Y - ground.centre[1]) ** 2
        flat[..., 2] = ground.centre[2] + np.sqrt(np.clip(dz2, 0.0, None))
        vertices = flat
    elif isinstance(ground, GroundPlane):
        n = ground.normal
        flat[..., 2] = (ground.offset - n[0] * X - n[1] * Y) / n[2]
        vertices = flat
    else:
        vertices = _lift(ground, flat)
    idx = np.arange(nx * ny).reshape(ny, nx)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, 1:], idx[1:, :-1]
    faces = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=-2).reshape(-1, 3)
    return vertices.reshape(-1, 3), faces


def write_stl(path: Path | str, vertices: F64, faces: np.ndarray) -> Path:
    """Write a binary STL of a triangle mesh (facet normals from the vertex order) [m]."""
    path = Path(path)
    tri = vertices[faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-300)
    record = np.zeros(len(faces), dtype=[('n', '<f4', 3), ('v', '<f4', (3, 3)), ('attr', '<u2')])
    record['n'], record['v'] = normals, tri
    with path.open('wb') as f:
        f.write(b'closed_chain_sim ground'.ljust(80, b' '))
        f.write(struct.pack('<I', len(faces)))
        f.write(record.tobytes())
    return path


def ground_urdf(ground: Ground, mesh_filename: str = 'ground.stl') -> str:
    """A URDF with one fixed link ``ground`` drawing the ground: a 6 m × 6 m × 1 cm box for a plane
    (its top on the plane), a sphere, or the mesh ``mesh_filename`` (:func:`write_ground_urdf`)."""
    robot = ET.Element('robot', name='ground')
    material = ET.SubElement(robot, 'material', name='ground')
    ET.SubElement(material, 'color', rgba=' '.join(repr(float(c)) for c in GROUND_RGBA))
    link = ET.SubElement(robot, 'link', name='ground')
    visual = ET.SubElement(link, 'visual')
    geometry = ET.Element('geometry')
    if isinstance(ground, GroundPlane):
        n = ground.normal
        pitch, roll = math.atan2(n[0], n[2]), -math.asin(float(np.clip(n[1], -1.0, 1.0)))
        centre = ground.origin - 0.005 * n
        ET.SubElement(visual, 'origin', xyz=' '.join(repr(float(c)) for c in centre), rpy=f'{roll!r} {pitch!r} 0.0')
        ET.SubElement(geometry, 'box', size='6.0 6.0 0.01')
    elif isinstance(ground, GroundSphere):
        ET.SubElement(visual, 'origin', xyz=' '.join(repr(float(c)) for c in ground.centre), rpy='0 0 0')
        ET.SubElement(geometry, 'sphere', radius=repr(float(ground.radius)))
    else:
        ET.SubElement(visual, 'origin', xyz='0 0 0', rpy='0 0 0')
        ET.SubElement(geometry, 'mesh', filename=mesh_filename)
    visual.append(geometry)
    ET.SubElement(visual, 'material', name='ground')
    ET.indent(robot)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(robot, encoding='unicode') + '\n'


def write_ground_urdf(ground: Ground, directory: Path | str, region: Region | None = None,
                      spacing: float = 0.05) -> Path:
    """Write ``ground.urdf`` (and, for a height field, ``ground.stl`` over ``region``, default its
    own) into ``directory``; returns the URDF's path."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    if isinstance(ground, GroundHeightField):
        vertices, faces = ground_mesh(ground, region or ground.region, spacing)
        write_stl(out / 'ground.stl', vertices, faces)
    path = out / 'ground.urdf'
    path.write_text(ground_urdf(ground), encoding='utf-8')
    return path

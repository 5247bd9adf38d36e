"""The ground drawn: the markers' patch lies on the plant's ground (bumps included), the ground
URDF's plane box, sphere and STL mesh match the ground (the STL read back by trimesh)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from octopod_ros.core import WalkConfig, circle, plan_walk
from octopod_ros.core.planning.surface_forms import Region
from octopod_ros.core.plant import GroundHeightField, GroundPlane, GroundSphere, Roughness, ground_plane, plan_ground
from octopod_ros.visuals.terrain import ground_mesh, ground_patch, ground_urdf, write_ground_urdf

trimesh = pytest.importorskip('trimesh')


def test_the_patch_lies_on_the_rough_ground_and_shows_the_bumps():
    plan = plan_walk(WalkConfig(gamma_f=1.0, duration=10.0))
    ground = plan_ground(plan, roughness=Roughness(amplitude=0.01, wavelength=0.3, seed=1))
    assert isinstance(ground, GroundHeightField)
    grid = ground_patch(ground, plan)
    np.testing.assert_array_equal(grid[..., 2], ground.surface_height(grid[..., :2]))
    assert np.abs(grid[..., 2]).max() > 0.005  # the bumps are drawn, not the smooth plane
    spacing = np.linalg.norm(np.diff(grid[:, 0, :2], axis=0), axis=-1)
    assert spacing.max() <= 0.3 / 4 + 1e-3  # a quarter wavelength, as the ribbon samples its arc


def test_the_patch_lies_on_the_sphere():
    plan = plan_walk(WalkConfig(surface='sqrt(x**2 + y**2 + (z + 4)**2) - 4', curve=circle(1.0, center=(
        0.0, 0.0, float(np.sqrt(15.0) - 4.0))), gamma_f=0.5, duration=10.0))
    ground = plan_ground(plan)
    assert isinstance(ground, GroundSphere)
    grid = ground_patch(ground, plan)
    np.testing.assert_allclose(np.linalg.norm(grid - ground.centre, axis=-1), 4.0, rtol=0, atol=1e-9)


def test_plane_box_of_the_ground_urdf_lies_on_the_plane():
    ground = ground_plane('z - 0.1*x - 0.2*y - 0.05')
    visual = ET.fromstring(ground_urdf(ground)).find('link/visual')
    origin = visual.find('origin')
    xyz = np.array(origin.get('xyz').split(), dtype=float)
    roll, pitch, yaw = (float(v) for v in origin.get('rpy').split())
    R = Rotation.from_euler('xyz', [roll, pitch, yaw]).as_matrix()  # URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll)
    np.testing.assert_allclose(R[:, 2], ground.normal, rtol=0, atol=1e-12)
    top = xyz + 0.005 * R[:, 2]
    assert abs(ground.height(top)) <= 1e-12
    assert visual.find('geometry/box').get('size') == '6.0 6.0 0.01'


def test_sphere_and_mesh_urdfs(tmp_path):
    sphere = GroundSphere(centre=np.array([0.0, 0.0, -4.0]), radius=4.0, expression='sphere')
    geometry = ET.fromstring(ground_urdf(sphere)).find('link/visual/geometry/sphere')
    assert float(geometry.get('radius')) == 4.0
    plan = plan_walk(WalkConfig(gamma_f=1.0, duration=10.0))
    rough = plan_ground(plan, roughness=Roughness(amplitude=0.01, wavelength=0.3))
    path = write_ground_urdf(rough, tmp_path, spacing=0.1)
    assert ET.fromstring(path.read_text()).find('link/visual/geometry/mesh').get('filename') == 'ground.stl'
    mesh = trimesh.load(tmp_path / 'ground.stl')
    _, faces = ground_mesh(rough, rough.region, 0.1)
    assert len(mesh.faces) == len(faces)
    np.testing.assert_allclose(mesh.vertices[:, 2], rough.surface_height(mesh.vertices[:, :2]), rtol=0, atol=1e-6)
    assert (mesh.face_normals[:, 2] > 0).all()  # seen from above


def test_plane_mesh_lies_on_the_plane():
    ground = ground_plane('z - 0.1*x')
    assert isinstance(ground, GroundPlane)
    vertices, faces = ground_mesh(ground, Region(0.0, 1.0, -0.5, 0.5), 0.25)
    np.testing.assert_allclose(ground.height(vertices), 0.0, rtol=0, atol=1e-12)
    assert faces.shape == (2 * 4 * 4, 3)

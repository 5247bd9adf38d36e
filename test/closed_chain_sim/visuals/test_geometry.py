"""Marker geometry (numpy cores): the scenes are the core FK, arrows, the surface patch, /tf chain."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from closed_chain_sim.core.errors import ShapeError
from closed_chain_sim.visuals.geometry import arrow_segments
from diamond_ros.core import APPENDIX_B, ik_position, joint_points, semi_ellipse, trajectory_set
from diamond_ros.visuals.markers import JOINTS, SEGMENTS, diamond_scene, plane_to_world, torque_arrows
from octopod_ros.core import (
    ModuleState,
    Rx,
    Ry,
    Rz,
    Surface,
    WalkConfig,
    circle,
    default_params,
    fk_foot,
    leg_ik,
    plan_walk,
)
from octopod_ros.core import joint_points as octopod_points
from octopod_ros.visuals.markers import octopod_scene, path_points, surface_patch, triangles
from octopod_ros.visuals.urdf import module_box, module_joint_positions, tf_chain


@pytest.fixture(scope='module')
def diamond_theta() -> np.ndarray:
    traj = semi_ellipse(trajectory_set('T2'), 'left_to_right')
    return ik_position(APPENDIX_B, traj.sample(np.linspace(0.0, 3.0, 31)).q).theta


def test_diamond_scene_is_the_core_joint_points(diamond_theta: np.ndarray) -> None:
    scene = diamond_scene(APPENDIX_B, diamond_theta)
    ik = ik_position(APPENDIX_B, semi_ellipse(trajectory_set('T2'), 'left_to_right').sample(np.linspace(0, 3, 31)).q)
    pts = joint_points(APPENDIX_B, ik)
    for group, pairs in SEGMENTS.items():
        for s, (a, b) in enumerate(pairs):
            np.testing.assert_array_equal(scene.segments[group][:, s, 0], plane_to_world(pts[a]))
            np.testing.assert_array_equal(scene.segments[group][:, s, 1], plane_to_world(pts[b]))
    np.testing.assert_array_equal(scene.joints[:, JOINTS.index('P5')], plane_to_world(pts['P5']))
    np.testing.assert_array_equal(scene.tool[:, [0, 2]], pts['tool'])
    assert np.all(scene.tool[:, 1] == 0.0)  # the world x-z plane (docs/decisions/runtime-diamond-plane-in-world-xz.md)
    one = diamond_scene(APPENDIX_B, diamond_theta[7])  # the batch is the single sample repeated
    np.testing.assert_array_equal(one.joints, scene.joints[7])


def test_diamond_scene_refuses_bad_angles() -> None:
    with pytest.raises(ShapeError, match=r'theta: expected \(\.\.\., 4\), got \(3,\)'):
        diamond_scene(APPENDIX_B, np.zeros(3))


def test_torque_arrows_push_the_bars_tangentially(diamond_theta: np.ndarray) -> None:
    scene = diamond_scene(APPENDIX_B, diamond_theta)
    tau = np.array([0.2, -0.1])
    arrows = torque_arrows(scene, np.broadcast_to(tau, (len(diamond_theta), 2)), 0.5)
    start, d = arrows[..., 0, :], arrows[..., 1, :] - arrows[..., 0, :]
    bar = scene.actuated[..., 1, :] - scene.actuated[..., 0, :]
    np.testing.assert_array_equal(start, scene.actuated[..., 1, :])          # at the elbows
    np.testing.assert_allclose(np.linalg.norm(d, axis=-1), np.broadcast_to(0.5 * np.abs(tau), (31, 2)), rtol=1e-14)
    np.testing.assert_allclose(np.einsum('...i,...i', d, bar), 0.0, atol=1e-15)  # perpendicular
    # +tau turns counter-clockwise in the thesis plane (x, y) = world (x, z): (bar x d)_thesis-z > 0
    cross = bar[..., 0] * d[..., 2] - bar[..., 2] * d[..., 0]
    assert np.all(np.sign(cross) == np.sign(tau))


def test_arrow_segments() -> None:
    se = np.array([[[0.0, 0.0, 0.0], [0.0, 0.0, 2.0]], [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
                   [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [[0.0, 0.0, 0.0], [1.0, 0.0, 1.0]]])
    segs = arrow_segments(se, head=0.25).reshape(4, 3, 2, 3)
    np.testing.assert_array_equal(segs[:, 0], se)                               # the shafts
    np.testing.assert_array_equal(segs[1], np.broadcast_to(se[1, 1], (3, 2, 3)))  # zero length: a point
    tip_z = segs[0, 1:, 1]                                                       # head of the vertical arrow
    np.testing.assert_allclose(tip_z, [[0.25, 0.0, 1.5], [-0.25, 0.0, 1.5]], atol=1e-15)
    assert np.all(segs[3, :, :, 1] == 0.0)    # an arrow in the world x-z plane keeps its head there
    np.testing.assert_allclose(np.linalg.norm(segs[2, 1:, 1] - segs[2, 1:, 0], axis=-1), np.hypot(0.25, 0.125))


@pytest.fixture(scope='module')
def walk() -> Any:
    return plan_walk(WalkConfig(curve=circle(1.5), duration=4.0, gamma_f=0.2))


def test_octopod_scene_is_the_core_fk(walk: Any) -> None:
    p = default_params()
    ms = ModuleState(walk.x, walk.R)
    ik = leg_ik(p, ms, walk.feet_p, trajectory=True)
    scene = octopod_scene(p, ms, ik.theta)
    pts = octopod_points(p, ms, ik.theta)
    np.testing.assert_array_equal(scene.feet, fk_foot(p, ms, ik.theta))
    np.testing.assert_allclose(scene.feet, walk.feet_p, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(scene.segments['actuated'][:, 0], np.stack([pts[:, 0, 1], pts[:, 0, 3]], -2))
    np.testing.assert_allclose(scene.bodies[:, 0, 1], scene.bodies[:, 1, 1], atol=1e-12)  # one spherical joint
    np.testing.assert_allclose(scene.bodies[:, 0, 1], walk.p_s, atol=1e-12)
    centre, _ = module_box(p, 1)
    np.testing.assert_allclose(scene.box_centres[:, 1], walk.x[:, 1] + walk.R[:, 1] @ centre, atol=1e-15)


def test_surface_patch_lies_on_the_surface_under_the_walk() -> None:
    plan = plan_walk(WalkConfig(surface='z - 0.05*sin(2*y)', duration=4.0, gamma_f=0.3))
    grid = surface_patch(plan, half_width=0.5, along=30, across=7, margin=0.4)
    assert grid.shape == (30, 7, 3)
    surface = plan.config.surface
    assert isinstance(surface, Surface)
    np.testing.assert_allclose(surface.value(grid), 0.0, atol=1e-9)
    feet = plan.feet_p[plan.stance]                            # stance feet stand on the patch
    assert grid[..., 0].min() < feet[:, 0].min() and grid[..., 0].max() > feet[:, 0].max()
    assert grid[..., 1].min() < feet[:, 1].min() and grid[..., 1].max() > feet[:, 1].max()
    assert triangles(grid).shape == (2 * 29 * 6 * 3, 3)
    path = path_points(plan, max_points=50)
    assert len(path) == 50 and np.array_equal(path[-1], plan.x[-1, 0])


def test_tf_chain_places_module2(walk: Any) -> None:
    """world -> module1 -> spherical x, y, z composed and offset by -r_s2 gives module 2's pose."""
    p = default_params()
    k = walk.n - 1
    T = np.eye(4)
    for _, _, xyz, R in tf_chain(p, walk.x[k], walk.R[k]):
        step = np.eye(4)
        step[:3, :3], step[:3, 3] = R, xyz
        T = T @ step
    np.testing.assert_allclose(T[:3, :3], walk.R[k, 1], atol=1e-14)
    np.testing.assert_allclose(T[:3, :3] @ -p.r_s[1] + T[:3, 3], walk.x[k, 1], atol=1e-14)
    a, b, c = module_joint_positions(walk.R[k])
    np.testing.assert_allclose(Rx(a) @ Ry(b) @ Rz(c), walk.R[k, 0].T @ walk.R[k, 1], atol=1e-15)


def test_generators_and_geometry_import_neither_rclpy_nor_rosbags() -> None:
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = ('import sys\n'
            'import closed_chain_sim.visuals.urdf, closed_chain_sim.visuals.geometry\n'
            'import closed_chain_sim.visuals.generate\n'
            'import diamond_ros.visuals.urdf, diamond_ros.visuals.markers\n'
            'import octopod_ros.visuals.urdf, octopod_ros.visuals.markers\n'
            'print(sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosbags")))\n')
    repo = Path(__file__).resolve().parents[3]
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, cwd=repo, timeout=120,
                          env={**os.environ, 'PYTHONPATH': str(repo)}, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == '[]'

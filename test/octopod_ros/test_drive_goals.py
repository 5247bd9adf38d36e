"""The drive goals' measures against closed forms: the turn about a frame's own z axis, the circle
fitted in its plane, the small circle of a geodesic radius on a sphere, and the fall criterion
with the surface's normal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from octopod_ros.core.plant import PlantRun
from octopod_ros.drive_goals import arc_radius, fall_tick, sphere_circle_radius, turn


def test_the_turn_is_the_rotation_about_the_frames_own_z_axis() -> None:
    yaw = np.linspace(0.0, 7.0, 701)  # past 2 pi: summed, not wrapped
    tilt = Rotation.from_euler('x', 0.3).as_matrix()  # a frame on a slope: its z axis is not world z
    frames = tilt @ Rotation.from_euler('z', yaw[:, None]).as_matrix()
    np.testing.assert_allclose(turn(frames), yaw, atol=1e-12)


def test_the_circle_is_fitted_in_its_plane() -> None:
    a = np.linspace(0.0, 2.0, 200)
    tilt = Rotation.from_euler('y', 0.4).as_matrix()
    points = (np.c_[0.7 * np.cos(a), 0.7 * np.sin(a), np.zeros_like(a)] @ tilt.T) + [1.0, -2.0, 0.3]
    assert arc_radius(points) == pytest.approx(0.7, abs=1e-9)
    assert arc_radius(points[:, :2] @ np.eye(2)) != pytest.approx(0.7, abs=1e-3)  # the projection is an ellipse
    assert math.isnan(arc_radius(np.c_[a, 2 * a, 0 * a])) and math.isnan(arc_radius(np.c_[a, 2 * a]))  # straight


def test_the_small_circle_of_a_geodesic_radius_on_a_sphere() -> None:
    rho, r_g = 4.0, 0.75
    alpha = math.atan(r_g / rho)
    # geodesic curvature of the circle at polar angle alpha: cot(alpha) / rho
    assert 1.0 / (1.0 / math.tan(alpha) / rho) == pytest.approx(r_g, rel=1e-12)
    assert sphere_circle_radius(r_g, rho) == pytest.approx(0.75 / math.sqrt(1.0 + (0.75 / 4.0) ** 2), rel=1e-12)
    assert sphere_circle_radius(r_g, 1e9) == pytest.approx(r_g, rel=1e-9)  # a huge sphere is a plane


def _run(R: np.ndarray, x: np.ndarray, in_contact: np.ndarray) -> PlantRun:
    n = R.shape[0]
    z = np.zeros((n, 8))
    t = np.arange(n, dtype=np.float64) * 0.01
    return PlantRun('r', t, x, R, x, R, np.ones((n, 8), bool), in_contact, np.zeros((n, 8, 3)), z, np.zeros((n, 8, 3)),
                    np.zeros((n, 24)), np.zeros((n, 24)))


def test_a_fall_is_a_tilt_from_the_surface_normal_or_fewer_than_five_feet() -> None:
    sphere = 'sqrt(x**2 + y**2 + (z + 4)**2) - 4'
    # both modules 0.5 rad round the sphere, their frames along its normal there: standing
    angle = 0.5
    R = np.tile(Rotation.from_euler('y', angle).as_matrix(), (3, 2, 1, 1))
    x = np.tile([4.2 * math.sin(angle), 0.0, 4.2 * math.cos(angle) - 4.0], (3, 2, 1))
    feet = np.ones((3, 8), bool)
    assert fall_tick(_run(R, x, feet), sphere) == -1
    assert fall_tick(_run(R, x, feet), 'z') == 0  # 0.5 rad from the plane's normal
    feet[2, :4] = False
    assert fall_tick(_run(R, x, feet), sphere) == 2
    feet[:, :4] = False  # the first tick's feet do not count (the plant starts unloaded)
    assert fall_tick(_run(R, x, feet), sphere) == 1

"""Body trajectories of modules 1 and 2 (Silva Rico (2009) ch. IV, Appendix B; docs/decisions/octopod-planning-*.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core.kinematics.frames import module_R
from octopod_ros.core.params import default_params
from octopod_ros.core.planning.curve import Curve, circle, helix, line, on_height_field
from octopod_ros.core.planning.path import BodyPathParams, build_body_path
from octopod_ros.core.planning.surface import Surface, cylinder, paraboloid, plane, sinusoidal_terrain

L_S, H = 0.22, 0.20


def thesis_path():
    return build_body_path(BodyPathParams(surface=plane(), curve=line(), gamma_f=3.0, duration=40.0))


def test_defaults_agree_with_the_kinematics_core():
    p = default_params()
    assert (p.L_s, p.body_height) == (L_S, H)
    bp = BodyPathParams(surface=plane(), curve=line(), gamma_f=1.0)
    assert (bp.L_s, bp.h) == (p.L_s, p.body_height)


def test_thesis_example_profile_numbers_spec_5_9():
    path = thesis_path()
    assert pytest.approx(3.0, abs=1e-13) == path.S
    t = np.array([0.0, 5.0, 8.4530, 20.0, 31.5470, 40.0])
    m = path.motion(t)
    np.testing.assert_allclose(m.s[[1, 3, 5]], [0.0481567, 1.5, 3.0], atol=5e-8)
    assert m.s_d[3] == pytest.approx(0.140625, abs=1e-12)
    np.testing.assert_allclose(m.s_dd[[2, 4]], [0.0108253, -0.0108253], atol=1e-7)
    # the CG moves along +x at height h: distance travelled = s (eq. 4.3)
    np.testing.assert_allclose(m.x[:, 0, 0], m.s, atol=1e-13)
    np.testing.assert_allclose(m.v[:, 0, 0], m.s_d, atol=1e-13)
    np.testing.assert_allclose(m.a[:, 0, 0], m.s_dd, atol=1e-13)


def test_thesis_example_peak_speed_and_acceleration_on_a_fine_grid():
    path = thesis_path()
    t = np.sort(np.concatenate([np.linspace(0.0, 40.0, 4001), np.linspace(8.40, 8.50, 10001),
                                np.linspace(19.95, 20.05, 10001), np.linspace(31.50, 31.60, 10001)]))
    m = path.motion(t)  # whole run coarse + 10 µs grids around the expected extrema
    k = int(np.argmax(m.s_d))
    assert t[k] == pytest.approx(20.0, abs=1e-4)
    assert m.s_d[k] == pytest.approx(1.875 * 3.0 / 40.0, abs=1e-12)
    kp, kn = int(np.argmax(m.s_dd)), int(np.argmin(m.s_dd))
    assert (t[kp], t[kn]) == (pytest.approx(8.4530, abs=1e-3), pytest.approx(31.5470, abs=1e-3))
    assert m.s_dd[kp] == pytest.approx(10.0 / math.sqrt(3.0) * 3.0 / 40.0**2, rel=1e-8)


def test_thesis_example_level_modules_and_module2_behind():
    path = thesis_path()
    t = np.arange(0, 4001) * 0.01
    m = path.motion(t)
    np.testing.assert_allclose(m.R, np.broadcast_to(np.eye(3), m.R.shape), atol=1e-15)
    np.testing.assert_allclose(m.euler, 0.0, atol=1e-15)
    np.testing.assert_allclose(m.omega, 0.0, atol=1e-15)
    expect2 = m.x[:, 0] - np.array([2 * L_S, 0.0, 0.0])  # r2 = r1 − 2 L_s t on a line (thesis §4.2.2, Fig. 4.1)
    np.testing.assert_allclose(m.x[:, 1], expect2, atol=1e-12)
    np.testing.assert_allclose(m.x[:, :, 2], H, atol=1e-15)
    np.testing.assert_allclose(m.v[:, 1], m.v[:, 0], atol=1e-12)
    np.testing.assert_allclose(m.a[:, 1], m.a[:, 0], atol=1e-12)
    # reference pose R1 (docs/decisions/octopod-kinematics-reference-pose.md) start pose: module 1 at (0, 0, 0.2),
    # module 2 at (−0.44, 0, 0.2)
    np.testing.assert_allclose(m.x[0], [[0.0, 0.0, 0.2], [-0.44, 0.0, 0.2]], atol=1e-12)


def _sin_terrain():
    s = sinusoidal_terrain(0.03, 1.2)
    return s, on_height_field(s, 'gamma', '0.1*gamma')


CASES = {
    'circle on a plane': lambda: (plane(), circle(1.0), 3.0),
    'line over sinusoidal terrain': lambda: (*_sin_terrain(), 3.0),
    'helix on a cylinder': lambda: (cylinder(0.8), helix(0.8, 3.0), 3.0),
    'circle in a bowl': lambda: (paraboloid(0.15),
                                 on_height_field(paraboloid(0.15), '1.2*sin(gamma)', '-1.2*cos(gamma)'), 2.0),
    'tilted plane': lambda: (Surface('z - 0.2*x - 0.1*y'), Curve('gamma', '0.5*gamma', '0.25*gamma'), 2.5),
}


@pytest.fixture(scope='module', params=list(CASES))
def curved(request):
    surface, curve, gf = CASES[request.param]()
    path = build_body_path(BodyPathParams(surface=surface, curve=curve, gamma_f=gf, duration=40.0))
    t = np.linspace(0.0, 40.0, 801)
    return request.param, path, path.motion(t)


def test_frames_are_proper_rotations_with_z_the_surface_normal(curved):
    _, path, m = curved
    R = m.R
    np.testing.assert_allclose(np.einsum('...ki,...kj->...ij', R, R), np.broadcast_to(np.eye(3), R.shape), atol=1e-13)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-13)
    surf = path.params.surface
    n1 = surf.normal(path.curve_point(m.gamma[:, 0]))
    # ez1 = n (docs/decisions/octopod-planning-module1-frame.md)
    np.testing.assert_allclose(R[:, 0, :, 2], n1, atol=1e-13)
    # module 1 x axis along the CG-path tangent, CG at h along the normal (docs/decisions/octopod-planning-cg-path.md)
    c1 = np.stack([f(m.gamma[:, 0]) for f in path._r[1]], axis=-1)
    assert np.all(np.einsum('ni,ni->n', R[:, 0, :, 0], c1) > 0)
    np.testing.assert_allclose(m.x[:, 0], path.curve_point(m.gamma[:, 0]) + H * n1, atol=1e-13)
    # module 2: ey2 ⊥ n2, ez2 = unit(n2 − (n2·ex2) ex2) (docs/decisions/octopod-planning-module2-placement.md)
    n2 = surf.normal(path.curve_point(m.gamma[:, 1]))
    ex2 = R[:, 1, :, 0]
    np.testing.assert_allclose(np.einsum('ni,ni->n', R[:, 1, :, 1], n2), 0.0, atol=1e-13)
    proj = n2 - np.einsum('ni,ni->n', n2, ex2)[:, None] * ex2
    np.testing.assert_allclose(R[:, 1, :, 2], proj / np.linalg.norm(proj, axis=-1)[:, None], atol=1e-13)
    # Euler angles reproduce R through the kinematics core's module_R (eq. 2.8)
    e = m.euler
    np.testing.assert_allclose(module_R(e[..., 0], e[..., 1], e[..., 2]), R, atol=1e-13)


def test_module2_on_the_curve_behind_module1_and_joined_at_the_joint(curved):
    name, path, m = curved
    surf = path.params.surface
    r2 = path.curve_point(m.gamma[:, 1])
    np.testing.assert_allclose(np.abs(surf.value(r2)) / np.linalg.norm(surf.gradient(r2), axis=-1), 0.0, atol=1e-12)
    assert np.all(m.gamma[:, 1] < m.gamma[:, 0])
    # sphere of radius L_s about the joint p_s = x1 + R1 (−L_s, 0, 0) (thesis Fig. 4.1, §5.5)
    np.testing.assert_allclose(np.linalg.norm(m.x[:, 1] - m.p_s, axis=-1), L_S, atol=1e-12)
    np.testing.assert_allclose(m.p_s, m.x[:, 0] - L_S * m.R[:, 0, :, 0], atol=1e-13)
    # module 2's own joint point r2 + R2 (L_s, 0, 0) coincides with p_s
    # (docs/decisions/octopod-planning-module2-placement.md)
    np.testing.assert_allclose(m.x[:, 1] + L_S * m.R[:, 1, :, 0], m.p_s, atol=1e-12)
    dist = np.linalg.norm(m.x[:, 0] - m.x[:, 1], axis=-1)
    assert np.all(dist <= 2 * L_S + 1e-12)
    assert np.all(dist > 1.8 * L_S), name  # gently curved: CG distance close to 2 L_s


def _vee(M):
    return 0.5 * np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]],
                          axis=-1)


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-5))  # floor: straight paths have Ω ≡ 0


def test_velocities_and_accelerations_match_finite_differences(curved):
    name, path, _ = curved
    rng = np.random.default_rng(11)
    t = np.sort(rng.uniform(0.5, 39.5, 60))
    d = 1e-4
    m, mp, mm = path.motion(t), path.motion(t + d), path.motion(t - d)
    fd = lambda a, b: (a - b) / (2 * d)  # noqa: E731
    tol = 1e-6
    assert _rel(m.v, fd(mp.x, mm.x)) < tol, name
    assert _rel(m.a, fd(mp.v, mm.v)) < tol, name
    omega_fd = _vee(np.einsum('...ij,...kj->...ik', fd(mp.R, mm.R), m.R))
    assert _rel(m.omega, omega_fd) < tol, name
    assert _rel(m.alpha, fd(mp.omega, mm.omega)) < tol, name
    assert _rel(m.euler_d, fd(mp.euler, mm.euler)) < tol, name
    assert _rel(m.euler_dd, fd(mp.euler_d, mm.euler_d)) < tol, name
    assert _rel(m.gamma_d, fd(mp.gamma, mm.gamma)) < tol, name
    assert _rel(m.gamma_dd, fd(mp.gamma_d, mm.gamma_d)) < tol, name
    assert _rel(m.s_d, fd(mp.s, mm.s)) < tol, name


def test_second_derivatives_match_second_differences_of_positions(curved):
    name, path, _ = curved
    t = np.linspace(1.0, 39.0, 40)
    d = 1e-3
    m, mp, mm = path.motion(t), path.motion(t + d), path.motion(t - d)
    assert _rel(m.a, (mp.x - 2 * m.x + mm.x) / d**2) < 1e-6, name


def test_arc_length_is_exact_and_its_inverse_round_trips():
    path = build_body_path(BodyPathParams(surface=plane(), curve=circle(1.0), gamma_f=3.0))
    # CG path is a circle of radius 1 at height h: s(γ) = γ exactly
    g = np.linspace(-1.0, 3.0, 101)
    np.testing.assert_allclose(path.arc_length(g), g, atol=1e-13)
    s = np.random.default_rng(3).uniform(-0.9, 3.0, 200)
    np.testing.assert_allclose(path.arc_length(path.gamma_at_arc(s)), s, atol=1e-13)
    helix_path = build_body_path(BodyPathParams(surface=cylinder(0.8), curve=helix(0.8, 3.0), gamma_f=3.0, h=0.0))
    speed = math.hypot(0.8, 3.0 / (2 * math.pi))
    assert pytest.approx(3.0 * speed, rel=1e-13) == helix_path.S
    with_h = build_body_path(BodyPathParams(surface=cylinder(0.8), curve=helix(0.8, 3.0), gamma_f=3.0, h=0.2))
    assert pytest.approx(3.0 * math.hypot(1.0, 3.0 / (2 * math.pi)), rel=1e-13) == with_h.S  # radius 0.8 + 0.2


def test_module2_initial_condition_uses_the_curve_behind_gamma0_q17():
    path = thesis_path()
    m = path.motion(np.array([0.0]))
    assert m.gamma[0, 1] == pytest.approx(-2 * L_S, abs=1e-12)
    bounded = build_body_path(BodyPathParams(surface=plane(), curve=line(), gamma_f=3.0, gamma_min=-0.2))
    with pytest.raises(ParameterError, match=r'docs/decisions/octopod-planning-module2-placement.md'):
        bounded.motion(np.array([0.0]))
    started_late = build_body_path(BodyPathParams(surface=plane(), curve=line(), gamma0=0.5, gamma_f=3.0,
                                                  gamma_min=0.0))
    assert started_late.motion(np.array([0.0])).gamma[0, 1] == pytest.approx(0.5 - 2 * L_S, abs=1e-12)


@pytest.mark.parametrize(('surface', 'curve', 'message'), [
    (plane(), Curve('gamma', '0', '0.01'), r'not on the surface: \|F\|/\|grad F\| = 0\.01 m .* at gamma='),
    (plane(), Curve('gamma**3', '0', '0'), r"degenerate tangent r'\(gamma\) = 0 at gamma=0"),
    (Surface('z**2 - 0'), line(), r'zero surface gradient at gamma='),
    (plane(), Curve('sqrt(gamma)', '0', '0'), r'not finite at gamma=-'),
    (Surface('z - 5*(x**2 + y**2)'), Curve('gamma', '0', '5*gamma**2'),
     r'degenerate CG-path tangent at gamma=.*h=0\.2 m'),
])
def test_bad_geometry_is_rejected_naming_the_problem(surface, curve, message):
    with pytest.raises(ParameterError, match=message):
        build_body_path(BodyPathParams(surface=surface, curve=curve, gamma_f=1.0))


def test_bad_parameters_are_rejected():
    with pytest.raises(ParameterError, match='gamma_f must exceed gamma0'):
        BodyPathParams(surface=plane(), curve=line(), gamma0=1.0, gamma_f=1.0)
    with pytest.raises(ParameterError, match='duration: expected > 0'):
        BodyPathParams(surface=plane(), curve=line(), gamma_f=1.0, duration=0.0)
    with pytest.raises(ParameterError, match='h: body height'):
        BodyPathParams(surface=plane(), curve=line(), gamma_f=1.0, h=-0.1)
    with pytest.raises(ParameterError, match='surface: expected a Surface'):
        BodyPathParams(surface='z', curve=line(), gamma_f=1.0)

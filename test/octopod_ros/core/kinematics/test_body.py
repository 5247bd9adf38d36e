"""Octopod body kinematics (Silva Rico (2009) §3.2, eqs. 3.3–3.60) against finite differences and FK."""

from __future__ import annotations

import re

import numpy as np
import pytest

from closed_chain_sim.core.errors import ShapeError
from octopod_ros.core import (
    FOOT,
    THETA2,
    THETA6,
    THETA9,
    THETA12,
    ModuleAccel,
    ModuleTwist,
    Ry,
    Rz,
    body_kinematics,
    default_params,
    joint_points,
    leg_ik,
    leg_rates_accelerations,
    module_accel,
    module_state,
    module_twist,
)

from .test_ik import R1_FEET, R1_X
from .test_rates import SmoothTrajectory, assert_rel

P = default_params()


def bodies_at(traj: SmoothTrajectory, t):
    e, x, f = traj.at(t)
    e1, x1, f1 = traj.at(t, 1)
    e2, x2, f2 = traj.at(t, 2)
    ms = module_state(x, e)
    ik = leg_ik(P, ms, f)
    tw, ac = module_twist(e, e1, x1), module_accel(e, e1, e2, x2)
    r = leg_rates_accelerations(P, ik, tw, f1, ac, f2)
    return body_kinematics(P, ms, ik, tw, r.theta_dot, ac, r.theta_ddot), ms, ik, (f, f1, f2)


@pytest.mark.parametrize('seed', [1, 3])
def test_body_kinematics_match_finite_differences(seed):
    traj = SmoothTrajectory(seed)
    t, h = np.linspace(0.0, 3.0, 16), 1e-3
    bk, _, _, _ = bodies_at(traj, t)
    s = [bodies_at(traj, t + k * h)[0] for k in (-2, -1, 1, 2)]
    d1 = lambda a: (8 * (a(s[2]) - a(s[1])) - (a(s[3]) - a(s[0]))) / (12 * h)  # noqa: E731
    d2 = lambda a: (16 * (a(s[2]) + a(s[1])) - (a(s[3]) + a(s[0])) - 30 * a(bk)) / (12 * h * h)  # noqa: E731
    # CG accelerations = second differences of CG positions; velocities likewise.
    assert_rel(bk.a_G, d2(lambda b: b.r_G), 1e-6)
    assert_rel(bk.v_G, d1(lambda b: b.r_G), 1e-6)
    assert_rel(bk.a_points, d2(lambda b: b.points), 1e-6)
    assert_rel(bk.v_points, d1(lambda b: b.points), 1e-6)
    # Ω from Ṙ Rᵀ, α from dΩ/dt (world axes).
    W = d1(lambda b: b.R) @ np.swapaxes(bk.R, -1, -2)
    assert_rel(bk.omega, np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], -1), 1e-6)
    assert_rel(bk.alpha, d1(lambda b: b.omega), 1e-6)
    # Modules.
    Wm = d1(lambda b: b.R_m) @ np.swapaxes(bk.R_m, -1, -2)
    assert_rel(bk.omega_m, np.stack([Wm[..., 2, 1], Wm[..., 0, 2], Wm[..., 1, 0]], -1), 1e-6)
    assert_rel(bk.a_Gm, d2(lambda b: b.r_Gm), 1e-6)


def test_points_rotations_and_feet_are_consistent():
    traj = SmoothTrajectory(13)
    t = np.linspace(0, 1, 6)
    bk, ms, ik, (f, f1, f2) = bodies_at(traj, t)
    np.testing.assert_allclose(bk.points, joint_points(P, ms, ik.theta), atol=1e-15)
    np.testing.assert_allclose(bk.points[..., FOOT, :], f, atol=1e-14)
    np.testing.assert_allclose(bk.v_points[..., FOOT, :], f1, atol=1e-12)
    np.testing.assert_allclose(bk.a_points[..., FOOT, :], f2, atol=1e-11)
    np.testing.assert_allclose(bk.R[..., 4, :, :], ik.R_12, atol=1e-15)
    q = ik.theta
    R2 = ik.R_c @ Rz(q[..., THETA2])
    np.testing.assert_allclose(bk.R[..., 0, :, :], R2, atol=1e-15)
    np.testing.assert_allclose(bk.R[..., 1, :, :], R2 @ Ry(q[..., THETA6]), atol=1e-15)
    # Body 7 through the upper chain (closure): R_2 Ry(θ6 + θ9 + θ12).
    np.testing.assert_allclose(bk.R[..., 4, :, :], R2 @ Ry(q[..., THETA6] + q[..., THETA9] + q[..., THETA12]),
                               atol=1e-13)
    # CGs: body origin + R_k c_k, e.g. body 7 from joint 12.
    np.testing.assert_allclose(bk.r_G[..., 4, :], bk.points[..., 4, :] + np.einsum(
        '...ij,...j->...i', bk.R[..., 4, :, :], P.geom.c[:, 4]), atol=1e-15)
    # Inter-module spherical joint from the module poses: r_s = x_c + R (∓L_s, 0, 0).
    np.testing.assert_allclose(bk.r_s, ms.x_c + np.einsum('...ij,...j->...i', ms.R, P.r_s), atol=1e-15)


def test_at_rest_everything_is_still():
    ms = module_state(R1_X, np.zeros((2, 3)))
    ik = leg_ik(P, ms, R1_FEET)
    z2, z8 = np.zeros((2, 3)), np.zeros((8, 9))
    bk = body_kinematics(P, ms, ik, ModuleTwist(z2, z2), z8, ModuleAccel(z2, z2), z8)
    for field in (bk.omega, bk.alpha, bk.v_G, bk.a_G, bk.v_points, bk.a_points):
        np.testing.assert_array_equal(field, 0.0)
    assert bk.R.shape == (8, 5, 3, 3) and bk.points.shape == (8, 7, 3) and bk.R_m.shape == (2, 3, 3)


def test_bad_body_inputs():
    ms = module_state(R1_X, np.zeros((2, 3)))
    ik = leg_ik(P, ms, R1_FEET)
    z2, z8 = np.zeros((2, 3)), np.zeros((8, 9))
    with pytest.raises(ShapeError, match=re.escape('theta_dot: expected (..., 8, 9), got (8, 3)')):
        body_kinematics(P, ms, ik, ModuleTwist(z2, z2), np.zeros((8, 3)), ModuleAccel(z2, z2), z8)
    with pytest.raises(ShapeError, match=r'theta_ddot: non-finite'):
        body_kinematics(P, ms, ik, ModuleTwist(z2, z2), z8, ModuleAccel(z2, z2), np.full((8, 9), np.nan))
    with pytest.raises(ShapeError, match=r'module_twists\.v_c: expected leading shape \(\)'):
        body_kinematics(P, ms, ik, ModuleTwist(np.zeros((4, 2, 3)), z2), z8, ModuleAccel(z2, z2), z8)

"""Octopod joint rates and accelerations (Silva Rico (2009) §2.3–2.4; docs/decisions/octopod-kinematics-exact-rates.md)
against finite
differences and the V terms of eq. 2.48c (Appendix C)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from closed_chain_sim.core.errors import ShapeError, SingularityError
from octopod_ros.core import (
    THETA2,
    THETA15,
    THETA16,
    THETA17,
    THETA19,
    THETA21,
    ModuleAccel,
    ModuleTwist,
    default_params,
    euler_to_alpha,
    euler_to_omega,
    fk_foot,
    leg_accelerations,
    leg_ik,
    leg_rates,
    leg_rates_accelerations,
    module_accel,
    module_R,
    module_state,
    module_twist,
    wrap,
)

from .test_ik import R1_FEET, R1_X

P = default_params()
LEGMOD = [0, 0, 0, 0, 1, 1, 1, 1]


class SmoothTrajectory:
    """Random sum-of-sines module Euler angles, CG positions and feet around case R1 (seeded)."""

    def __init__(self, seed: int, *, tilt: float = 0.05, move: float = 0.02, feet: float = 0.02) -> None:
        rng = np.random.default_rng(seed)
        self.Ae = rng.uniform(-tilt, tilt, (2, 3))
        self.Ax = rng.uniform(-move, move, (2, 3))
        self.Af = rng.uniform(-feet, feet, (8, 3))
        self.we, self.wx, self.wf = (rng.uniform(0.5, 2.0, s) for s in ((2, 3), (2, 3), (8, 3)))
        self.pe, self.px, self.pf = (rng.uniform(0, 2 * np.pi, s) for s in ((2, 3), (2, 3), (8, 3)))

    @staticmethod
    def _s(A, w, ph, t, k):
        t = np.asarray(t, dtype=float)[..., None, None]
        return A * w**k * np.sin(w * t + ph + k * np.pi / 2)

    def at(self, t, k=0):
        """(euler, x_c, feet) and their k-th time derivative."""
        e = self._s(self.Ae, self.we, self.pe, t, k)
        x = self._s(self.Ax, self.wx, self.px, t, k) + (R1_X if k == 0 else 0.0)
        f = self._s(self.Af, self.wf, self.pf, t, k) + (R1_FEET if k == 0 else 0.0)
        return e, x, f

    def ik(self, t, p=P):
        e, x, f = self.at(t)
        return leg_ik(p, module_state(x, e), f)

    def rates(self, t, p=P):
        e, x, f = self.at(t)
        e1, x1, f1 = self.at(t, 1)
        e2, x2, f2 = self.at(t, 2)
        ik = leg_ik(p, module_state(x, e), f)
        return leg_rates_accelerations(p, ik, module_twist(e, e1, x1), f1, module_accel(e, e1, e2, x2), f2)


def fd5(fun, t, h):
    """Five-point central first and second differences (O(h⁴)) of angle samples (wrapped)."""
    fm2, fm1, f0, fp1, fp2 = (fun(t + k * h) for k in (-2, -1, 0, 1, 2))
    d = lambda a, b: wrap(a - b)  # noqa: E731
    first = (8 * d(fp1, fm1) - d(fp2, fm2)) / (12 * h)
    second = (16 * (d(fp1, f0) + d(fm1, f0)) - (d(fp2, f0) + d(fm2, f0))) / (12 * h * h)
    return first, second


def assert_rel(got, want, rtol, floor=1e-6):
    """max |got − want| ≤ rtol · max(max |want|, floor) per leg and angle series (axis 0 = time)."""
    scale = np.maximum(np.abs(want).max(axis=0), floor)
    err = np.abs(got - want).max(axis=0) / scale
    assert err.max() <= rtol, \
        f'relative error {err.max():.3g} at (leg, angle) {np.unravel_index(err.argmax(), err.shape)}'


@pytest.mark.parametrize('seed', [1, 2, 3])
@pytest.mark.parametrize('mode', [1, -1])
def test_rates_and_accelerations_match_finite_differences(seed, mode):
    p = default_params(theta6_mode=mode)
    traj = SmoothTrajectory(seed)
    t = np.linspace(0.0, 3.0, 31)
    r = traj.rates(t, p)
    fd1, fd2 = fd5(lambda s: traj.ik(s, p).theta, t, 1e-3)
    assert_rel(r.theta_dot, fd1, 1e-6)
    assert_rel(r.theta_ddot, fd2, 1e-6)


def test_rate_functions_agree_with_combined_call():
    traj = SmoothTrajectory(4)
    t = np.linspace(0.0, 1.0, 5)
    e, x, f = traj.at(t)
    e1, x1, f1 = traj.at(t, 1)
    e2, x2, f2 = traj.at(t, 2)
    ik = leg_ik(P, module_state(x, e), f)
    tw, ac = module_twist(e, e1, x1), module_accel(e, e1, e2, x2)
    both = leg_rates_accelerations(P, ik, tw, f1, ac, f2)
    np.testing.assert_array_equal(leg_rates(P, ik, tw, f1), both.theta_dot)
    np.testing.assert_array_equal(leg_accelerations(P, ik, tw, f1, ac, f2), both.theta_ddot)
    one = leg_rates_accelerations(P, leg_ik(P, module_state(x[2], e[2]), f[2]),
                                  ModuleTwist(tw.v_c[2], tw.omega[2]), f1[2],
                                  ModuleAccel(ac.a_c[2], ac.alpha[2]), f2[2])
    np.testing.assert_allclose(one.theta_ddot, both.theta_ddot[2], rtol=0, atol=1e-12)


def test_euler_rate_maps_match_finite_differences():
    """Ω = E(ψ, θ)(ψ̇, θ̇, φ̇) from Ṙ Rᵀ, and α = dΩ/dt (thesis eqs. 3.3–3.9)."""
    traj = SmoothTrajectory(5, tilt=0.6)
    t, h = np.linspace(0, 2, 9), 1e-5
    R = lambda s: module_R(*np.moveaxis(traj.at(s)[0], -1, 0))  # noqa: E731
    W = (R(t + h) - R(t - h)) / (2 * h) @ np.swapaxes(R(t), -1, -2)
    e, e1, e2 = traj.at(t)[0], traj.at(t, 1)[0], traj.at(t, 2)[0]
    om = euler_to_omega(e, e1)
    np.testing.assert_allclose(np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], -1), om, atol=1e-9)
    om_fd = (euler_to_omega(traj.at(t + h)[0], traj.at(t + h, 1)[0])
             - euler_to_omega(traj.at(t - h)[0], traj.at(t - h, 1)[0])) / (2 * h)
    np.testing.assert_allclose(euler_to_alpha(e, e1, e2), om_fd, atol=1e-8)


def test_theta2_rate_matches_spec_v_terms():
    """θ̇2 = (V2 ẋc + … + V10 ḋz0)/V1 (eq. 2.48c) with V1–V10 transcribed from Appendix C."""
    traj = SmoothTrajectory(6, tilt=0.2)
    t = np.linspace(0, 2, 7)
    (e, x, f), (e1, x1, f1) = traj.at(t), traj.at(t, 1)
    ik = leg_ik(P, module_state(x, e), f)
    td = leg_rates(P, ik, module_twist(e, e1, x1), f1)
    psi, th, phi = (e[..., LEGMOD, k] for k in range(3))
    dps, dth, dph = (e1[..., LEGMOD, k] for k in range(3))
    xc, yc, zc = (x[..., LEGMOD, k] for k in range(3))
    dx0, dy0, dz0 = (f[..., k] for k in range(3))
    q2 = ik.theta[..., THETA2]
    K, L = np.cos(q2 + phi), np.sin(q2 + phi)
    cps, sps, cth, sth = np.cos(psi), np.sin(psi), np.cos(th), np.sin(th)
    u = ik.p[..., 0] - P.geom.d_x
    v = ik.p[..., 1] - P.geom.d_y
    V1 = -u * np.cos(q2) - v * np.sin(q2)  # B1 cθ2 − A1 sθ2 with A1 = v, B1 = −u
    V2 = -cth * L
    V3 = K * cps - sth * L * sps
    V4 = cps * sth * L + K * sps
    V5 = K * ((-dz0 + zc) * cps + (dy0 - yc) * sps) + sth * L * ((dy0 - yc) * cps + (dz0 - zc) * sps)
    V6 = -L * ((dx0 - xc) * sth + cth * ((dz0 - zc) * cps + (-dy0 + yc) * sps))
    V7 = ((dx0 - xc) * cth * K + K * sth * ((-dz0 + zc) * cps + (dy0 - yc) * sps)
          + L * ((dy0 - yc) * cps + (dz0 - zc) * sps))
    vx, vy, vz = (x1[..., LEGMOD, k] for k in range(3))
    fx, fy, fz = (f1[..., k] for k in range(3))
    want = (V2 * vx + V3 * vy + V4 * vz + V5 * dps + V6 * dth + V7 * dph - V2 * fx - V3 * fy - V4 * fz) / V1
    # The transcribed V terms carry an overall sign convention of the thesis' equation; compare magnitudes
    # of the linear map first, then the sign-consistent value.
    np.testing.assert_allclose(np.abs(td[..., THETA2]), np.abs(want), rtol=1e-9, atol=1e-12)
    sign = np.sign(np.sum(td[..., THETA2] * want))
    np.testing.assert_allclose(td[..., THETA2], sign * want, rtol=1e-9, atol=1e-12)


def test_flat_plane_theta15_rates_vanish():
    """Level modules moving horizontally over a plane, feet in the plane: θ̇15 = θ̈15 = 0 (Figs. 2.31, 2.40)."""
    rng = np.random.default_rng(8)
    n = 50
    x_c = np.broadcast_to(R1_X, (n, 2, 3)).copy()
    ms = module_state(x_c, np.zeros((n, 2, 3)))
    feet = R1_FEET + np.concatenate([rng.uniform(-0.02, 0.02, (n, 8, 2)), np.zeros((n, 8, 1))], -1)
    planar = lambda *s: np.concatenate([rng.uniform(-0.1, 0.1, (*s, 2)), np.zeros((*s, 1))], -1)  # noqa: E731
    tw = ModuleTwist(v_c=planar(n, 2), omega=np.zeros((n, 2, 3)))
    ac = ModuleAccel(a_c=planar(n, 2), alpha=np.zeros((n, 2, 3)))
    ik = leg_ik(P, ms, feet)
    r = leg_rates_accelerations(P, ik, tw, planar(n, 8), ac, planar(n, 8))
    # Away from the gimbal lock (|cθ16| > 0.02), where 1/cθ16 and 1/cθ16² amplify round-off.
    clear = np.abs(np.cos(ik.theta[..., THETA16])) > 0.02
    assert clear.mean() > 0.5
    np.testing.assert_allclose(r.theta_dot[..., THETA15][clear], 0.0, atol=1e-12)
    np.testing.assert_allclose(r.theta_ddot[..., THETA15][clear], 0.0, atol=1e-11)
    assert np.abs(r.theta_dot[..., THETA2]).max() > 0.1  # the legs do move


def _gimbal_locked():
    """Leg 1 with the foot link exactly vertical (θ19 + θ21 = π/2) under a level module."""
    ms = module_state(R1_X, np.zeros((2, 3)))
    ref = leg_ik(P, ms, R1_FEET).theta
    theta = ref.copy()
    theta[0, THETA21] = np.pi / 2 - theta[0, THETA19]
    feet = fk_foot(P, ms, theta)
    return ms, leg_ik(P, ms, feet)


def test_gimbal_lock_raises_unless_spherical_rates_are_skipped():
    _ms, ik = _gimbal_locked()
    tw = ModuleTwist(v_c=np.zeros((2, 3)) + 0.01, omega=np.zeros((2, 3)))
    with pytest.raises(SingularityError,
                       match=r'leg 1 theta16: cos\(theta16\) \(spherical-joint gimbal lock.* vanishes'):
        leg_rates(P, ik, tw, np.zeros((8, 3)))
    td = leg_rates(P, ik, tw, np.zeros((8, 3)), spherical=False)
    assert np.all(np.isnan(td[:, [THETA15, THETA16, THETA17]]))
    assert np.all(np.isfinite(np.delete(td, [THETA15, THETA16, THETA17], axis=1)))


def test_bad_rate_inputs():
    ms = module_state(R1_X, np.zeros((2, 3)))
    ik = leg_ik(P, ms, R1_FEET)
    tw = ModuleTwist(v_c=np.zeros((2, 3)), omega=np.zeros((2, 3)))
    with pytest.raises(ShapeError, match=re.escape('foot_vel: expected (..., 8, 3), got (8,)')):
        leg_rates(P, ik, tw, np.zeros(8))
    with pytest.raises(ShapeError, match=r'module_twists\.omega: non-finite'):
        leg_rates(P, ik, ModuleTwist(v_c=tw.v_c, omega=np.full((2, 3), np.nan)), np.zeros((8, 3)))
    with pytest.raises(ShapeError, match=r'foot_vel: expected leading shape \(\)'):
        leg_rates(P, ik, tw, np.zeros((3, 8, 3)))
    with pytest.raises(ShapeError, match=r'module_accs\.alpha: expected'):
        leg_accelerations(P, ik, tw, np.zeros((8, 3)), ModuleAccel(np.zeros((2, 3)), np.zeros(3)), np.zeros((8, 3)))


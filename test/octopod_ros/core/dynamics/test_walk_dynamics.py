"""Whole-walk inverse dynamics (Silva Rico (2009) §3.3, Appendix D) on the thesis example walk (3 m, 40 s, 100 Hz).

Checks every sample: global force and moment balance about the world origin ([D],
docs/decisions/octopod-dynamics-body-equations.md, static
and dynamic), the flat static total Σ F07 = (0, 0, 434.8006) N, swing τ1 = 0 on a level body, and
the inertial contribution (dynamic − static) against central finite differences of the total
linear and angular momentum computed from the kinematics' velocities on a fine time step.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core.dynamics.newton_euler import assemble
from octopod_ros.core.dynamics.walk_dynamics import (
    WalkDynamics,
    _slice_kin,
    walk_dynamics,
    walk_dynamics_both,
    walk_kinematics,
)
from octopod_ros.core.kinematics.fk import FOOT
from octopod_ros.core.kinematics.frames import ModuleState
from octopod_ros.core.params import THETA6, THETA19
from octopod_ros.core.planning.gait import feet_motion

from ...oracles import leg_potential, walk_case

TOL_F = 1e-9  # N (brief: balance to 1e-9)
TOL_M = 1e-9  # N m


@pytest.fixture(scope='module')
def walk():
    wc = walk_case()
    st, dy = walk_dynamics_both(wc.params, wc.plan, body_kin=wc.bk)
    return wc, st, dy


def _world_inertia_terms(R, I, w, al):
    """R I Rᵀ α + ω × (R I Rᵀ ω) with world ω, α; shapes (..., 3, 3) and (..., 3)."""
    Iw = lambda v: np.einsum('...ij,...jk,...lk,...l->...i', R, I, R, v)  # noqa: E731
    return Iw(al) + np.cross(w, Iw(w))


def _balance(p, bk, F07, *, static):
    g = np.array([0.0, 0.0, -p.g])
    m, mm = p.geom.m, p.module_mass()
    feet = bk.points[..., FOOT, :]
    force = F07.sum(axis=-2) + (m.sum() + mm.sum()) * g
    moment = (np.cross(feet, F07).sum(axis=-2) + np.cross(bk.r_G, m[..., None] * g).sum(axis=(-3, -2))
              + np.cross(bk.r_Gm, mm[:, None] * g).sum(axis=-2))
    if not static:
        force -= (m[..., None] * bk.a_G).sum(axis=(-3, -2)) + (mm[:, None] * bk.a_Gm).sum(axis=-2)
        moment -= (np.cross(bk.r_G, m[..., None] * bk.a_G).sum(axis=(-3, -2))
                   + np.cross(bk.r_Gm, mm[:, None] * bk.a_Gm).sum(axis=-2)
                   + _world_inertia_terms(bk.R, p.geom.I_cg, bk.omega, bk.alpha).sum(axis=(-3, -2))
                   + _world_inertia_terms(bk.R_m, p.module_inertia(), bk.omega_m, bk.alpha_m).sum(axis=-2))
    return force, moment


def test_shapes_and_residuals(walk):
    wc, st, dy = walk
    n = wc.plan.t.shape[0]
    assert n == 4001
    for res, static in ((st, True), (dy, False)):
        assert isinstance(res, WalkDynamics)
        assert res.static is static
        assert res.tau.shape == (n, 8, 3) and res.F07.shape == (n, 8, 3) and res.F12.shape == (n, 3)
        assert res.solution.x.shape == (n, 342)
        assert np.max(res.residual) < 1e-10
    assert np.all(wc.plan.stance.sum(axis=1) == 6)  # the thesis gait: two swing legs at every sample


@pytest.mark.parametrize('static', [True, False])
def test_global_balance_every_sample(walk, static):
    wc, st, dy = walk
    res = st if static else dy
    force, moment = _balance(wc.params, wc.bk, res.F07, static=static)
    assert np.max(np.abs(force)) < TOL_F
    assert np.max(np.abs(moment)) < TOL_M
    assert np.all(res.F07[~wc.plan.stance] == 0.0)


def test_static_flat_total_and_swing_tau1(walk):
    wc, st, dy = walk
    np.testing.assert_allclose(st.F07.sum(axis=1), np.broadcast_to([0.0, 0.0, 434.8006], (4001, 3)),
                               atol=5e-5)
    np.testing.assert_allclose(st.F07.sum(axis=1)[:, 2], 44.322180367942 * 9.81, rtol=0, atol=1e-9)
    swing = ~wc.plan.stance
    np.testing.assert_allclose(st.tau[..., 0][swing], 0.0, atol=1e-9)  # level body (thesis §3.3.2, Figs. 3.20–3.22)
    assert np.max(np.abs(dy.tau[..., 0][swing])) > 1e-3  # inertia makes them non-zero (thesis Figs. 3.23–3.24)


def _fine_plan(plan, t):
    """The plan's own body path and gait evaluated at arbitrary times t (for finite differences)."""
    body = plan.path.motion(t)
    feet = feet_motion(plan.gait, plan.config.gait, body.s, body.s_d, body.s_dd)
    return SimpleNamespace(t=t, x=body.x, v=body.v, a=body.a, R=body.R, omega=body.omega, alpha=body.alpha,
                           feet_p=feet.p, feet_v=feet.v, feet_a=feet.a, stance=feet.stance)


def _momentum(p, bk):
    """Total linear momentum and angular momentum about the world origin from the velocities."""
    m, mm = p.geom.m, p.module_mass()
    P = (m[..., None] * bk.v_G).sum(axis=(-3, -2)) + (mm[:, None] * bk.v_Gm).sum(axis=-2)
    Iw = lambda R, I, w: np.einsum('...ij,...jk,...lk,...l->...i', R, I, R, w)  # noqa: E731
    H = (np.cross(bk.r_G, m[..., None] * bk.v_G).sum(axis=(-3, -2))
         + np.cross(bk.r_Gm, mm[:, None] * bk.v_Gm).sum(axis=-2)
         + Iw(bk.R, p.geom.I_cg, bk.omega).sum(axis=(-3, -2)) + Iw(bk.R_m, p.module_inertia(), bk.omega_m).sum(axis=-2))
    return P, H


def test_inertial_contribution_equals_momentum_rate(walk):
    """dynamic − static: Σ ΔF07 = dP/dt and Σ d0 × ΔF07 = dH_O/dt (finite differences, h = 1e-4 s)."""
    wc, st, dy = walk
    p, plan = wc.params, wc.plan
    prog = plan.progress.max(axis=1)
    # mid-swing samples (largest inertial effect, the stance set constant over ±h), plus a stance-only pick
    picks = np.flatnonzero((prog > 0.3) & (prog < 0.7))[::150][:8]
    assert picks.size >= 5
    h = 1e-4
    feet = wc.bk.points[..., FOOT, :]
    checked = 0
    for k in picks:
        t = plan.t[k] + np.array([-h, 0.0, h])
        fine = _fine_plan(plan, t)
        assert np.array_equal(fine.stance[1], plan.stance[k])
        np.testing.assert_allclose(fine.feet_p[1], plan.feet_p[k], atol=1e-12)
        bk = walk_kinematics(p, fine)
        P, H = _momentum(p, bk)
        dP, dH = (P[2] - P[0]) / (2 * h), (H[2] - H[0]) / (2 * h)
        dF = dy.F07[k] - st.F07[k]
        np.testing.assert_allclose(dF.sum(axis=0), dP, rtol=0, atol=1e-5 * max(1.0, np.abs(dP).max()))
        np.testing.assert_allclose(np.cross(feet[k], dF).sum(axis=0), dH, rtol=0,
                                   atol=1e-5 * max(1.0, np.abs(dH).max()))
        checked += np.abs(dP).max() > 1.0
    assert checked >= 3  # the comparison involves sizeable inertial forces


def test_walk_dynamics_single_mode_and_chunks(walk):
    wc, st, dy = walk
    sub = SimpleNamespace(**{k: getattr(wc.plan, k)[:250] for k in
                             ('t', 'x', 'v', 'a', 'R', 'omega', 'alpha', 'feet_p', 'feet_v', 'feet_a', 'stance')})
    dyn = walk_dynamics(wc.params, sub, static=False, chunk=77)
    np.testing.assert_allclose(dyn.solution.x, dy.solution.x[:250], rtol=0, atol=1e-9)
    sta = walk_dynamics(wc.params, sub, static=True, chunk=1000)
    np.testing.assert_allclose(sta.tau, st.tau[:250], rtol=0, atol=1e-9)
    assert not dyn.static and sta.static
    with pytest.raises(ParameterError, match=r'chunk: expected >= 1, got 0'):
        walk_dynamics(wc.params, sub, static=True, chunk=0)


def test_rank_and_virtual_work_along_walk(walk):
    """rank(A) = 309, null space 33, and static swing τ2, τ3 = ∂V/∂θ6, ∂V/∂θ19 at walk samples."""
    wc, st, _dy = walk
    p, plan = wc.params, wc.plan
    h = 1e-5
    for k in np.linspace(0, plan.t.size - 1, 5).astype(int):
        A, _ = assemble(p, _slice_kin(wc.bk, slice(k, k + 1)), plan.stance[k:k + 1], static=True)
        sv = np.linalg.svd(A[0], compute_uv=False)
        assert A.shape[1:] == (309, 342)
        assert int(np.sum(sv > 1e-10 * sv[0])) == 309
        ms = ModuleState(x_c=plan.x[k], R=plan.R[k])
        theta = wc.ik.theta[k]
        for leg in np.flatnonzero(~plan.stance[k]):
            q6, q19 = theta[leg, THETA6], theta[leg, THETA19]
            V = lambda a, b: leg_potential(p, ms, theta, leg, a, b)  # noqa: B023, E731
            dV6 = (V(q6 + h, q19) - V(q6 - h, q19)) / (2 * h)
            dV19 = (V(q6, q19 + h) - V(q6, q19 - h)) / (2 * h)
            np.testing.assert_allclose(st.tau[k, leg, 1:], [dV6, dV19], rtol=0, atol=2e-8)

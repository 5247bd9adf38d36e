"""The project's octopod inverse dynamics against the Pinocchio tree + constraint-wrench oracle.

The oracle (test/octopod_ros/oracles/pinocchio_octopod.py) shares no dynamics code with the project:
Pinocchio's own forward kinematics and RNEA with external constraint wrenches, closed loops by a
6-D weld on a massless θ21 body, stance feet by 3-D point forces. It minimises the same norm as the
thesis (all 342 joint-wrench components, each at its own joint point) over its own equilibrium set,
so the whole x must agree; the null-space-free quantities (swing-leg torques, total foot force and
moment, residuals) are checked separately as well. Inputs: the project's plan and IK angles/rates.
"""

from __future__ import annotations

import numpy as np
import pytest

from octopod_ros.core.dynamics.walk_dynamics import walk_dynamics_both
from octopod_ros.core.params import THETA2, THETA6, THETA9, THETA12, THETA19, THETA21

from ...oracles import walk_case
from ...oracles.pinocchio_octopod import build_tree, solve_oracle, tree_state

pytestmark = [pytest.mark.slow]

TOL = 1e-8  # brief: oracle agreement ≤ 1e-8 along a walk
LEG_Q = [THETA2, THETA6, THETA19, THETA9, THETA12, THETA21]  # oracle joint order


@pytest.fixture(scope='module')
def walk():
    wc = walk_case()
    st, dy = walk_dynamics_both(wc.params, wc.plan, body_kin=wc.bk)
    return wc, st, dy, build_tree(wc.params)


def _samples(plan, n=12):
    """Spread over the walk, half of them mid-swing (largest inertial terms)."""
    prog = plan.progress.max(axis=1)
    mid = np.flatnonzero((prog > 0.35) & (prog < 0.65))
    rng = np.random.default_rng(2009)
    picks = np.r_[np.linspace(0, plan.t.size - 1, n // 2).astype(int), rng.choice(mid, n - n // 2, replace=False)]
    return np.unique(picks)


def _oracle(wc, tree, k, *, static):
    plan, ik, rates = wc.plan, wc.ik, wc.rates
    z = np.zeros((2, 3))
    ql = ik.theta[k][:, LEG_Q]
    if static:
        q, v, a = tree_state(tree, plan.x[k], plan.R[k], z, z, z, z, ql, 0 * ql, 0 * ql)
    else:
        q, v, a = tree_state(tree, plan.x[k], plan.R[k], plan.v[k], plan.omega[k], plan.a[k], plan.alpha[k], ql,
                             rates.theta_dot[k][:, LEG_Q], rates.theta_ddot[k][:, LEG_Q])
    return solve_oracle(tree, q, v, a, plan.stance[k], None if static else plan.feet_a[k])


@pytest.mark.parametrize('static', [True, False])
def test_oracle_agreement_along_walk(walk, static):
    wc, st, dy, tree = walk
    res = st if static else dy
    for k in _samples(wc.plan):
        o = _oracle(wc, tree, k, static=static)
        stance = wc.plan.stance[k]
        # oracle self-checks: equilibrium residual, kinematic inputs consistent (closure, feet)
        assert np.max(np.abs(o.tau_passive)) < 1e-9
        np.testing.assert_allclose(o.feet, wc.plan.feet_p[k], atol=1e-9)
        assert np.max(np.abs(o.drift)) < 1e-7
        # null-space-free quantities
        np.testing.assert_allclose(res.tau[k][~stance], o.tau[~stance], rtol=0, atol=TOL)
        np.testing.assert_allclose(res.F07[k].sum(axis=0), o.F07.sum(axis=0), rtol=0, atol=TOL)
        np.testing.assert_allclose(np.cross(o.feet, res.F07[k]).sum(axis=0),
                                   np.cross(o.feet, o.F07).sum(axis=0), rtol=0, atol=TOL)
        assert res.residual[k] < 1e-10
        # the same minimum-norm point: every joint wrench, stance torques and foot forces included
        np.testing.assert_allclose(res.solution.x[k], o.x, rtol=0, atol=TOL)


def test_dynamic_minus_static_is_pinocchio_momentum_rate(walk):
    """Σ ΔF07 = dP/dt and Σ d0 × ΔF07 = dH_O/dt with Pinocchio's centroidal momentum rate."""
    wc, st, dy, tree = walk
    big = 0.0
    for k in _samples(wc.plan):
        o = _oracle(wc, tree, k, static=False)
        dF = dy.F07[k] - st.F07[k]
        np.testing.assert_allclose(dF.sum(axis=0), o.momentum_rate[:3], rtol=0, atol=TOL)
        np.testing.assert_allclose(np.cross(o.feet, dF).sum(axis=0), o.momentum_rate[3:], rtol=0, atol=TOL)
        swing = ~wc.plan.stance[k]
        o_st = _oracle(wc, tree, k, static=True)
        np.testing.assert_allclose((dy.tau[k] - st.tau[k])[swing], (o.tau - o_st.tau)[swing], rtol=0, atol=TOL)
        big = max(big, float(np.abs(o.momentum_rate[:3]).max()))
    assert big > 1.0  # sizeable inertial forces were compared

"""Model checks of the MuJoCo plant against the project's own (oracle-verified) core.

* The MJCF is generated from the description object: every body's mass, CG and inertia tensor
  in MuJoCo equal the description's, and a changed description changes the model.
* FK: for planned configurations of the thesis walk (and a tilted pose), MuJoCo's foot sites and
  module frames equal the plan / the project's FK to 1e-9 m / 1e-9 rad, loop closures to 1e-9 m.
* Dynamics consistency: feet free, the project's 24 torques and foot forces F07 as inputs, MuJoCo's
  M, bias forces and loop Jacobian with the loops solved exactly give the planned accelerations
  to 1e-6 relative (static and dynamic samples) — and a perturbed torque or force is detected.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from octopod_ros.core import (
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    default_params,
    fk_foot,
    fk_foot_upper,
    walk_dynamics_both,
)
from octopod_ros.core.params import replace
from octopod_ros.core.plant import build_plant_model, loop_forward_dynamics, tree_state

from ...oracles import r1_case, walk_case

pytestmark = [pytest.mark.plant]

FK_TOL = 1e-9
REL_TOL = 1e-6


@pytest.fixture(scope='module')
def walk():
    wc = walk_case()
    st, dy = walk_dynamics_both(wc.params, wc.plan, body_kin=wc.bk)
    return wc, st, dy, build_plant_model(wc.params, wc.plan.config.surface)


def _samples(wc, n=10):
    """Half evenly spread over the walk, half the ticks of the largest joint accelerations (one per
    0.5 s window, so they fall in different swings)."""
    even = np.linspace(0, wc.plan.n - 1, n // 2).astype(int)
    peak = np.abs(wc.rates.theta_ddot).max(axis=(1, 2))
    windows = peak[:wc.plan.n // 50 * 50].reshape(-1, 50)
    best = np.argsort(windows.max(axis=1))[::-1][:n - n // 2]
    return np.unique(np.r_[even, best * 50 + windows[best].argmax(axis=1)])


def _planned(wc, pm, k, *, static):
    plan, ik, rates = wc.plan, wc.ik, wc.rates
    ms = ModuleState(x_c=plan.x[k], R=plan.R[k])
    if static:
        return tree_state(pm, ms, ik.theta[k])
    return tree_state(pm, ms, ik.theta[k], ModuleTwist(v_c=plan.v[k], omega=plan.omega[k]), rates.theta_dot[k],
                      ModuleAccel(a_c=plan.a[k], alpha=plan.alpha[k]), rates.theta_ddot[k])


def test_mass_properties_come_from_the_description(walk):
    pm = walk[3]
    p, m = pm.params, pm.model
    for i in range(8):
        for k, name in enumerate(('b3', 'b4', 'b5', 'b6', 'b7')):
            body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f'leg{i + 1}_{name}')
            assert m.body_mass[body] == pytest.approx(p.geom.m[i, k], rel=1e-15)
            np.testing.assert_allclose(m.body_ipos[body], p.geom.c[i, k], rtol=0, atol=1e-15)
            # MuJoCo stores the tensor in principal axes: rebuild it in the body frame
            Rq = np.empty(9)
            mujoco.mju_quat2Mat(Rq, m.body_iquat[body])
            Rq = Rq.reshape(3, 3)
            np.testing.assert_allclose(Rq @ np.diag(m.body_inertia[body]) @ Rq.T, p.geom.I_cg[i, k], rtol=0, atol=1e-15)
    assert float(m.body_subtreemass[1]) == pytest.approx(p.total_mass, rel=1e-14)
    heavier = replace(p, L_s=0.25)
    pm2 = build_plant_model(heavier, 'z')
    body2 = mujoco.mj_name2id(pm2.model, mujoco.mjtObj.mjOBJ_BODY, 'module2')
    np.testing.assert_allclose(pm2.model.body_pos[body2], [-0.25, 0.0, 0.0], atol=1e-15)


def _fk_errors(pm, ms, theta, feet):
    data = mujoco.MjData(pm.model)
    qpos, _, _ = tree_state(pm, ms, theta)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(pm.model, data)
    mj_feet = data.site_xpos[pm.foot_site]
    loop = data.site_xpos[pm.loop_site[:, 0]] - data.site_xpos[pm.loop_site[:, 1]]
    x = np.stack([data.xpos[pm.module_body[0]], data.site_xpos[pm.module2_cg]])
    R = data.xmat[pm.module_body].reshape(2, 3, 3)
    return (np.abs(mj_feet - feet).max(), np.abs(loop).max(), np.abs(x - ms.x_c).max(), np.abs(R - ms.R).max(),
            mj_feet)


def test_fk_matches_the_plan_along_the_walk(walk):
    wc, _, _, pm = walk
    plan = wc.plan
    ks = np.r_[np.arange(0, plan.n, 37), _samples(wc)]
    worst = np.zeros(4)
    for k in ks:
        ms = ModuleState(x_c=plan.x[k], R=plan.R[k])
        *err, mj_feet = _fk_errors(pm, ms, wc.ik.theta[k], plan.feet_p[k])
        worst = np.maximum(worst, err)
        # and the project's own FK of both chains
        np.testing.assert_allclose(mj_feet, fk_foot(wc.params, ms, wc.ik.theta[k]), rtol=0, atol=FK_TOL)
        np.testing.assert_allclose(mj_feet, fk_foot_upper(wc.params, ms, wc.ik.theta[k]), rtol=0, atol=FK_TOL)
    feet_err, loop_err, x_err, R_err = worst
    assert feet_err <= FK_TOL
    assert loop_err <= FK_TOL
    assert x_err <= FK_TOL
    assert R_err <= FK_TOL


def test_fk_of_a_tilted_pose():
    """Pose R2 (tilted module 1, docs/decisions/octopod-kinematics-reference-pose.md): exercises the quaternion maps of
    the free and ball joints."""
    case = r1_case(euler1=(0.03, -0.02, 0.05))
    pm = build_plant_model(case.params, 'z')
    feet = fk_foot(case.params, case.ms, case.ik.theta)
    *err, _ = _fk_errors(pm, case.ms, case.ik.theta, feet)
    assert max(err) <= FK_TOL


def _relative_error(pm, qpos, qvel, qacc_plan, tau, F07, g):
    qacc = loop_forward_dynamics(pm, qpos, qvel, tau, F07)
    scale = max(float(np.abs(qacc_plan).max()), g)  # static samples: relative to gravity
    return float(np.abs(qacc - qacc_plan).max()) / scale


@pytest.mark.parametrize('static', [True, False])
def test_forward_dynamics_gives_the_planned_accelerations(walk, static):
    wc, st, dy, pm = walk
    res = st if static else dy
    g = wc.params.g
    biggest = 0.0
    for k in _samples(wc):
        qpos, qvel, qacc = _planned(wc, pm, k, static=static)
        err = _relative_error(pm, qpos, qvel, qacc, res.tau[k], res.F07[k], g)
        assert err <= REL_TOL, f'tick {k}: relative q̈ error {err:.3g}'
        biggest = max(biggest, float(np.abs(qacc).max()))
    if not static:
        assert biggest > 50.0  # mid-swing samples: large accelerations were compared


def test_perturbed_torque_or_force_is_detected(walk):
    """The check is real: 1 mN m on any one drive, or 10 mN on one foot force, fails it."""
    wc, _, dy, pm = walk
    k = int(_samples(wc)[-1])
    qpos, qvel, qacc = _planned(wc, pm, k, static=False)
    g = wc.params.g
    assert _relative_error(pm, qpos, qvel, qacc, dy.tau[k], dy.F07[k], g) <= REL_TOL
    for leg in range(8):
        for j in range(3):
            tau = dy.tau[k].copy()
            tau[leg, j] += 1e-3
            assert _relative_error(pm, qpos, qvel, qacc, tau, dy.F07[k], g) > 10 * REL_TOL, (leg, j)
    stance = np.flatnonzero(wc.plan.stance[k])
    F07 = dy.F07[k].copy()
    F07[stance[0], 0] += 1e-2
    assert _relative_error(pm, qpos, qvel, qacc, dy.tau[k], F07, g) > 10 * REL_TOL


def test_loop_forward_dynamics_batch_equals_single_calls(walk):
    wc, _, dy, pm = walk
    ks = _samples(wc, n=4)
    states = [_planned(wc, pm, k, static=False) for k in ks]
    qpos, qvel = np.stack([s[0] for s in states]), np.stack([s[1] for s in states])
    batch = loop_forward_dynamics(pm, qpos, qvel, dy.tau[ks], dy.F07[ks])
    for row, k, (q, v, _) in zip(batch, ks, states, strict=True):
        np.testing.assert_array_equal(row, loop_forward_dynamics(pm, q, v, dy.tau[k], dy.F07[k]))


def test_tree_state_shape_errors(walk):
    pm = walk[3]
    p = default_params()
    case = r1_case(p)
    with pytest.raises(ValueError, match=r'theta: expected \(\.\.\., 8, 9\), got \(8, 8\)'):
        tree_state(pm, case.ms, np.zeros((8, 8)))
    with pytest.raises(ValueError, match='theta: leading shape'):
        tree_state(pm, case.ms, np.zeros((2, 8, 9)))
    with pytest.raises(ValueError, match=r'tau: expected \(\.\.\., 8, 3\)'):
        loop_forward_dynamics(pm, np.zeros(pm.nq), np.zeros(pm.nv), np.zeros(24), np.zeros((8, 3)))

"""Octopod Newton–Euler assembly (Silva Rico (2009) §3.2–3.3) checked with the dense lstsq solution.

The structured solver is not used here (see test_min_norm.py): every solution is
``numpy.linalg.lstsq(A, b)`` of the dense system, so these tests check the assembly alone.
References: the thesis counts (§3.3: 252 + 57 rows, 342 unknowns), global balance / virtual work /
symmetry [D] (docs/decisions/octopod-dynamics-body-equations.md,
octopod-dynamics-pinocchio-oracle.md); virtual work uses the
kinematics engineer's forward five-bar (octopod_ros.core.kinematics.fk), not the dynamics.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError, ShapeError
from octopod_ros.core.dynamics.newton_euler import (
    F12_COL,
    NEKinematics,
    assemble,
    assemble_blocks,
    assemble_rhs,
    free_mask,
    to_dense,
    unknown_index,
)
from octopod_ros.core.kinematics.fk import FOOT, joint_points
from octopod_ros.core.params import THETA6, THETA19, BodyMass, default_params

from ...oracles import leg_potential, r1_case

SWING = np.array([True, False, True, True, True, True, False, True])  # legs 2 and 7 in the air
ALL_DOWN = np.ones(8, dtype=bool)
WEIGHT = 434.8006  # N, docs/decisions/octopod-kinematics-reference-pose.md [D] (printed to 4 decimals)


def _lstsq(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.lstsq(A, b, rcond=None)[0]


def _unpack(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    w = x[:F12_COL].reshape(8, 7, 6)
    tau = np.stack([w[:, 0, 5], w[:, 1, 4], w[:, 2, 4]], axis=-1)
    return tau, w[:, 6, :3]


@pytest.fixture(scope='module')
def r1():
    return r1_case()


@pytest.fixture(scope='module')
def r2():
    return r1_case(euler1=(0.03, -0.02, 0.05))


# ---------------------------------------------------------------------------- counts (thesis §3.3)
@pytest.mark.parametrize(('stance', 'rows', 'null'), [(SWING, 309, 33), (ALL_DOWN, 303, 39)])
def test_rank_and_null_space(r1, r2, stance, rows, null):
    for case in (r1, r2):
        A, b = assemble(case.params, case.bk, stance, static=True)
        assert A.shape == (rows, 342)
        assert b.shape == (rows,)
        sv = np.linalg.svd(A, compute_uv=False)
        rank = int(np.sum(sv > sv[0] * 1e-10))
        assert rank == rows  # full row rank [D] (docs/decisions/octopod-dynamics-system-layout.md)
        assert 342 - rank == null
        assert sv[-1] / sv[0] > 1e-4  # well separated from rank deficiency (cond ≈ 2e2)


def test_layout_constraint_rows_are_identity_rows(r1):
    A, b = assemble(r1.params, r1.bk, SWING, static=True)
    con = A[252:]
    assert np.all(b[252:] == 0.0)
    assert np.all(np.count_nonzero(con, axis=1) == 1)
    cols = np.argmax(con != 0.0, axis=1)
    expect = []
    for leg in range(1, 9):
        expect += [unknown_index(leg, 'F_46', 4), unknown_index(leg, 'F_57', 4),
                   unknown_index(leg, 'F_67', 4)] + [unknown_index(leg, 'F_07', k) for k in (3, 4, 5)]
    expect += [F12_COL + 3, F12_COL + 4, F12_COL + 5]
    expect += [unknown_index(2, 'F_07', k) for k in range(3)] + [unknown_index(7, 'F_07', k) for k in range(3)]
    np.testing.assert_array_equal(cols, expect)
    mask = free_mask(SWING)
    np.testing.assert_array_equal(np.flatnonzero(mask == 0.0), np.sort(expect))


def test_body_rows_touch_only_their_wrenches(r1):
    """Body 4i of leg 3 involves F_T34,3 and F_46,3 only (thesis §3.2.4)."""
    A, _ = assemble(r1.params, r1.bk, SWING, static=True)
    rows = A[12 + 30 * 2 + 6:12 + 30 * 2 + 12]
    cols = np.flatnonzero(np.any(rows != 0.0, axis=0))
    lo34, lo46 = unknown_index(3, 'F_T34', 0), unknown_index(3, 'F_46', 0)
    assert set(cols) <= set(range(lo34, lo34 + 6)) | set(range(lo46, lo46 + 6))
    np.testing.assert_array_equal(rows[:, lo34:lo34 + 6], np.eye(6))


# ------------------------------- global balance [D] (docs/decisions/octopod-dynamics-body-equations.md)
def _gravity_world(case) -> tuple[np.ndarray, np.ndarray]:
    """Total weight force and its moment about the world origin from the body CGs."""
    p, bk = case.params, case.bk
    g = np.array([0.0, 0.0, -p.g])
    m_leg = p.geom.m  # (8, 5)
    force = (m_leg.sum() + p.module_mass().sum()) * g
    moment = (np.cross(bk.r_G, m_leg[..., None] * g).sum(axis=(0, 1))
              + np.cross(bk.r_Gm, p.module_mass()[:, None] * g).sum(axis=0))
    return force, moment


@pytest.mark.parametrize('stance', [SWING, ALL_DOWN])
@pytest.mark.parametrize('case_name', ['r1', 'r2'])
def test_static_global_balance(request, case_name, stance):
    case = request.getfixturevalue(case_name)
    A, b = assemble(case.params, case.bk, stance, static=True)
    x = _lstsq(A, b)
    assert np.linalg.norm(A @ x - b) < 1e-10
    _, F07 = _unpack(x)
    feet = joint_points(case.params, case.ms, case.ik.theta)[:, FOOT, :]
    w_force, w_moment = _gravity_world(case)
    np.testing.assert_allclose(F07.sum(axis=0) + w_force, 0.0, atol=1e-9)
    np.testing.assert_allclose(np.cross(feet, F07).sum(axis=0) + w_moment, 0.0, atol=1e-9)
    np.testing.assert_allclose(F07[~stance], 0.0, atol=1e-12)
    if case_name == 'r1':
        np.testing.assert_allclose(F07.sum(axis=0), [0.0, 0.0, WEIGHT], atol=5e-5)
        assert abs(F07.sum(axis=0)[2] - 44.322180367942 * 9.81) < 1e-9


# --------------------------------- virtual work [D] (docs/decisions/octopod-dynamics-pinocchio-oracle.md)
@pytest.mark.parametrize('case_name', ['r1', 'r2'])
def test_swing_torques_equal_virtual_work(request, case_name):
    case = request.getfixturevalue(case_name)
    A, b = assemble(case.params, case.bk, SWING, static=True)
    tau, _ = _unpack(_lstsq(A, b))
    h = 1e-5
    for leg in np.flatnonzero(~SWING):
        q6, q19 = case.ik.theta[leg, THETA6], case.ik.theta[leg, THETA19]
        dV6 = (leg_potential(case.params, case.ms, case.ik.theta, leg, q6 + h, q19)
               - leg_potential(case.params, case.ms, case.ik.theta, leg, q6 - h, q19)) / (2 * h)
        dV19 = (leg_potential(case.params, case.ms, case.ik.theta, leg, q6, q19 + h)
                - leg_potential(case.params, case.ms, case.ik.theta, leg, q6, q19 - h)) / (2 * h)
        assert abs(tau[leg, 1]) > 0.05  # not a trivially zero torque
        np.testing.assert_allclose(tau[leg, 1:], [dV6, dV19], rtol=0, atol=2e-8)
    if case_name == 'r1':
        np.testing.assert_allclose(tau[~SWING, 0], 0.0, atol=1e-11)  # level body: τ1 = 0 (thesis Figs. 3.20–3.22)
    else:
        assert np.max(np.abs(tau[~SWING, 0])) > 1e-4  # tilted: gravity has a moment about the hip axis


# ------------------------------------- symmetry [D] (docs/decisions/octopod-dynamics-pinocchio-oracle.md)
def _symmetric_params():
    """Thesis robot with the sub-1e-8 left/right asymmetries of body 3i removed (y-CG, I_xy, I_yz)."""
    p = default_params()
    b3 = p.legs[0].bodies[0]
    I = np.array(b3.I)
    I[0, 1] = I[1, 0] = I[1, 2] = I[2, 1] = 0.0
    sym3 = BodyMass(m=b3.m, c=(b3.c[0], 0.0, b3.c[2]), I=tuple(map(tuple, I)))
    legs = tuple(dataclasses.replace(leg, bodies=(sym3, *leg.bodies[1:])) for leg in p.legs)
    return dataclasses.replace(p, legs=legs)


@pytest.mark.parametrize(('params', 'atol'), [(None, 1e-6), ('symmetric', 1e-10)])
def test_left_right_symmetry_all_feet_down(params, atol):
    p = _symmetric_params() if params == 'symmetric' else default_params()
    case = r1_case(p)
    A, b = assemble(p, case.bk, ALL_DOWN, static=True)
    tau, F07 = _unpack(_lstsq(A, b))
    left, right = np.arange(0, 8, 2), np.arange(1, 8, 2)
    np.testing.assert_allclose(F07[left, 2], F07[right, 2], atol=atol)
    np.testing.assert_allclose(tau[left, 1:], tau[right, 1:], atol=atol)
    np.testing.assert_allclose(tau[left, 0], -tau[right, 0], atol=atol)
    np.testing.assert_allclose(F07[left, 1], -F07[right, 1], atol=atol)
    assert np.min(np.abs(tau[:, 0])) > 1e-3  # stance τ1 are genuinely non-zero


# ---------------------------------------------------------------------------- options and errors
def test_inertia_reference_changes_dynamic_rhs_only():
    # the tables read as I_O (docs/decisions/octopod-kinematics-inertia-reference.md)
    wc_params = default_params(inertia_reference='frame_origin')
    case = r1_case()
    rng = np.random.default_rng(7)
    kin = case.bk
    moving = kin._replace(omega=rng.normal(size=(8, 5, 3)), alpha=rng.normal(size=(8, 5, 3)))
    s_cg = assemble_rhs(case.params, moving, static=True)
    s_or = assemble_rhs(wc_params, moving, static=True)
    # docs/decisions/octopod-kinematics-inertia-reference.md: no effect on statics
    np.testing.assert_array_equal(s_cg[1], s_or[1])
    d_cg = assemble_rhs(case.params, moving, static=False)[1].reshape(8, 5, 6)
    d_or = assemble_rhs(wc_params, moving, static=False)[1].reshape(8, 5, 6)
    np.testing.assert_array_equal(d_cg[..., :3], d_or[..., :3])  # forces unchanged
    # moments differ by (I_G,cg − I_G,origin) α + ω × (ΔI ω) in body axes
    R = kin.R
    w = np.einsum('...ji,...j->...i', R, moving.omega)
    a = np.einsum('...ji,...j->...i', R, moving.alpha)
    dI = case.params.geom.I_cg - wc_params.geom.I_cg
    expect = np.einsum('...ij,...j->...i', dI, a) + np.cross(w, np.einsum('...ij,...j->...i', dI, w))
    np.testing.assert_allclose(d_cg[..., 3:] - d_or[..., 3:], expect, rtol=1e-12, atol=1e-15)
    assert np.max(np.abs(expect)) > 1e-4


def test_static_rhs_ignores_motion(r1):
    kin = r1.bk
    rng = np.random.default_rng(3)
    moving = kin._replace(a_G=rng.normal(size=(8, 5, 3)), a_Gm=rng.normal(size=(2, 3)))
    A0, b0 = assemble(r1.params, kin, SWING, static=True)
    A1, b1 = assemble(r1.params, moving, SWING, static=True)
    np.testing.assert_array_equal(A0, A1)
    np.testing.assert_array_equal(b0, b1)
    _, b2 = assemble(r1.params, moving, SWING, static=False)
    assert np.max(np.abs(b2 - b1)) > 0.1


def test_batch_equals_single(r1, r2):
    kins = [c.bk for c in (r1, r2)]
    batch = NEKinematics(*(np.stack(f) for f in zip(*kins, strict=True)))
    stance = np.stack([SWING, SWING[::-1]])
    A, b = assemble(r1.params, batch, stance)
    for k in range(2):
        Ak, bk = assemble(r1.params, kins[k], stance[k])
        np.testing.assert_array_equal(A[k], Ak)
        np.testing.assert_array_equal(b[k], bk)


def test_errors(r1):
    with pytest.raises(ShapeError, match=r'stance_mask: expected a bool array'):
        assemble(r1.params, r1.bk, np.ones(8))
    with pytest.raises(ShapeError, match=r'stance_mask: expected \(\.\.\., 8\), got \(7,\)'):
        assemble(r1.params, r1.bk, np.ones(7, dtype=bool))
    with pytest.raises(ParameterError, match=r'body_kin: expected a BodyKinematics'):
        assemble(r1.params, object(), SWING)
    kin = r1.bk
    bad = kin._replace(a_G=np.full((8, 5, 3), np.nan))
    with pytest.raises(ShapeError, match=r'body_kin\.a_G: non-finite'):
        assemble(r1.params, bad, SWING)
    batch = NEKinematics(*(np.stack([f, f]) for f in kin))
    blocks = assemble_blocks(r1.params, batch, np.stack([SWING, ALL_DOWN]))
    with pytest.raises(ShapeError, match=r'same number of swing legs'):
        to_dense(blocks)
    with pytest.raises(ParameterError, match=r"slot: unknown 'F_99'"):
        unknown_index(1, 'F_99', 0)
    with pytest.raises(ParameterError, match=r'leg: expected 1\.\.8, got 9'):
        unknown_index(9, 'F_07', 0)

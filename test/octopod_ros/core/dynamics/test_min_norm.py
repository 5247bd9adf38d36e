"""Structured minimum-norm solver (Silva Rico (2009) eq. 3.68 = Appendix D eq. D.7) against dense numpy references.

References: ``numpy.linalg.lstsq`` (SVD, minimum-norm least squares), ``numpy.linalg.pinv`` and
the literal ``Aᵀ (A Aᵀ)⁻¹ b`` of the thesis, on the R1/R2 cases at rest and on seeded random
moving states (random rates and accelerations) — required agreement 1e-9 relative.
"""

from __future__ import annotations

import numpy as np
import pytest

from closed_chain_sim.core.errors import ShapeError, SingularityError
from octopod_ros.core.dynamics.min_norm import DynamicsSolution, residual_norm, solve_min_norm, solve_min_norm_many
from octopod_ros.core.dynamics.newton_euler import (
    F12_COL,
    NEKinematics,
    assemble_blocks,
    assemble_rhs,
    to_dense,
    unknown_index,
)

from ...oracles import r1_case
from ...oracles.schur_min_norm import schur_min_norm

# the library solver and the independent Schur route of the test oracles
SOLVERS = {'tree': solve_min_norm, 'schur': schur_min_norm}

SWING = np.array([True, False, True, True, True, True, False, True])
STANCES = {
    'legs 2, 7 up': SWING,
    'all down': np.ones(8, dtype=bool),
    'legs 3, 5 up': np.array([True, True, False, True, False, True, True, True]),
}
REL = 1e-9


@pytest.fixture(scope='module')
def states():
    """R1, R2 at rest and 4 seeded random moving states around them (dynamic right-hand sides)."""
    rng = np.random.default_rng(20090)
    base = [r1_case().bk, r1_case(euler1=(0.03, -0.02, 0.05)).bk]
    out = list(base)
    for k in range(4):
        kin = base[k % 2]
        out.append(kin._replace(
            omega_m=rng.normal(scale=0.3, size=(2, 3)), alpha_m=rng.normal(size=(2, 3)),
            a_Gm=rng.normal(size=(2, 3)), omega=rng.normal(scale=2.0, size=(8, 5, 3)),
            alpha=rng.normal(scale=5.0, size=(8, 5, 3)), a_G=rng.normal(scale=2.0, size=(8, 5, 3))))
    return out


@pytest.mark.slow
@pytest.mark.parametrize('method', ['tree', 'schur'])
@pytest.mark.parametrize('stance_name', list(STANCES))
def test_equals_dense_lstsq_pinv_and_thesis_formula(states, stance_name, method):
    p = r1_case().params
    stance = STANCES[stance_name]
    for kin in states:
        for static in (True, False):
            blocks = assemble_blocks(p, kin, stance, static=static)
            A, b = to_dense(blocks)
            x_ref = np.linalg.lstsq(A, b, rcond=None)[0]
            scale = np.linalg.norm(x_ref)
            for refine in (False, True):
                sol = SOLVERS[method](blocks, refine=refine)
                assert np.linalg.norm(sol.x - x_ref) <= REL * scale
                np.testing.assert_allclose(sol.residual, np.linalg.norm(A @ sol.x - b), atol=1e-12)
            if static or method == 'schur':
                continue
            np.testing.assert_allclose(np.linalg.pinv(A) @ b, x_ref, rtol=0, atol=REL * scale)
            thesis = A.T @ np.linalg.solve(A @ A.T, b)  # eq. 3.68 = D.7 as printed
            np.testing.assert_allclose(thesis, x_ref, rtol=0, atol=REL * scale)
            assert sol.residual < 1e-10 * max(1.0, np.linalg.norm(b))


def test_minimum_norm_property(states):
    """x is feasible and orthogonal to the null space of A: no feasible point is shorter."""
    p = r1_case().params
    blocks = assemble_blocks(p, states[3], SWING)
    A, b = to_dense(blocks)
    sol = solve_min_norm(blocks)
    _, s, Vt = np.linalg.svd(A)
    N = Vt[len(s):]  # 33 null-space directions
    assert N.shape == (33, 342)
    np.testing.assert_allclose(N @ sol.x, 0.0, atol=1e-10 * np.linalg.norm(sol.x))
    rng = np.random.default_rng(11)
    other = sol.x + N.T @ rng.normal(size=33)
    np.testing.assert_allclose(A @ other, b, atol=1e-9)
    assert np.linalg.norm(other) > np.linalg.norm(sol.x)


def test_unpacking_matches_layout(states):
    p = r1_case().params
    sol = solve_min_norm(assemble_blocks(p, states[2], SWING))
    x = sol.x
    for leg in (1, 5, 8):
        i = leg - 1
        assert sol.tau[i, 0] == x[unknown_index(leg, 'F_T13', 5)]
        assert sol.tau[i, 1] == x[unknown_index(leg, 'F_T34', 4)]
        assert sol.tau[i, 2] == x[unknown_index(leg, 'F_T35', 4)]
        np.testing.assert_array_equal(sol.F07[i], x[unknown_index(leg, 'F_07', 0):unknown_index(leg, 'F_07', 3)])
        np.testing.assert_array_equal(sol.F_57[i], x[unknown_index(leg, 'F_57', 0):unknown_index(leg, 'F_57', 0) + 6])
    np.testing.assert_array_equal(sol.F12, x[F12_COL:F12_COL + 3])
    # constrained components are exactly zero (3.62-3.67)
    assert np.all(sol.F_46[:, 4] == 0.0) and np.all(sol.F_57[:, 4] == 0.0) and np.all(sol.F_67[:, 4] == 0.0)
    assert np.all(sol.F_07[:, 3:] == 0.0) and np.all(sol.F_12[3:] == 0.0)
    assert np.all(sol.F07[~SWING] == 0.0)


def test_batch_and_shared_factorisation(states):
    p = r1_case().params
    batch = NEKinematics(*(np.stack(f) for f in zip(*states, strict=True)))
    stance = np.stack([SWING, STANCES['all down'], STANCES['legs 3, 5 up']] * 2)
    blocks = assemble_blocks(p, batch, stance)
    sol = solve_min_norm(blocks)
    assert sol.x.shape == (6, 342) and sol.tau.shape == (6, 8, 3) and sol.residual.shape == (6,)
    for k in range(6):
        single = solve_min_norm(assemble_blocks(p, states[k], stance[k]))
        np.testing.assert_allclose(sol.x[k], single.x, rtol=0, atol=1e-11 * np.linalg.norm(single.x))
    st, dy = solve_min_norm_many(blocks, [assemble_rhs(p, batch, static=True), (blocks.b_mod, blocks.b_leg)])
    np.testing.assert_allclose(dy.x, sol.x, rtol=0, atol=1e-10)
    st_alone = solve_min_norm(assemble_blocks(p, batch, stance, static=True))
    np.testing.assert_allclose(st.x, st_alone.x, rtol=0, atol=1e-10)
    assert isinstance(st, DynamicsSolution)


@pytest.mark.parametrize('method', ['tree', 'schur'])
def test_weighted_norm_extension(states, method):
    """Σ w x² minimiser equals the dense weighted reference W^{-1/2} lstsq(A W^{-1/2}, b)."""
    p = r1_case().params
    rng = np.random.default_rng(5)
    w = rng.uniform(0.2, 5.0, size=342)
    blocks = assemble_blocks(p, states[4], SWING)
    A, b = to_dense(blocks)
    s = 1.0 / np.sqrt(w)
    x_ref = s * np.linalg.lstsq(A * s, b, rcond=None)[0]
    sol = SOLVERS[method](blocks, weights=w)
    np.testing.assert_allclose(sol.x, x_ref, rtol=0, atol=REL * np.linalg.norm(x_ref))
    assert np.linalg.norm(sol.x - solve_min_norm(blocks).x) > 1.0  # genuinely another point
    np.testing.assert_allclose(residual_norm(blocks, sol.x), 0.0, atol=1e-10)
    with pytest.raises(ShapeError, match=r'weights: expected every weight > 0'):
        solve_min_norm(blocks, weights=-w)
    with pytest.raises(ShapeError, match=r'weights: expected \(\.\.\., 342\), got \(3,\)'):
        solve_min_norm(blocks, weights=np.ones(3))


def test_methods_agree_on_walk_chunk():
    """The library solver and the Schur route give the same x on 150 walk samples."""
    from octopod_ros.core.dynamics.walk_dynamics import _slice_kin

    from ...oracles import walk_case

    wc = walk_case()
    sl = slice(1800, 1950)
    blocks = assemble_blocks(wc.params, _slice_kin(wc.bk, sl), wc.plan.stance[sl])
    a = solve_min_norm(blocks, refine=False)
    b = schur_min_norm(blocks, refine=False)
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-10 * np.abs(a.x).max())


@pytest.mark.parametrize('method', ['tree', 'schur'])
def test_rank_deficient_system_is_reported(states, method):
    """All feet in the air: gravity cannot be balanced, A loses row rank (6 global equations)."""
    p = r1_case().params
    air = np.zeros(8, dtype=bool)
    A, _b = to_dense(assemble_blocks(p, states[0], air, static=True))
    assert np.linalg.matrix_rank(A) < A.shape[0]
    with pytest.raises(SingularityError, match=r'not satisfied at sample \(\).*rank deficient'):
        SOLVERS[method](assemble_blocks(p, states[0], air, static=True))
    batch = NEKinematics(*(np.stack([f, f]) for f in states[0]))
    with pytest.raises(SingularityError, match=r'at sample \(1,\)'):
        SOLVERS[method](assemble_blocks(p, batch, np.stack([SWING, air]), static=True))

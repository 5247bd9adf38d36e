"""The chain reduction x_i = T_i u_i + t_i (docs/decisions/octopod-dynamics-tree-solver.md) against the dense system.

References: the dense ``A x = b`` of ``to_dense`` (thesis section 3.3), and an independent
elimination of each chain's 30 body rows by a dense solve. The reduction is shared by the
minimum-norm solver and the contact QP, whose own tests hold their results against lstsq, the
Schur route, Pinocchio and Clarabel.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from octopod_ros.core.dynamics.newton_euler import (
    F12_COL,
    N_BODY_ROWS,
    N_CHAIN_UNKNOWNS,
    NEBlocks,
    assemble_blocks,
    assemble_rhs,
    to_dense,
    unknown_index,
)
from octopod_ros.core.dynamics.reduction import N_U, U_ROWS, chain_reduction, sum_per_module, u_mask
from octopod_ros.core.params import LEG_MODULE

from ...oracles import r1_case

STANCES = {
    'legs 2, 7 up': np.array([True, False, True, True, True, True, False, True]),
    'all down': np.ones(8, dtype=bool),
}
REL = 1e-11


def _kinematics() -> Any:
    """Three samples: R1 at rest and two seeded random moving states (R1, R2 with random rates)."""
    rng = np.random.default_rng(1468)
    rest = r1_case().bk
    tilted = r1_case(euler1=(0.03, -0.02, 0.05)).bk
    kins = [rest] + [base._replace(
        omega_m=rng.normal(scale=0.3, size=(2, 3)), alpha_m=rng.normal(size=(2, 3)),
        a_Gm=rng.normal(size=(2, 3)), omega=rng.normal(scale=2.0, size=(8, 5, 3)),
        alpha=rng.normal(scale=5.0, size=(8, 5, 3)), a_G=rng.normal(scale=2.0, size=(8, 5, 3)))
        for base in (rest, tilted)]
    return type(rest)(*(np.stack([np.asarray(f) for f in fields]) for fields in zip(*kins, strict=True)))


@pytest.fixture(scope='module', params=list(STANCES))
def blocks(request: Any) -> NEBlocks:
    """The dynamic system of the three samples with one stance set."""
    return assemble_blocks(r1_case().params, _kinematics(), STANCES[request.param])


def _scale(blocks: NEBlocks) -> float:
    return float(np.abs(blocks.b_leg).max() + np.abs(blocks.b_mod).max())


def test_reduction_equals_a_dense_elimination_of_the_body_rows(blocks: NEBlocks) -> None:
    """T_i, t_i from solving chain i's 30 body rows of the dense A for the other 30 unknowns."""
    A, b = to_dense(blocks)
    red = chain_reduction(blocks)
    free = u_mask(blocks.mask)
    rest = np.setdiff1d(np.arange(N_CHAIN_UNKNOWNS), U_ROWS)
    for i in range(8):
        rows = slice(12 + 30 * i, 42 + 30 * i)
        cols = N_CHAIN_UNKNOWNS * i + np.arange(N_CHAIN_UNKNOWNS)
        A_u, A_rest = A[:, rows][..., cols[U_ROWS]], A[:, rows][..., cols[rest]]
        T = np.zeros((3, N_CHAIN_UNKNOWNS, N_U))
        T[:, U_ROWS, np.arange(N_U)] = free[:, i]
        T[:, rest] = -np.linalg.solve(A_rest, A_u * free[:, i, None, :])
        t = np.zeros((3, N_CHAIN_UNKNOWNS))
        t[:, rest] = np.linalg.solve(A_rest, b[:, rows, None])[..., 0]
        np.testing.assert_allclose(red.T[:, i], T, rtol=0, atol=REL * np.abs(T).max())
        np.testing.assert_allclose(red.t[:, i, :, 0], t, rtol=0, atol=REL * _scale(blocks))


def test_any_u_satisfies_the_body_rows_and_the_rest_is_the_reduced_rows(blocks: NEBlocks) -> None:
    """x built from any u (constrained components included) and any F_12 force: A x − b is zero
    on the body rows and the constraint rows on u, and equals the reduction's rows elsewhere."""
    A, b = to_dense(blocks)
    red = chain_reduction(blocks)
    rng = np.random.default_rng(7)
    u = rng.normal(scale=50.0, size=(3, 8, N_U, 1))
    F_12 = np.concatenate([rng.normal(scale=50.0, size=(3, 3)), np.zeros((3, 3))], axis=1)[..., None]
    x = red.unknowns(u, F_12, np.ones((3, 342)))[..., 0]  # no mask: the passive components are kept
    r = np.einsum('nij,nj->ni', A, x) - b
    tol = REL * _scale(blocks) * 50.0
    passive = N_BODY_ROWS + 6 * np.arange(8)[:, None] + np.array([0, 2])  # 3.62 My(F_46), 3.64 My(F_67)
    # the passive rows of x: Γ_i u_i + γ_i
    expected_passive = np.einsum('nlpk,nlk->nlp', red.passive[..., :N_U], u[..., 0]) + red.passive[..., N_U]
    np.testing.assert_allclose(r[:, passive], expected_passive, rtol=0, atol=tol)
    # the module rows: Σ_i H_i (T_i,13 u_i + t_i,13) + P F_12 − b_M
    hip = np.einsum('nlrk,nlk->nlr', red.HT, u[..., 0]) + red.Ht[..., 0]
    expected_mod = (sum_per_module(hip, 1).reshape(3, 12) + np.einsum('nrk,nk->nr', blocks.P, F_12[..., 0])
                    - red.b_mod[..., 0])
    np.testing.assert_allclose(r[:, :12], expected_mod, rtol=0, atol=tol)
    others = np.setdiff1d(np.arange(12, A.shape[-2]), passive)  # body rows, 3.63, 3.65-3.67
    np.testing.assert_allclose(r[:, others], 0.0, rtol=0, atol=tol)


def test_reduced_rows_are_the_dense_rows_projected_on_z(blocks: NEBlocks) -> None:
    """A N and b − A x0 with x = N z + x0 over z = (u_1..u_8, F_12 force) from the dense A:
    the passive rows give Γ_i, −γ_i, the module rows H_i T_i,13 and P, every other row zero."""
    A, b = to_dense(blocks)
    red = chain_reduction(blocks)
    n = 3
    N = np.zeros((n, 342, 8 * N_U + 3))
    for i in range(8):
        N[:, N_CHAIN_UNKNOWNS * i:N_CHAIN_UNKNOWNS * (i + 1), N_U * i:N_U * (i + 1)] = red.T[:, i]
    N[:, F12_COL + np.arange(3), 8 * N_U + np.arange(3)] = 1.0
    x0 = red.unknowns(np.zeros((n, 8, N_U, 1)), np.zeros((n, 6, 1)), np.ones((3, 342)))[..., 0]
    AN, rhs = A @ N, b - np.einsum('nij,nj->ni', A, x0)
    tol = REL * max(1.0, np.abs(AN).max())
    expected = np.zeros_like(AN)
    expected_rhs = np.zeros_like(rhs)
    for i in range(8):
        for k, slot in enumerate(('F_46', 'F_67')):
            row = N_BODY_ROWS + 6 * i + 2 * k  # to_dense: My(F_46), My(F_57), My(F_67), foot moments
            assert A[0, row, unknown_index(i + 1, slot, 4)] == 1.0
            expected[:, row, N_U * i:N_U * (i + 1)] = red.passive[:, i, k, :N_U]
            expected_rhs[:, row] = -red.passive[:, i, k, N_U]
        j = LEG_MODULE[i]
        expected[:, 6 * j:6 * j + 6, N_U * i:N_U * (i + 1)] = red.HT[:, i]
    expected[:, :12, 8 * N_U:] = blocks.P[..., :3]
    expected_rhs[:, :12] = red.b_mod[..., 0] - sum_per_module(red.Ht[..., 0], 1).reshape(n, 12)
    np.testing.assert_allclose(AN, expected, rtol=0, atol=tol)
    np.testing.assert_allclose(rhs, expected_rhs, rtol=0, atol=REL * _scale(blocks) * 10.0)


def test_several_right_hand_sides_and_sample_selection(blocks: NEBlocks) -> None:
    """One t column per right-hand side, each equal to its own reduction; take() selects samples."""
    static = assemble_rhs(r1_case().params, _kinematics(), static=True)
    own = type(static)(blocks.b_mod, blocks.b_leg)
    both = chain_reduction(blocks, [static, own])
    alone = [chain_reduction(blocks._replace(b_mod=r.b_mod, b_leg=r.b_leg)) for r in (static, own)]
    assert both.Tt.shape == (3, 8, 42, N_U + 2) and both.Ht.shape == (3, 8, 6, 2) and both.b_mod.shape == (3, 12, 2)
    for k, one in enumerate(alone):
        np.testing.assert_array_equal(both.T, one.T)
        np.testing.assert_allclose(both.t[..., k], one.t[..., 0], rtol=0, atol=1e-13 * _scale(blocks))
        np.testing.assert_allclose(both.Ht[..., k], one.Ht[..., 0], rtol=0, atol=1e-13 * _scale(blocks))
        np.testing.assert_array_equal(both.b_mod[..., k], (static, own)[k].b_mod)
    assert not np.allclose(both.t[..., 0], both.t[..., 1])  # static and dynamic differ
    sub = both.take(np.array([2, 0]))
    for field, whole in zip(sub, both, strict=True):
        np.testing.assert_array_equal(field, whole[[2, 0]])


def test_gram_is_the_chain_norm(blocks: NEBlocks) -> None:
    """uᵀ (TᵀWT) u + 2 (TᵀWt)·u + tᵀWt = Σ_k w_k x_k² of x_i = T_i u_i + t_i, weighted and not."""
    red = chain_reduction(blocks)
    rng = np.random.default_rng(3)
    u = rng.normal(scale=20.0, size=(3, 8, N_U))
    for w in (None, rng.uniform(0.5, 2.0, size=(8, 42))):
        weight = np.ones((8, 42)) if w is None else w
        G = red.gram(w)
        x = np.einsum('nlkj,nlj->nlk', red.T, u) + red.t[..., 0]
        norm = np.einsum('nlk,nlk,lk->nl', x, x, weight)
        tWt = np.einsum('nlk,nlk,lk->nl', red.t[..., 0], red.t[..., 0], weight)
        quad = (np.einsum('nli,nlij,nlj->nl', u, G[..., :N_U], u) + 2.0 * np.einsum('nli,nli->nl', G[..., N_U], u)
                + tWt)
        np.testing.assert_allclose(quad, norm, rtol=1e-11)


def test_sum_per_module_follows_leg_module() -> None:
    per_leg = np.arange(2 * 8 * 6, dtype=np.float64).reshape(2, 8, 6)
    expected = np.zeros((2, 2, 6))
    for i, j in enumerate(LEG_MODULE):
        expected[:, j] += per_leg[:, i]
    np.testing.assert_array_equal(sum_per_module(per_leg, 1), expected)


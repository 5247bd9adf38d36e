"""Minimum-norm solution of the octopod Newton–Euler system (thesis Appendix D, eq. 3.68 = D.7).

Spec: /work/shared/spec/octopod.md §4.6–4.7, §8 Q12. Decisions: docs/decisions.md §6.

The thesis takes ``x = Aᵀ (A Aᵀ)⁻¹ b``: the minimiser of ``½‖x‖²`` (unit weights, SI units)
subject to ``A x = b`` (D.2–D.6). This module computes exactly that point without forming the
dense 309 × 342 matrix, by one of two block eliminations (``method=``), using these facts [D]:

1. The constraint rows (3.62–3.67) are rows of the identity with zero right-hand side, so every
   feasible x has those components equal to zero and the problem is the minimum-norm solution of
   the 252 Newton–Euler rows with the constrained columns deleted (here: zeroed, ``Ã = A_NE D``).
2. ``Ã Ãᵀ`` is block-arrowhead: chain i's 30 rows touch only chain i's 42 unknowns, and the 12
   module rows touch only the hip wrenches ``F_T13,i`` and ``F_12``. Eliminating the eight 30 × 30
   chain blocks leaves a 12 × 12 Schur complement::

       K_i = C̃_i C̃_iᵀ,  E_i = C̃_i[:, F_T13 cols],  Z_i = K_i⁻¹ E_i,  z_i = K_i⁻¹ b_i
       S   = Σ_i H̃_i (I − E_iᵀ Z_i) H̃_iᵀ + P̃ P̃ᵀ              (12 × 12, block-diagonal but for F_12)
       S y_M = b_M − Σ_i H̃_i E_iᵀ z_i,   y_i = z_i − Z_i H̃_iᵀ y_M
       x̃_i = C̃_iᵀ y_i + [H̃_iᵀ y_M at F_T13],   x̃_12 = P̃ᵀ y_M

   which is ``Ãᵀ (Ã Ãᵀ)⁻¹ b`` evaluated blockwise (8 solves of 30 × 30 and one of 12 × 12 per
   sample instead of a 309 × 342 SVD): ``method='schur'``.
3. Inside a chain every body row-block holds its proximal wrench with an identity block, so all
   seven chain wrenches are affine in u_i = (F_57, F_07) (``x_i = T_i u_i + t_i``); only two passive
   rows per chain (My of F_46, F_67) and the 12 module rows remain. Minimising
   ``Σ_i ‖T_i u_i + t_i‖² + ‖F_12‖²`` under them is a KKT system of eight 14 × 14 chain blocks coupled
   by the 12 module multipliers (:func:`_tree_solve`): ``method='tree'``, the default — the same
   point with smaller, better-conditioned solves (no Gram matrix of A is ever formed).

An optional step of iterative refinement ``x ← x + Ã⁺ (b − A x)`` is available for both.

Extension (not thesis behaviour, §8 Q12): a diagonal weighted norm ``Σ_k w_k x_k²`` (w > 0) is
the same computation on ``A W^{-1/2}`` followed by ``x = W^{-1/2} x̃``.

# code      thesis       meaning                                              unit    shape
# tau       τ1i,τ2i,τ3i  actuator torques θ2, θ6, θ19 = F_T13[5], F_T34[4], F_T35[4]   N m  (..., 8, 3)
# F07       F_07,i[0:3]  ground → foot force, world axes                       N       (..., 8, 3)
# F12       F_12[0:3]    module 1 → module 2 force, axes of c1                  N       (..., 3)
# residual  ‖Ax − b‖     Euclidean norm of the full 303+3s-row residual         mixed   (...,)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ParameterError, ShapeError, SingularityError
from closed_chain_sim.core.validate import as_array, check_finite, check_shape

from .newton_euler import (
    CHAIN_BLOCKS,
    F12_COL,
    N_CHAIN_UNKNOWNS,
    N_UNKNOWNS,
    T13,
    T34,
    T35,
    W07,
    W46,
    W57,
    W67,
    NEBlocks,
)
from .params import LEG_MODULE, N_LEGS

F64 = NDArray[np.float64]

_MOD = np.asarray(LEG_MODULE)
MY_ROW = 4  # My inside a wrench
RESIDUAL_TOL = 1e-8
"""Relative residual ‖Ax − b‖ / (1 + ‖b‖) above which the system is reported as rank deficient."""


class DynamicsSolution(NamedTuple):
    """Named unpacking of the minimum-norm ``x`` (spec §4.7 outputs), leading axes = samples.

    Attributes:
        x: (..., 342) the full unknown vector (spec §8 Q11 order).
        tau: (..., 8, 3) actuator torques (τ1i, τ2i, τ3i) on θ2, θ6, θ19 [N m].
        F07: (..., 8, 3) ground → foot forces, world axes [N].
        F12: (..., 3) module 1 → module 2 force, axes of c1 [N].
        F_T13, F_T34, F_T35, F_46, F_57, F_67, F_07: (..., 8, 6) joint wrenches, each in its own
            joint frame at its own joint point (spec §4.2).
        F_12: (..., 6) inter-module wrench at the spherical joint, axes of c1.
        residual: (...,) ‖A x − b‖ over all rows.
    """

    x: F64
    tau: F64
    F07: F64
    F12: F64
    F_T13: F64
    F_T34: F64
    F_T35: F64
    F_46: F64
    F_57: F64
    F_67: F64
    F_07: F64
    F_12: F64
    residual: F64


_TAU_SLOT = np.array([T13, T34, T35])
_TAU_COMP = np.array([5, 4, 4])  # Mz of F_T13, My of F_T34 and F_T35


def unpack(x: F64, residual: F64) -> DynamicsSolution:
    """Split ``x`` (..., 342) into named joint wrenches, torques and foot forces."""
    w = x[..., :F12_COL].reshape(*x.shape[:-1], N_LEGS, 7, 6)
    tau = w[..., _TAU_SLOT, _TAU_COMP]  # (..., 8, 3)
    return DynamicsSolution(
        x=x, tau=tau, F07=w[..., W07, :3], F12=x[..., F12_COL:F12_COL + 3],
        F_T13=w[..., 0, :], F_T34=w[..., 1, :], F_T35=w[..., 2, :], F_46=w[..., 3, :],
        F_57=w[..., 4, :], F_67=w[..., 5, :], F_07=w[..., 6, :], F_12=x[..., F12_COL:],
        residual=residual,
    )


class MinNormFactor(NamedTuple):
    """Reusable factorisation of one configuration's ``Ã Ãᵀ`` (see module docstring).

    Attributes:
        Ct: (..., 8, 12, 6, 6) masked, column-scaled chain blocks C̃_i (CHAIN_BLOCKS order).
        Ht: (..., 8, 6, 6) column-scaled hip blocks H̃_i.
        Pt: (..., 12, 6) masked, column-scaled F_12 block P̃.
        K: (..., 8, 30, 30) chain Gram blocks C̃_i C̃_iᵀ.
        Z: (..., 8, 30, 6) K_i⁻¹ E_i.
        S: (..., 12, 12) Schur complement.
        scale: (..., 342) column scale W^{-1/2} times the free mask.
    """

    Ct: F64
    Ht: F64
    Pt: F64
    K: F64
    Z: F64
    S: F64
    scale: F64


def _weights_scale(weights: ArrayLike | None, mask: F64) -> F64:
    if weights is None:
        return mask
    w = as_array(weights, 'weights')
    check_shape(w, (N_UNKNOWNS,), 'weights')
    check_finite(w, 'weights')
    if np.any(w <= 0.0):
        msg = 'weights: expected every weight > 0 (a diagonal positive definite norm)'
        raise ShapeError(msg)
    return mask / np.sqrt(w)


_BODY_OF = np.array([body for body, _ in CHAIN_BLOCKS])  # (12,) row block of each chain block
_SLOT_OF = np.array([slot for _, slot in CHAIN_BLOCKS])  # (12,) wrench of each chain block
_TO_SLOT = (np.arange(7)[:, None] == _SLOT_OF[None, :]).astype(np.float64)  # (7, 12) scatter
_TO_BODY = (np.arange(5)[:, None] == _BODY_OF[None, :]).astype(np.float64)  # (5, 12) scatter


def _gram_pairs() -> tuple[F64, F64, F64, F64, F64]:
    """Block pairs (k1, k2) sharing a wrench, grouped by the K cell (b1 ≤ b2) they add to."""
    pairs = []
    for k1, (b1, s1) in enumerate(CHAIN_BLOCKS):
        for k2, (b2, s2) in enumerate(CHAIN_BLOCKS):
            if s1 == s2 and (b1 < b2 or k1 == k2):  # one block per (body, slot)
                pairs.append((b1, b2, k1, k2))
    pairs.sort()
    cells = sorted({(b1, b2) for b1, b2, _, _ in pairs})
    starts = [next(n for n, pr in enumerate(pairs) if pr[:2] == c) for c in cells]
    k1 = np.array([pr[2] for pr in pairs])
    k2 = np.array([pr[3] for pr in pairs])
    cb1 = np.array([c[0] for c in cells])
    cb2 = np.array([c[1] for c in cells])
    return k1, k2, np.array(starts), cb1, cb2


_K1, _K2, _STARTS, _CB1, _CB2 = _gram_pairs()
_OFF = _CB1 != _CB2


def _chain_T(Ct: F64, y: F64) -> F64:
    """``C̃_iᵀ y`` blockwise: y (..., 8, 30) → (..., 8, 42)."""
    yb = y.reshape(*y.shape[:-1], 5, 6)[..., _BODY_OF, :]  # (..., 8, 12, 6)
    prod = np.einsum('...kji,...kj->...ki', Ct, yb)
    return (_TO_SLOT @ prod).reshape(*y.shape[:-1], N_CHAIN_UNKNOWNS)


def _chain_mul(Cb: F64, x: F64) -> F64:
    """``C_i x_i`` blockwise: x (..., 8, 42) → (..., 8, 30)."""
    xs = x.reshape(*x.shape[:-1], 7, 6)[..., _SLOT_OF, :]  # (..., 8, 12, 6)
    prod = np.einsum('...kij,...kj->...ki', Cb, xs)
    return (_TO_BODY @ prod).reshape(*x.shape[:-1], 30)


_DENSE_GRAM_MAX = 64  # samples: below this a dense 30 x 42 product per chain is cheaper (call overhead)


def _gram(Ct: F64) -> F64:
    """``K_i = C̃_i C̃_iᵀ`` (..., 8, 30, 30) from the block products of rows sharing a wrench.

    Few samples: scatter the blocks into the dense 30 x 42 chain matrix and multiply (fewer calls);
    many samples: 17 batched 6 x 6 block products summed per cell (far less memory traffic).
    """
    lead = Ct.shape[:-3]
    if int(np.prod(lead[:-1], dtype=np.int64)) <= _DENSE_GRAM_MAX:
        dense = np.zeros((*lead, 5, 7, 6, 6))
        dense[..., _BODY_OF, _SLOT_OF, :, :] = Ct
        Cd = np.swapaxes(dense, -3, -2).reshape(*lead, 30, 42)
        return Cd @ np.swapaxes(Cd, -1, -2)
    prod = Ct[..., _K1, :, :] @ np.swapaxes(Ct[..., _K2, :, :], -1, -2)  # (..., 17, 6, 6)
    cells = np.add.reduceat(prod, _STARTS, axis=-3)  # (..., 10, 6, 6) cells b1 <= b2
    grid = np.zeros((*lead, 5, 5, 6, 6))
    grid[..., _CB1, _CB2, :, :] = cells
    grid[..., _CB2[_OFF], _CB1[_OFF], :, :] = np.swapaxes(cells[..., _OFF, :, :], -1, -2)
    return np.swapaxes(grid, -3, -2).reshape(*lead, 30, 30)


def _schur_rhs(f: MinNormFactor, b_mod: F64, z: F64) -> F64:
    """``b_M − Σ_i H̃_i E_iᵀ z_i`` (..., 12); E_i is the F_T13 block of body 3i only."""
    E3 = f.Ct[..., 0, :, :]  # (..., 8, 6, 6) C̃ block (body 3i, F_T13)
    hz = np.einsum('...ij,...j->...i', f.Ht, np.einsum('...ji,...j->...i', E3, z[..., :6]))
    return b_mod - hz.reshape(*hz.shape[:-2], 2, 4, 6).sum(axis=-2).reshape(*hz.shape[:-2], 12)


def _factor_and_solve(blocks: NEBlocks, rhs: list[tuple[F64, F64]],
                      weights: ArrayLike | None) -> tuple[MinNormFactor, list[F64]]:
    """Factor ``Ã Ãᵀ`` and return the minimum-norm x for each (b_mod, b_leg) in ``rhs``."""
    scale = _weights_scale(weights, blocks.mask)
    s_chain = scale[..., :F12_COL].reshape(*scale.shape[:-1], N_LEGS, 7, 6)
    slots = np.array([slot for _, slot in CHAIN_BLOCKS])
    Ct = blocks.Cb * s_chain[..., slots, None, :]
    Ht = blocks.H * s_chain[..., None, 0, :]
    Pt = blocks.P * scale[..., None, F12_COL:]
    K = _gram(Ct)
    E3 = Ct[..., 0, :, :]  # E_i = [E3; 0]
    n_r = len(rhs)
    B = np.zeros((*K.shape[:-1], 6 + n_r))
    B[..., :6, :6] = E3
    for k, (_, b_leg) in enumerate(rhs):
        B[..., 6 + k] = b_leg
    try:
        X = np.linalg.solve(K, B)
    except np.linalg.LinAlgError as err:
        msg = f'min-norm solve: a chain block C_i C_iᵀ is singular ({err})'
        raise SingularityError(msg) from err
    Z, zs = X[..., :6], [X[..., 6 + k] for k in range(n_r)]
    EtZ = np.swapaxes(E3, -1, -2) @ Z[..., :6, :]  # (..., 8, 6, 6)
    G = Ht @ (np.eye(6) - EtZ) @ np.swapaxes(Ht, -1, -2)
    S = Pt @ np.swapaxes(Pt, -1, -2)
    Gm = G.reshape(*G.shape[:-3], 2, 4, 6, 6).sum(axis=-3)  # legs 1-4 on module 1, 5-8 on module 2
    S[..., :6, :6] += Gm[..., 0, :, :]
    S[..., 6:, 6:] += Gm[..., 1, :, :]
    factor = MinNormFactor(Ct=Ct, Ht=Ht, Pt=Pt, K=K, Z=Z, S=S, scale=scale)
    rM = np.stack([_schur_rhs(factor, b_mod, z) for (b_mod, _), z in zip(rhs, zs, strict=True)], axis=-1)
    try:
        Y = np.linalg.solve(S, rM)
    except np.linalg.LinAlgError as err:
        msg = f'min-norm solve: the 12 x 12 Schur complement is singular ({err})'
        raise SingularityError(msg) from err
    xs = [_back(factor, Y[..., k], z) for k, z in enumerate(zs)]
    return factor, xs


def _weights(weights: ArrayLike | None) -> tuple[F64, F64] | None:
    """Per-unknown weights as (chain (8, 42), F_12 (6,)); None for the thesis norm (unit weights)."""
    if weights is None:
        return None
    w = 1.0 / _weights_scale(weights, np.ones(N_UNKNOWNS)) ** 2
    return w[:F12_COL].reshape(N_LEGS, N_CHAIN_UNKNOWNS), w[F12_COL:]


try:  # the gufunc behind numpy.linalg.solve, without its per-call wrapper (same LAPACK gesv)
    from numpy.linalg import _umath_linalg

    _gesv = _umath_linalg.solve
except (ImportError, AttributeError):  # pragma: no cover - other numpy layouts
    _gesv = None


def _raise_singular(err: str, flag: int) -> None:
    raise np.linalg.LinAlgError('Singular matrix')


def _solve(a: F64, b: F64) -> F64:
    """``numpy.linalg.solve(a, b)`` for float64 stacks ``a (..., n, n)``, ``b (..., n, k)`` (same result).

    Call inside ``np.errstate(call=_raise_singular, invalid='call', over='ignore', divide='ignore',
    under='ignore')``, as numpy.linalg.solve does, so that a singular matrix raises LinAlgError.
    """
    if _gesv is None:  # pragma: no cover
        return np.linalg.solve(a, b)
    return _gesv(a, b, signature='dd->d')


# rows of T (per chain, 42) set from u = (F_57, F_07) and their u columns; rows My of F_46, F_67
_GAM_ROWS = np.array([6 * W46 + MY_ROW, 6 * W67 + MY_ROW])


def _diag(row: int, col: int, n_col: int) -> slice:
    """Flat positions (row + j, col + j), j = 0..5, of a row-major matrix with n_col columns."""
    start = row * n_col + col
    return slice(start, start + 6 * (n_col + 1) - n_col, n_col + 1)


def _tree_solve(blocks: NEBlocks, rhs: list[tuple[F64, F64]], weights: ArrayLike | None) -> list[F64]:
    """Minimum-norm x by eliminating each chain along its tree (method 'tree', the default).

    Every body row-block 3i..7i contains its proximal wrench with an identity block, so with
    u = (F_57, F_07) (12, constrained components removed) all chain wrenches are affine [D]:

        F_67 = b7 − C_7,57 F_57 − C_7,07 F_07      F_46 = b6 − C_6,67 F_67     F_T35 = b5 − C_5,57 F_57
        F_T34 = b4 − C_4,46 F_46                   F_T13 = b3 − C_3,34 F_T34 − C_3,35 F_T35

    i.e. x_i = T_i u_i + t_i. What is left of A x = b: the two passive rows My(F_46) = My(F_67) = 0
    per chain (Γ_i u_i = γ_i) and the 12 module rows. The minimum of Σ_i ‖T_i u_i + t_i‖² + ‖F_12‖²
    under those is a KKT system: one 14 × 14 block per chain (u_i, μ_i) coupled only through the
    module multipliers λ (12 × 12 Schur complement). Same point as Aᵀ(AAᵀ)⁻¹b, smaller solves.

    Written with few numpy calls (one sample costs per call, not per flop); every rewrite is exact:
    (−C) A = −(C A), (−a) − b = −(a + b), products by unit weights skipped.
    """
    Cb, mask = blocks.Cb, blocks.mask
    lead = Cb.shape[:-4]
    n_r = len(rhs)
    w = _weights(weights)
    mc = mask[..., :F12_COL].reshape(*lead, N_LEGS, 7, 6)
    m57, m07 = mc[..., W57, :], mc[..., W07, :]  # u = (F_57, F_07) free mask, halves of (..., 8, 12)
    if n_r == 1:
        bl = rhs[0][1].reshape(*lead, N_LEGS, 5, 6, 1)
    else:
        bl = np.stack([b_leg for _, b_leg in rhs], axis=-1).reshape(*lead, N_LEGS, 5, 6, n_r)
    n_c = 12 + n_r
    # augmented maps [T_s | t_s] of every wrench, rows 6 s .. 6 s + 5 of T (..., 8, 42, 12 + n_r),
    # propagated from the foot towards the hip
    T = np.zeros((*lead, N_LEGS, N_CHAIN_UNKNOWNS, n_c))
    Tf = T.reshape(*lead, N_LEGS, N_CHAIN_UNKNOWNS * n_c)  # diagonals as strided slices of the flat view
    Tf[..., _diag(6 * W57, 0, n_c)] = m57  # F_57 = u[:6]
    Tf[..., _diag(6 * W07, 6, n_c)] = m07  # F_07 = u[6:]
    A13, A34, A35 = T[..., 0:6, :], T[..., 6:12, :], T[..., 12:18, :]
    A46, A67 = T[..., 6 * W46:6 * W46 + 6, :], T[..., 6 * W67:6 * W67 + 6, :]
    np.multiply(Cb[..., 10, :, :], m57[..., None, :], out=A67[..., :6])
    np.multiply(Cb[..., 11, :, :], m07[..., None, :], out=A67[..., 6:12])
    np.negative(A67[..., :12], out=A67[..., :12])
    A67[..., 12:] = bl[..., 4, :, :]
    np.matmul(Cb[..., 8, :, :], A67, out=A46)
    np.negative(A46, out=A46)
    A46[..., 12:] += bl[..., 3, :, :]
    np.matmul(Cb[..., 6, :, :], T[..., 6 * W57:6 * W57 + 6, :], out=A35)
    np.negative(A35, out=A35)
    A35[..., 12:] += bl[..., 2, :, :]
    np.matmul(Cb[..., 4, :, :], A46, out=A34)
    np.negative(A34, out=A34)
    A34[..., 12:] += bl[..., 1, :, :]
    np.matmul(Cb[..., 1, :, :], A34, out=A13)
    A13 += Cb[..., 2, :, :] @ A35
    np.negative(A13, out=A13)
    A13[..., 12:] += bl[..., 0, :, :]
    WT = np.swapaxes(T[..., :12], -1, -2) @ (T if w is None else w[0][..., :, None] * T)  # (..., 8, 12, 12 + n_r)
    Gam = T[..., _GAM_ROWS, :]  # (..., 8, 2, 12 + n_r): My(F_46), My(F_67)
    M = np.zeros((*lead, N_LEGS, 14, 14))
    M[..., :12, :12] = WT[..., :12]
    Mf = M.reshape(*lead, N_LEGS, 196)
    Mf[..., _diag(0, 0, 14)] += 1.0 - m57  # removed components of u solve to 0
    Mf[..., _diag(6, 6, 14)] += 1.0 - m07
    M[..., :12, 12:] = np.swapaxes(Gam[..., :12], -1, -2)
    M[..., 12:, :12] = Gam[..., :12]
    H = blocks.H
    HT = H @ A13[..., :12]  # (..., 8, 6, 12): F_T13 → module rows
    R = np.empty((*lead, N_LEGS, 14, n_r + 6))  # the negated right-hand sides, negated once
    R[..., :12, :n_r] = WT[..., 12:]
    R[..., 12:, :n_r] = Gam[..., 12:]
    R[..., 12:, n_r:] = 0.0
    R[..., :12, n_r:] = np.swapaxes(HT, -1, -2)
    np.negative(R, out=R)
    P = blocks.P
    d12 = mask[..., F12_COL:] if w is None else mask[..., F12_COL:] / w[1]  # (..., 6)
    with np.errstate(call=_raise_singular, invalid='call', over='ignore', divide='ignore', under='ignore'):
        try:
            X = _solve(M, R)
        except np.linalg.LinAlgError as err:
            msg = f'min-norm solve: a chain KKT block is singular ({err})'
            raise SingularityError(msg) from err
        a, B = X[..., :12, :n_r], X[..., :12, n_r:]
        S = -(P * d12[..., None, :]) @ np.swapaxes(P, -1, -2)
        Sm = (HT @ B).reshape(*lead, 2, 4, 6, 6).sum(axis=-3)  # legs 1-4 on module 1, 5-8 on module 2
        S[..., :6, :6] += Sm[..., 0, :, :]
        S[..., 6:, 6:] += Sm[..., 1, :, :]
        hip = HT @ a + H @ A13[..., 12:]  # (..., 8, 6, n_r)
        bM = rhs[0][0][..., None] if n_r == 1 else np.stack([b_mod for b_mod, _ in rhs], axis=-1)
        r = bM - hip.reshape(*lead, 2, 4, 6, n_r).sum(axis=-3).reshape(*lead, 12, n_r)
        try:
            lam = _solve(S, r)  # (..., 12, n_r)
        except np.linalg.LinAlgError as err:
            msg = f'min-norm solve: the 12 x 12 module Schur complement is singular ({err})'
            raise SingularityError(msg) from err
    lam_leg = lam.reshape(*lead, 2, 6, n_r)[..., _MOD, :, :]  # (..., 8, 6, n_r)
    u = a + B @ lam_leg  # (..., 8, 12, n_r)
    x = np.empty((*lead, N_UNKNOWNS, n_r))
    xc = x[..., :F12_COL, :].reshape(*lead, N_LEGS, N_CHAIN_UNKNOWNS, n_r)
    np.matmul(T[..., :12], u, out=xc)
    xc += T[..., 12:]
    xc *= mask[..., :F12_COL].reshape(*lead, N_LEGS, N_CHAIN_UNKNOWNS, 1)
    np.multiply(-d12[..., :, None], np.swapaxes(P, -1, -2) @ lam, out=x[..., F12_COL:, :])  # F_12
    return [x[..., k] for k in range(n_r)]


def _back(f: MinNormFactor, yM: F64, z: F64) -> F64:
    """x from the module multipliers y_M (..., 12) and chain solutions z (..., 8, 30)."""
    yMl = yM.reshape(*yM.shape[:-1], 2, 6)[..., _MOD, :]  # (..., 8, 6) multiplier of leg's module
    hty = np.einsum('...ji,...j->...i', f.Ht, yMl)  # H̃_iᵀ y_M
    y = z - np.einsum('...ij,...j->...i', f.Z, hty)
    xc = _chain_T(f.Ct, y)
    xc[..., :6] += hty
    x12 = np.einsum('...ji,...j->...i', f.Pt, yM)
    xt = np.concatenate([xc.reshape(*xc.shape[:-2], -1), x12], axis=-1)
    return xt * f.scale


def _apply(f: MinNormFactor, b_mod: F64, b_leg: F64) -> F64:
    """Minimum-norm x for a new right-hand side with an existing factorisation."""
    z = np.linalg.solve(f.K, b_leg[..., None])[..., 0]
    yM = np.linalg.solve(f.S, _schur_rhs(f, b_mod, z)[..., None])[..., 0]
    return _back(f, yM, z)


def body_residual(blocks: NEBlocks, x: F64, b_mod: F64 | None = None,
                  b_leg: F64 | None = None) -> tuple[F64, F64]:
    """Residual ``A x − b`` of the 252 Newton–Euler rows, as (module (..., 12), legs (..., 8, 30))."""
    b_mod = blocks.b_mod if b_mod is None else b_mod
    b_leg = blocks.b_leg if b_leg is None else b_leg
    xc = x[..., :F12_COL].reshape(*x.shape[:-1], N_LEGS, N_CHAIN_UNKNOWNS)
    r_leg = _chain_mul(blocks.Cb, xc) - b_leg
    hx = np.einsum('...ij,...j->...i', blocks.H, xc[..., :6])
    r_mod = (np.einsum('...ij,...j->...i', blocks.P, x[..., F12_COL:]) - b_mod
             + hx.reshape(*hx.shape[:-2], 2, 4, 6).sum(axis=-2).reshape(*hx.shape[:-2], 12))
    return r_mod, r_leg


def residual_norm(blocks: NEBlocks, x: F64, b_mod: F64 | None = None, b_leg: F64 | None = None) -> F64:
    """‖A x − b‖ over all 303 + 3s rows (Newton–Euler rows and constraint rows), shape (...,)."""
    r_mod, r_leg = body_residual(blocks, x, b_mod, b_leg)
    # constraint rows: their residual is the constrained components of x themselves
    return np.sqrt(np.einsum('...i,...i->...', r_mod, r_mod) + np.einsum('...ij,...ij->...', r_leg, r_leg)
                   + np.einsum('...i,...i,...i->...', x, x, 1.0 - blocks.mask))


def solve_min_norm_many(blocks: NEBlocks, rhs: list[tuple[F64, F64]], *,
                        weights: ArrayLike | None = None, refine: bool = True,
                        method: str = 'tree') -> list[DynamicsSolution]:
    """Minimum-norm solutions for several right-hand sides sharing one A (e.g. static + dynamic).

    Args:
        blocks: the structured system (its own b is ignored; pass it in ``rhs`` if wanted).
        rhs: list of (b_mod (..., 12), b_leg (..., 8, 30)).
        weights: optional (342,) positive weights of a diagonal norm (extension, see module doc).
        refine: one step of iterative refinement (recommended; costs one more block solve).
        method: 'tree' (default: chains eliminated along their tree, 14 x 14 KKT blocks) or
            'schur' (30 x 30 chain Gram blocks C̃_i C̃_iᵀ, the module docstring); same point.

    Returns:
        One DynamicsSolution per right-hand side.

    Raises:
        SingularityError: a chain block or the Schur complement is singular, or the solution
            misses ``A x = b`` by more than RESIDUAL_TOL relative (A row-rank deficient).
        ParameterError: unknown method.
    """
    if method == 'tree':
        xs = _tree_solve(blocks, rhs, weights)
        if refine:
            res_rhs = [body_residual(blocks, x, b_mod, b_leg) for x, (b_mod, b_leg) in zip(xs, rhs, strict=True)]
            xs = [x - dx for x, dx in zip(xs, _tree_solve(blocks, res_rhs, weights), strict=True)]
    elif method == 'schur':
        factor, xs = _factor_and_solve(blocks, rhs, weights)
        if refine:
            xs = [x - _apply(factor, *body_residual(blocks, x, b_mod, b_leg))
                  for x, (b_mod, b_leg) in zip(xs, rhs, strict=True)]
    else:
        msg = f"method: expected 'tree' or 'schur', got {method!r}"
        raise ParameterError(msg)
    out = []
    for x, (b_mod, b_leg) in zip(xs, rhs, strict=True):
        res = residual_norm(blocks, x, b_mod, b_leg)
        b_norm = np.sqrt(np.einsum('...i,...i->...', b_mod, b_mod) + np.einsum('...ij,...ij->...', b_leg, b_leg))
        bad = ~(res <= RESIDUAL_TOL * (1.0 + b_norm))  # NaN counts as bad
        if bad.any():
            index = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
            value = float(res[index]) if bad.ndim else float(res)
            msg = (f'min-norm solve: A x = b not satisfied at sample {index}: |A x - b| = {value:.3g} '
                   f'(A is row-rank deficient there, e.g. no foot on the ground to carry the weight)')
            raise SingularityError(msg)
        out.append(unpack(x, res))
    return out


def solve_min_norm(blocks: NEBlocks, *, weights: ArrayLike | None = None,
                   refine: bool = True, method: str = 'tree') -> DynamicsSolution:
    """``x = Aᵀ (A Aᵀ)⁻¹ b`` (eq. 3.68 = D.7) by block elimination, unpacked (spec §4.7).

    Equal to ``numpy.linalg.lstsq(A, b)`` (minimum-norm least squares) of the dense system of
    :func:`octopod_ros.core.newton_euler.assemble` whenever A has full row rank.

    Args:
        blocks: from :func:`octopod_ros.core.newton_euler.assemble_blocks`, any leading shape.
        weights: optional (342,) weights w > 0: minimise Σ w_k x_k² instead (extension, Q12).
        refine: one step of iterative refinement.
        method: 'tree' (default) or 'schur', see :func:`solve_min_norm_many`.

    Returns:
        DynamicsSolution with the leading shape of ``blocks``.

    Raises:
        SingularityError: A is row-rank deficient at some sample.
    """
    return solve_min_norm_many(blocks, [(blocks.b_mod, blocks.b_leg)], weights=weights,
                               refine=refine, method=method)[0]

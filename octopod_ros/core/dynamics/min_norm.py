"""Minimum-norm solution of the octopod Newton–Euler system (Silva Rico 2009, Appendix D, eq. 3.68 = D.7).

The thesis takes ``x = Aᵀ (A Aᵀ)⁻¹ b``: the minimiser of ``½‖x‖²`` (unit weights, SI units)
subject to ``A x = b`` (D.2–D.6). This module computes exactly that point without forming the
dense 309 × 342 matrix, by eliminating each leg chain along its tree
(docs/decisions/octopod-dynamics-minimum-norm.md, docs/decisions/octopod-dynamics-tree-solver.md):

1. The constraint rows (3.62–3.67) are rows of the identity with zero right-hand side, so every
   feasible x has those components equal to zero: they are removed with the free mask D.
2. Every chain is reduced to its free wrenches u_i = (F_57, F_07) by :mod:`.reduction`: all
   seven wrenches of chain i are affine in u_i, x_i = T_i u_i + t_i, from the chain's body rows.
   What is left of A x = b: two passive rows per chain, My(F_46) = My(F_67) = 0
   (Γ_i u_i + γ_i = 0), and the 12 module rows, where F_T13,i enters through H_i and F_12 through P.
3. The minimum of ``Σ_i ‖T_i u_i + t_i‖² + ‖F_12‖²`` under those rows is a KKT system: one 14 × 14
   block per chain (u_i and the multipliers μ_i of its two passive rows)::

       [TᵢᵀTᵢ  Γᵢᵀ] [uᵢ]     [Tᵢᵀtᵢ]   [(H_i Tᵢ,13)ᵀ]
       [Γᵢ     0  ] [μᵢ] = − [γᵢ   ] − [0          ] λ_j(i)

   coupled only through the 12 module multipliers λ, which solve a 12 × 12 Schur complement
   ``S λ = r`` with ``S = −P D Pᵀ + Σ_i H_i Tᵢ,13 Bᵢ`` and ``r = b_M − Σ_i H_i (Tᵢ,13 aᵢ + tᵢ,13)``
   (aᵢ, Bᵢ the two parts of the chain solution). Then ``uᵢ = aᵢ + Bᵢ λ_j(i)``, ``x_i = Tᵢ uᵢ + tᵢ``
   and ``F_12 = −D Pᵀ λ``.

No Gram matrix of A is formed, so the conditioning is that of A, not of A Aᵀ. An optional step of
iterative refinement ``x ← x − Ã⁺ (A x − b)`` reuses the same elimination. The tests hold this
against ``numpy.linalg.lstsq`` of the dense system, against the literal eq. 3.68 and against an
independent elimination of the 30 × 30 chain blocks of Ã Ãᵀ (``test/octopod_ros/oracles``).

Extension (not thesis behaviour, docs/decisions/octopod-dynamics-minimum-norm.md): a diagonal weighted norm
``Σ_k w_k x_k²`` (w > 0) is the same computation with the weights in the chain and F_12 terms.

# code      thesis       meaning                                              unit    shape
# tau       τ1i,τ2i,τ3i  actuator torques θ2, θ6, θ19 = F_T13[5], F_T34[4], F_T35[4]   N m  (..., 8, 3)
# F07       F_07,i[0:3]  ground → foot force, world axes                       N       (..., 8, 3)
# F12       F_12[0:3]    module 1 → module 2 force, axes of c1                  N       (..., 3)
# residual  ‖Ax − b‖     Euclidean norm of the full 303+3s-row residual         mixed   (...,)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import ShapeError, SingularityError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import checked_array

from ..params import LEG_MODULE, N_LEGS
from .newton_euler import CHAIN_BLOCKS, F12_COL, N_CHAIN_UNKNOWNS, N_UNKNOWNS, T13, T34, T35, W07, NEBlocks, NERhs
from .reduction import N_U, chain_reduction, sum_per_module, u_mask

__all__ = ['RESIDUAL_TOL', 'DynamicsSolution', 'body_residual', 'checked_solution', 'residual_norm',
           'solve_min_norm', 'solve_min_norm_many', 'unpack']

RESIDUAL_TOL = 1e-8
"""Relative residual ‖Ax − b‖ / (1 + ‖b‖) above which the system is reported as rank deficient."""

_MODULE_OF_LEG = np.asarray(LEG_MODULE)
_BODY_OF = np.array([body for body, _ in CHAIN_BLOCKS])  # (12,) row block of each chain block
_SLOT_OF = np.array([slot for _, slot in CHAIN_BLOCKS])  # (12,) wrench of each chain block
_TO_BODY = (np.arange(5)[:, None] == _BODY_OF[None, :]).astype(np.float64)  # (5, 12): sum blocks per body
_TAU_SLOT = np.array([T13, T34, T35])
_TAU_COMP = np.array([5, 4, 4])  # Mz of F_T13, My of F_T34 and F_T35
_U = np.arange(N_U)


class DynamicsSolution(NamedTuple):
    """Named unpacking of the minimum-norm ``x`` (thesis section 3.3.2 outputs), leading axes = samples.

    Attributes:
        x: (..., 342) the full unknown vector (order of :mod:`.newton_euler`).
        tau: (..., 8, 3) actuator torques (τ1i, τ2i, τ3i) on θ2, θ6, θ19 [N m].
        F07: (..., 8, 3) ground → foot forces, world axes [N].
        F12: (..., 3) module 1 → module 2 force, axes of c1 [N].
        F_T13, F_T34, F_T35, F_46, F_57, F_67, F_07: (..., 8, 6) joint wrenches, each in its own
            joint frame at its own joint point (docs/decisions/octopod-dynamics-body-equations.md).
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


def unpack(x: F64, residual: F64) -> DynamicsSolution:
    """Split ``x`` (..., 342) into named joint wrenches, torques and foot forces."""
    w = x[..., :F12_COL].reshape(*x.shape[:-1], N_LEGS, 7, 6)
    return DynamicsSolution(
        x=x, tau=w[..., _TAU_SLOT, _TAU_COMP], F07=w[..., W07, :3], F12=x[..., F12_COL:F12_COL + 3],
        F_T13=w[..., 0, :], F_T34=w[..., 1, :], F_T35=w[..., 2, :], F_46=w[..., 3, :],
        F_57=w[..., 4, :], F_67=w[..., 5, :], F_07=w[..., 6, :], F_12=x[..., F12_COL:],
        residual=residual,
    )


class _Weights(NamedTuple):
    """Weights of the minimised norm ``Σ_k w_k x_k²`` split as the solver uses them."""

    chain: F64  # (8, 42)
    f12: F64  # (6,)


def _weights(weights: ArrayLike | None) -> _Weights | None:
    """Checked (342,) positive weights, or None for the thesis norm (unit weights)."""
    if weights is None:
        return None
    w = checked_array(weights, (N_UNKNOWNS,), 'weights', lead=())
    if np.any(w <= 0.0):
        msg = 'weights: expected every weight > 0 (a diagonal positive definite norm)'
        raise ShapeError(msg)
    return _Weights(chain=w[:F12_COL].reshape(N_LEGS, N_CHAIN_UNKNOWNS), f12=w[F12_COL:])


def _tree_solve(blocks: NEBlocks, rhs: list[NERhs], weights: ArrayLike | None) -> list[F64]:
    """Minimum-norm x for each right-hand side: steps 2 and 3 of the module docstring."""
    P, mask = blocks.P, blocks.mask
    lead = blocks.Cb.shape[:-4]
    n_r = len(rhs)
    w = _weights(weights)

    # Step 2: x_i = T_i u_i + t_i, and the rows left of A x = b (:mod:`.reduction`).
    red = chain_reduction(blocks, rhs)
    HT = red.HT  # (..., 8, 6, 12): u → module rows

    # Step 3: the chain KKT blocks M_i (14 x 14) and their right-hand sides.
    WT = red.gram(None if w is None else w.chain)  # Tᵀ W [T | t]
    Gam = red.passive  # [Γ | γ] (..., 8, 2, 12 + n_r)
    M = np.zeros((*lead, N_LEGS, 14, 14))
    M[..., :N_U, :N_U] = WT[..., :N_U]
    M[..., _U, _U] += 1.0 - u_mask(mask)  # removed components of u solve to 0
    M[..., :N_U, N_U:] = np.swapaxes(Gam[..., :N_U], -1, -2)
    M[..., N_U:, :N_U] = Gam[..., :N_U]
    R = -np.concatenate([np.concatenate([WT[..., N_U:], np.swapaxes(HT, -1, -2)], axis=-1),
                         np.concatenate([Gam[..., N_U:], np.zeros((*lead, N_LEGS, 2, 6))], axis=-1)], axis=-2)
    d12 = mask[..., F12_COL:] if w is None else mask[..., F12_COL:] / w.f12  # D (W⁻¹) of F_12
    try:
        X = np.linalg.solve(M, R)
    except np.linalg.LinAlgError as err:
        msg = f'min-norm solve: a chain KKT block is singular ({err})'
        raise SingularityError(msg) from err
    a, B = X[..., :N_U, :n_r], X[..., :N_U, n_r:]  # u_i = a_i + B_i λ_j(i)

    # The 12 x 12 module Schur complement S λ = r (legs 1-4 on module 1, 5-8 on module 2).
    S = -(P * d12[..., None, :]) @ np.swapaxes(P, -1, -2)
    HTB = sum_per_module(HT @ B, 2)
    S[..., :6, :6] += HTB[..., 0, :, :]
    S[..., 6:, 6:] += HTB[..., 1, :, :]
    hip = HT @ a + red.Ht  # (..., 8, 6, n_r)
    r_M = red.b_mod - sum_per_module(hip, 2).reshape(*lead, 12, n_r)
    try:
        lam = np.linalg.solve(S, r_M)  # (..., 12, n_r)
    except np.linalg.LinAlgError as err:
        msg = f'min-norm solve: the 12 x 12 module Schur complement is singular ({err})'
        raise SingularityError(msg) from err

    # Back substitution.
    lam_leg = lam.reshape(*lead, 2, 6, n_r)[..., _MODULE_OF_LEG, :, :]  # (..., 8, 6, n_r)
    u = a + B @ lam_leg  # (..., 8, 12, n_r)
    x = red.unknowns(u, -d12[..., :, None] * (np.swapaxes(P, -1, -2) @ lam), mask)
    return [x[..., k] for k in range(n_r)]


def _chain_mul(Cb: F64, x: F64) -> F64:
    """``C_i x_i`` blockwise: x (..., 8, 42) → (..., 8, 30)."""
    xs = x.reshape(*x.shape[:-1], 7, 6)[..., _SLOT_OF, :]  # (..., 8, 12, 6)
    prod = np.einsum('...kij,...kj->...ki', Cb, xs)
    out: F64 = (_TO_BODY @ prod).reshape(*x.shape[:-1], 30)
    return out


def body_residual(blocks: NEBlocks, x: F64, rhs: NERhs | None = None) -> NERhs:
    """Residual ``A x − b`` of the 252 Newton–Euler rows, in the layout of :class:`NERhs`.

    Args:
        blocks: the structured system.
        x: (..., 342) candidate solution.
        rhs: right-hand side (default: that of ``blocks``).
    """
    rhs = NERhs(blocks.b_mod, blocks.b_leg) if rhs is None else rhs
    xc = x[..., :F12_COL].reshape(*x.shape[:-1], N_LEGS, N_CHAIN_UNKNOWNS)
    r_leg = _chain_mul(blocks.Cb, xc) - rhs.b_leg
    hx = np.einsum('...ij,...j->...i', blocks.H, xc[..., :6])
    r_mod = (np.einsum('...ij,...j->...i', blocks.P, x[..., F12_COL:]) - rhs.b_mod
             + sum_per_module(hx, 1).reshape(*hx.shape[:-2], 12))
    return NERhs(b_mod=r_mod, b_leg=r_leg)


def residual_norm(blocks: NEBlocks, x: F64, rhs: NERhs | None = None) -> F64:
    """‖A x − b‖ over all 303 + 3s rows (Newton–Euler rows and constraint rows), shape (...,)."""
    r = body_residual(blocks, x, rhs)
    # constraint rows: their residual is the constrained components of x themselves
    norm: F64 = np.sqrt(np.einsum('...i,...i->...', r.b_mod, r.b_mod) + np.einsum('...ij,...ij->...', r.b_leg, r.b_leg)
                        + np.einsum('...i,...i,...i->...', x, x, 1.0 - blocks.mask))
    return norm


def solve_min_norm_many(blocks: NEBlocks, rhs: list[NERhs] | list[tuple[F64, F64]], *,
                        weights: ArrayLike | None = None, refine: bool = True) -> list[DynamicsSolution]:
    """Minimum-norm solutions for several right-hand sides sharing one A (e.g. static + dynamic).

    Args:
        blocks: the structured system (its own b is ignored; pass it in ``rhs`` if wanted).
        rhs: right-hand sides :class:`~.newton_euler.NERhs` (b_mod (..., 12), b_leg (..., 8, 30)).
        weights: optional (342,) positive weights of a diagonal norm (extension, module docstring).
        refine: one step of iterative refinement (costs one more elimination).

    Returns:
        One DynamicsSolution per right-hand side.

    Raises:
        SingularityError: a chain block or the Schur complement is singular, or the solution
            misses ``A x = b`` by more than RESIDUAL_TOL relative (A row-rank deficient).
    """
    rhs = [NERhs(*r) for r in rhs]
    xs = _tree_solve(blocks, rhs, weights)
    if refine:
        residuals = [body_residual(blocks, x, r) for x, r in zip(xs, rhs, strict=True)]
        xs = [x - dx for x, dx in zip(xs, _tree_solve(blocks, residuals, weights), strict=True)]
    return [checked_solution(blocks, x, r) for x, r in zip(xs, rhs, strict=True)]


def checked_solution(blocks: NEBlocks, x: F64, rhs: NERhs, *, where: str = 'min-norm solve') -> DynamicsSolution:
    """``x`` unpacked with its residual, after checking that it satisfies ``A x = b``.

    Args:
        blocks: the structured system.
        x: (..., 342) a solution of it (of any distribution: minimum norm, contact QP).
        rhs: its right-hand side.
        where: the solver, for the message.

    Raises:
        SingularityError: ‖A x − b‖ > RESIDUAL_TOL (1 + ‖b‖) at some sample (A row-rank deficient,
            e.g. all feet in the air); the first such sample is named.
    """
    res = residual_norm(blocks, x, rhs)
    b_norm = np.sqrt(np.einsum('...i,...i->...', rhs.b_mod, rhs.b_mod)
                     + np.einsum('...ij,...ij->...', rhs.b_leg, rhs.b_leg))
    bad = ~(res <= RESIDUAL_TOL * (1.0 + b_norm))  # NaN counts as bad
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
        value = float(res[index]) if bad.ndim else float(res)
        msg = (f'{where}: A x = b not satisfied at sample {index}: |A x - b| = {value:.3g} '
               f'(A is row-rank deficient there, e.g. no foot on the ground to carry the weight)')
        raise SingularityError(msg)
    return unpack(x, res)


def solve_min_norm(blocks: NEBlocks, *, weights: ArrayLike | None = None, refine: bool = True) -> DynamicsSolution:
    """``x = Aᵀ (A Aᵀ)⁻¹ b`` (eq. 3.68 = D.7) by elimination along the chains, unpacked.

    Equal to ``numpy.linalg.lstsq(A, b)`` (minimum-norm least squares) of the dense system of
    :func:`~.newton_euler.assemble` whenever A has full row rank.

    Args:
        blocks: from :func:`~.newton_euler.assemble_blocks`, any leading shape.
        weights: optional (342,) weights w > 0: minimise Σ w_k x_k² instead (extension).
        refine: one step of iterative refinement.

    Returns:
        DynamicsSolution with the leading shape of ``blocks``.

    Raises:
        SingularityError: A is row-rank deficient at some sample.
    """
    return solve_min_norm_many(blocks, [NERhs(blocks.b_mod, blocks.b_leg)], weights=weights, refine=refine)[0]

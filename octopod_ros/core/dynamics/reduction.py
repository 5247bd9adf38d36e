"""Each leg chain of the octopod Newton–Euler system reduced to u_i = (F_57, F_07): x_i = T_i u_i + t_i.

Silva Rico 2009, ch. III: the system A x = b of section 3.3 (bodies 3i..7i, section 3.2; constraint
rows 3.61–3.67). Both of its solutions in this library work in this reduced form: the thesis'
minimum-norm x = Aᵀ (A Aᵀ)⁻¹ b (eq. 3.68 = Appendix D, D.7; :mod:`.min_norm`) and the contact QP
(:mod:`.contact_qp`) — docs/decisions/octopod-dynamics-tree-solver.md and
docs/decisions/octopod-dynamics-contact-qp.md [D].

Every body row-block of chain i (:func:`~.newton_euler.assemble_blocks`) holds its proximal
wrench with an identity block (``C_body,slot`` = the 6 × 6 blocks of
:data:`~.newton_euler.CHAIN_BLOCKS`)::

    7i: F_67 + C_7,57 F_57 + C_7,07 F_07 = b_7        6i: F_46 + C_6,67 F_67 = b_6
    5i: F_T35 + C_5,57 F_57 = b_5                     4i: F_T34 + C_4,46 F_46 = b_4
    3i: F_T13 + C_3,34 F_T34 + C_3,35 F_T35 = b_3

so, given u_i = (F_57, F_07), the other five wrenches follow from the foot towards the hip (F_67,
F_46, F_T35, F_T34, F_T13) and all 42 unknowns of the chain are affine in u_i::

    x_i = T_i u_i + t_i             (satisfies the 30 body rows of chain i for every u_i)

The constraint rows that fall on u_i (3.63 My of F_57, 3.66 the foot moments, 3.67 the force of a
swing foot) are applied by zero columns of T_i: F_57 = D_57 u_i[:6], F_07 = D_07 u_i[6:] with
D the diagonal free masks. What is left of A x = b over z = (u_1, …, u_8, F_12)::

    Γ_i u_i + γ_i = 0                  the passive rows My(F_46) = My(F_67) = 0 of chain i (3.62, 3.64):
                                       [Γ_i | γ_i] = those two rows of [T_i | t_i]
    Σ_{i on module j} H_i (T_i,13 u_i + t_i,13) + P_j F_12 = b_M,j    the 6 rows of body j = 1, 2

with T_i,13, t_i,13 the rows of F_T13,i, H_i its hip block and P_j the rows of F_12 in body j
(:class:`~.newton_euler.NEBlocks`); F_12's own constraint rows (3.65) are its free mask.

# code     thesis / meaning                                                      unit     shape
# u        u_i = (F_57,i, F_07,i), the free wrenches of chain i                  N, N m   (..., 8, 12, r)
# Tt       [T_i | t_i]: x_i = T_i u_i + t_i, one column t_i per right-hand side   mixed    (..., 8, 42, 12 + r)
# HT       H_i T_i,13: u_i → the 6 rows of its module                            mixed    (..., 8, 6, 12)
# Ht       H_i t_i,13: the same at u_i = 0                                       N, N m   (..., 8, 6, r)
# b_mod    b_M, right-hand side of bodies 1 and 2                                N, N m   (..., 12, r)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.types import F64

from ..params import N_LEGS
from .newton_euler import (
    CHAIN_BLOCKS,
    F12_COL,
    MY,
    N_CHAIN_UNKNOWNS,
    T13,
    T34,
    T35,
    W07,
    W46,
    W57,
    W67,
    NEBlocks,
    NERhs,
)

__all__ = ['N_U', 'PASSIVE_ROWS', 'U_ROWS', 'ChainReduction', 'chain_reduction', 'sum_per_module', 'u_mask']

N_U = 12
"""Components of u_i = (F_57, F_07)."""
U_ROWS = np.concatenate([6 * W57 + np.arange(6), 6 * W07 + np.arange(6)])
"""Rows of x_i (42) that hold u_i, in u order."""
PASSIVE_ROWS = np.array([6 * W46 + MY, 6 * W67 + MY])
"""Rows of x_i of the passive rows left to the solvers: My(F_46), My(F_67) (3.62, 3.64)."""
_B3, _B4, _B5, _B6, _B7 = range(5)  # body row-blocks of a chain (newton_euler.BODIES)


def _rows(slot: int) -> slice:
    """Rows of x_i (42) of wrench ``slot``."""
    return slice(6 * slot, 6 * slot + 6)


def u_mask(mask: F64) -> F64:
    """Free mask (..., 342) → that of u_i, (..., 8, 12): 1 = free, 0 = forced to zero (3.63, 3.66, 3.67)."""
    chain = mask[..., :F12_COL].reshape(*mask.shape[:-1], N_LEGS, N_CHAIN_UNKNOWNS)
    out: F64 = chain[..., U_ROWS]
    return out


def sum_per_module(per_leg: F64, n_tail: int) -> F64:
    """Σ over the legs of each module: (..., 8, *tail) → (..., 2, *tail), ``len(tail) = n_tail``.

    Legs 1–4 are on module 1 and legs 5–8 on module 2 (``params.LEG_MODULE``).
    """
    lead = per_leg.shape[:per_leg.ndim - 1 - n_tail]
    tail = per_leg.shape[per_leg.ndim - n_tail:]
    out: F64 = per_leg.reshape(*lead, 2, N_LEGS // 2, *tail).sum(axis=len(lead) + 1)
    return out


class ChainReduction(NamedTuple):
    """A x = b reduced to z = (u_1, …, u_8, F_12), for r right-hand sides (module docstring).

    [T_i | t_i] is one array because the minimum-norm solver multiplies both by the same factors
    (``gram``, the passive rows) in one product each.

    Attributes:
        Tt: (..., 8, 42, 12 + r) [T_i | t_i]: columns 0..11 are T_i = ∂x_i/∂u_i (zero for the
            constrained components of u_i), column 12 + k is x_i at u_i = 0 for right-hand side k.
        HT: (..., 8, 6, 12) H_i T_i,13: u_i as it enters the 6 rows of its module.
        Ht: (..., 8, 6, r) H_i t_i,13.
        b_mod: (..., 12, r) right-hand sides of the 12 module rows (bodies 1, 2).
    """

    Tt: F64
    HT: F64
    Ht: F64
    b_mod: F64

    @property
    def T(self) -> F64:
        """(..., 8, 42, 12) T_i."""
        return self.Tt[..., :N_U]

    @property
    def t(self) -> F64:
        """(..., 8, 42, r) t_i, one column per right-hand side."""
        return self.Tt[..., N_U:]

    @property
    def passive(self) -> F64:
        """(..., 8, 2, 12 + r) [Γ_i | γ_i]: the passive rows Γ_i u_i + γ_i = 0 of every chain."""
        out: F64 = self.Tt[..., PASSIVE_ROWS, :]
        return out

    def gram(self, weights: F64 | None = None) -> F64:
        """(..., 8, 12, 12 + r) T_iᵀ W_i [T_i | t_i]: the chain's ‖x_i‖²_W = uᵀ TᵀWT u + 2 tᵀWT u + tᵀWt.

        Args:
            weights: (..., 8, 42) diagonal of W_i, or None for W = I (the thesis norm).
        """
        Tt = self.Tt if weights is None else weights[..., :, None] * self.Tt
        out: F64 = np.swapaxes(self.T, -1, -2) @ Tt
        return out

    def unknowns(self, u: F64, F_12: F64, mask: F64) -> F64:
        """The full x (..., 342, r) of every chain's u_i and F_12: ``[D (T_i u_i + t_i)]_i, F_12``.

        Args:
            u: (..., 8, 12, r) u_i per chain and right-hand side.
            F_12: (..., 6, r) the inter-module wrench, as it goes into x.
            mask: (..., 342) free mask D: exact zeros in the constrained components (those of u_i
                are zero already; for a u that satisfies the passive rows it removes round-off there).
        """
        lead = self.Tt.shape[:-3]
        x_chain = (self.T @ u + self.t) * mask[..., :F12_COL].reshape(*lead, N_LEGS, N_CHAIN_UNKNOWNS, 1)
        out: F64 = np.concatenate([x_chain.reshape(*lead, F12_COL, u.shape[-1]), F_12], axis=-2)
        return out

    def take(self, index: NDArray[np.intp] | slice) -> ChainReduction:
        """The samples ``index`` (integer array or slice) of the leading axis, e.g. one stance pattern's."""
        return ChainReduction(*(a[index] for a in self))


def chain_reduction(blocks: NEBlocks, rhs: Sequence[NERhs] | None = None) -> ChainReduction:
    """Solve each chain's 30 body rows for its wrenches given u_i, from the foot towards the hip.

    The elimination of the module docstring, for every right-hand side at once.

    Args:
        blocks: the structured system (:func:`~.newton_euler.assemble_blocks`), any leading shape.
        rhs: right-hand sides (b_mod, b_leg) sharing ``blocks``' A (default: ``blocks``' own b).

    Returns:
        ChainReduction with the leading shape of ``blocks`` and r = len(rhs).
    """
    rhs = [NERhs(blocks.b_mod, blocks.b_leg)] if rhs is None else rhs
    Cb, H = blocks.Cb, blocks.H
    lead = Cb.shape[:-4]
    n_r = len(rhs)
    free = u_mask(blocks.mask)
    D57, D07 = free[..., :6], free[..., 6:]
    b = np.stack([r.b_leg for r in rhs], axis=-1).reshape(*lead, N_LEGS, 5, 6, n_r)  # b_3 .. b_7 per chain

    def C(body: int, slot: int) -> F64:
        """Block C_body,slot, (..., 8, 6, 6)."""
        return Cb[..., CHAIN_BLOCKS.index((body, slot)), :, :]

    # Rows 6 s .. 6 s + 5 of [T | t] hold wrench s. Bit-identity: the operation order below is that
    # of the minimum-norm solver before this module existed (e.g. −(C_3,34 F_T34 + C_3,35 F_T35) + b_3,
    # the column scaling C D, T and t side by side in one array, H T and H t as two products); keep
    # it, the demo's recorded minimum-norm bags are compared byte for byte. Other orders (BLAS
    # products over other column counts) differ in the last bits.
    Tt = np.zeros((*lead, N_LEGS, N_CHAIN_UNKNOWNS, N_U + n_r))
    Tt[..., U_ROWS, np.arange(N_U)] = free  # F_57 = D_57 u[:6], F_07 = D_07 u[6:]
    # F_67 = b_7 − C_7,57 F_57 − C_7,07 F_07  (C D: D diagonal, a column scaling)
    Tt[..., _rows(W67), :6] = -(C(_B7, W57) * D57[..., None, :])
    Tt[..., _rows(W67), 6:N_U] = -(C(_B7, W07) * D07[..., None, :])
    Tt[..., _rows(W67), N_U:] = b[..., _B7, :, :]
    # F_46 = b_6 − C_6,67 F_67
    Tt[..., _rows(W46), :] = -(C(_B6, W67) @ Tt[..., _rows(W67), :])
    Tt[..., _rows(W46), N_U:] += b[..., _B6, :, :]
    # F_T35 = b_5 − C_5,57 F_57
    Tt[..., _rows(T35), :] = -(C(_B5, W57) @ Tt[..., _rows(W57), :])
    Tt[..., _rows(T35), N_U:] += b[..., _B5, :, :]
    # F_T34 = b_4 − C_4,46 F_46
    Tt[..., _rows(T34), :] = -(C(_B4, W46) @ Tt[..., _rows(W46), :])
    Tt[..., _rows(T34), N_U:] += b[..., _B4, :, :]
    # F_T13 = b_3 − C_3,34 F_T34 − C_3,35 F_T35
    Tt[..., _rows(T13), :] = -(C(_B3, T34) @ Tt[..., _rows(T34), :] + C(_B3, T35) @ Tt[..., _rows(T35), :])
    Tt[..., _rows(T13), N_U:] += b[..., _B3, :, :]
    hip = Tt[..., _rows(T13), :]
    return ChainReduction(Tt=Tt, HT=H @ hip[..., :N_U], Ht=H @ hip[..., N_U:],
                          b_mod=np.stack([r.b_mod for r in rhs], axis=-1))

"""The contact QP over the reduced unknowns of one stance pattern: its matrices and one DAQP solve.

The chain reduction (:mod:`.reduction`, docs/decisions/octopod-dynamics-tree-solver.md) leaves of
the 309 × 342 system ``A x = b`` (Silva Rico 2009, §3.3) only z = (u₁, …, u₈, F₁₂ force), with
x_i = T_i u_i + t_i: two passive rows per chain (My of F_46 and F_67, eqs. 3.62, 3.64) and the 12
module rows. The thesis' objective ½‖x‖² (eq. 3.68) is ``½ zᵀ H z + fᵀ z`` with the block-diagonal
H = blockdiag(T_iᵀ T_i, I₃); the stance feet's conditions (:mod:`.contact_model`) are rows on the
F_07 columns of z. :mod:`.contact_qp` solves it with its least-violation fallback,
:mod:`.required_mu` bisects its feasibility in μ and the balance controller
(``octopod_ros.core.control.wbc``) solves it at the measured state.

# code      meaning                                                             unit   shape
# H, f      objective ½ zᵀHz + fᵀz of the samples                                mixed  (G, n, n), (G, n)
# A_eq, b_eq  passive and module rows                                             mixed  (G, 28, n), (G, 28)
# C, d      contact rows C z ≤ d (normal row, then the faces, per stance foot)  N      (G, m, n), (m,)
# u_cols    positions in the flattened (8, 12) u of the first n − 3 entries of z  —      (n − 3,)
"""

from __future__ import annotations

from typing import NamedTuple

import daqp
import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.types import F64

from ..params import LEG_MODULE, N_LEGS
from .contact_model import ContactModel, contact_rows
from .newton_euler import NEBlocks
from .reduction import N_U, ChainReduction, sum_per_module, u_mask

__all__ = ['PRIMAL_TOL', 'ReducedQP', 'daqp_solve', 'foot_columns', 'reduced_qp']

_N_EQ = 2 * N_LEGS + 12  # passive rows and module rows
PRIMAL_TOL = 1e-9
"""DAQP's primal feasibility tolerance [N for the contact rows]."""


class ReducedQP(NamedTuple):
    """The contact QP of samples that share one stance pattern, over the free components z.

    ``minimise ½ zᵀ H z + fᵀ z`` subject to ``A_eq z = b_eq`` (28 rows: two passive rows per chain,
    then the 12 module rows) and ``C z ≤ d`` (k + 1 rows per stance foot, in leg order: the normal
    row, then the faces).

    Attributes:
        H: (G, n, n), f: (G, n), A_eq: (G, 28, n), b_eq: (G, 28), C: (G, m, n), d: (m,).
        u_cols: (n_u,) positions in the flattened (8, 12) u of the first n_u = n − 3 entries of z;
            the last three entries of z are the force of F_12.
        friction_rows: (m,) True for the pyramid rows of C, False for the normal rows.
    """

    H: F64
    f: F64
    A_eq: F64
    b_eq: F64
    C: F64
    d: F64
    u_cols: NDArray[np.intp]
    friction_rows: NDArray[np.bool_]


def reduced_qp(blocks: NEBlocks, red: ChainReduction, normals: F64, model: ContactModel) -> ReducedQP:
    """Assemble the reduced QP of samples with one stance pattern (see the module docstring).

    Args:
        blocks: (G,) structured systems, all with the same ``stance`` and ``mask``.
        red: their :func:`chain_reduction`.
        normals: (G, 8, 3) unit surface normals.
        model: contact conditions.
    """
    G = blocks.Cb.shape[0]
    u_cols = np.flatnonzero(u_mask(blocks.mask[0]) > 0)  # free components in the flattened (8, 12) u, leg-major
    n_u = u_cols.size
    n = n_u + 3
    gram, passive = red.gram(), red.passive  # Tᵢᵀ [Tᵢ | tᵢ] (G, 8, 12, 13), [Γᵢ | γᵢ] (G, 8, 2, 13)
    legs = np.arange(N_LEGS)
    # objective Σ_i ‖T_i u_i + t_i‖² + ‖F_12‖²: block-diagonal per chain, over all 96 components of u,
    # then restricted to the free ones (u_cols); the same for the passive rows Γ_i u_i = −γ_i of each
    # chain and for the rows of the module each chain's hip is on
    H_u = np.zeros((G, N_LEGS, N_U, N_LEGS, N_U))
    H_u[:, legs, :, legs, :] = np.moveaxis(gram[..., :N_U], 1, 0)
    passive_u = np.zeros((G, N_LEGS, 2, N_LEGS, N_U))
    passive_u[:, legs, :, legs, :] = np.moveaxis(passive[..., :N_U], 1, 0)
    module_u = np.zeros((G, 2, 6, N_LEGS, N_U))
    module_u[:, np.asarray(LEG_MODULE), :, legs, :] = np.moveaxis(red.HT, 1, 0)
    H = np.zeros((G, n, n))
    H[:, :n_u, :n_u] = H_u.reshape(G, N_LEGS * N_U, N_LEGS * N_U)[:, u_cols[:, None], u_cols]
    H[:, n_u:, n_u:] = np.eye(3)
    f = np.zeros((G, n))
    f[:, :n_u] = gram[..., N_U].reshape(G, N_LEGS * N_U)[:, u_cols]
    A_eq = np.zeros((G, _N_EQ, n))
    A_eq[:, :2 * N_LEGS, :n_u] = passive_u.reshape(G, 2 * N_LEGS, N_LEGS * N_U)[..., u_cols]
    A_eq[:, 2 * N_LEGS:, :n_u] = module_u.reshape(G, 12, N_LEGS * N_U)[..., u_cols]
    A_eq[:, 2 * N_LEGS:, n_u:] = blocks.P[:, :, :3]
    b_eq = np.empty((G, _N_EQ))
    b_eq[:, :2 * N_LEGS] = -passive[..., N_U].reshape(G, 2 * N_LEGS)
    b_eq[:, 2 * N_LEGS:] = red.b_mod[..., 0] - sum_per_module(red.Ht[..., 0], 1).reshape(G, 12)
    # contact rows of the stance feet on their F_07 force columns (x, y, z of each stance leg)
    stance = np.flatnonzero(blocks.stance[0])
    R, h = contact_rows(normals[:, stance, :], model)  # (G, n_st, k + 1, 3)
    k1 = model.faces + 1
    per_foot = np.zeros((G, stance.size, k1, n))
    per_foot[:, np.arange(stance.size)[:, None], :, foot_columns(u_cols, stance)] = np.moveaxis(R, (1, 3), (0, 1))
    C = per_foot.reshape(G, stance.size * k1, n)
    friction_rows = np.tile(np.arange(k1) > 0, stance.size)
    return ReducedQP(H=H, f=f, A_eq=A_eq, b_eq=b_eq, C=C, d=np.tile(h, stance.size), u_cols=u_cols,
                     friction_rows=friction_rows)


def foot_columns(u_cols: NDArray[np.intp], legs: NDArray[np.intp]) -> NDArray[np.intp]:
    """(len(legs), 3) positions in z of the F_07 force (x, y, z) of each leg in ``legs`` (stance legs).

    Args:
        u_cols: :attr:`ReducedQP.u_cols`, the free components of u in z order.
        legs: 0-based leg numbers whose foot force is free (stance legs).
    """
    first = np.searchsorted(u_cols, N_U * np.asarray(legs, dtype=np.intp) + 6)
    return first[:, None] + np.arange(3)


def daqp_solve(H: F64, f: F64, A: F64, upper: F64, lower: F64, n_eq: int, lam: F64 | None
          ) -> tuple[F64, int, F64, int]:
    """One DAQP solve with ``n_eq`` leading equality rows; (z, exitflag, λ, iterations)."""
    sense = np.zeros(A.shape[0], dtype=np.int32)
    sense[:n_eq] = 5  # equality
    z, _, flag, info = daqp.solve(H, f, A, upper, lower, sense, primal_tol=PRIMAL_TOL,
                                  dual_start=lam)
    return np.asarray(z), int(flag), np.asarray(info['lam']), int(info['iterations'])

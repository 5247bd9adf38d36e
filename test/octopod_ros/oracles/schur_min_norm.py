"""Cross-check of the library's minimum-norm solver: elimination of the chain Gram blocks of Ã Ãᵀ.

An independent route to the same point x = Ãᵀ (Ã Ãᵀ)⁻¹ b (Silva Rico 2009, eq. 3.68) as the
library's tree elimination (:mod:`octopod_ros.core.dynamics.min_norm`), and formerly the library's
``method='schur'`` (docs/decisions/octopod-dynamics-tree-solver.md). It shares nothing with the library solver but
the block layout and the residual:

1. the constrained columns are zeroed (Ã = A D, D the free mask, with weights Ã = A D W^{-1/2});
2. Ã Ãᵀ is block-arrowhead: chain i's 30 rows touch only chain i's 42 unknowns, the 12 module rows
   only the hip wrenches F_T13,i and F_12. Eliminating the eight 30 × 30 chain blocks leaves a
   12 × 12 Schur complement::

       K_i = C̃_i C̃_iᵀ,  E_i = C̃_i[:, F_T13 cols],  Z_i = K_i⁻¹ E_i,  z_i = K_i⁻¹ b_i
       S   = Σ_i H̃_i (I − E_iᵀ Z_i) H̃_iᵀ + P̃ P̃ᵀ
       S y_M = b_M − Σ_i H̃_i E_iᵀ z_i,   y_i = z_i − Z_i H̃_iᵀ y_M
       x̃_i = C̃_iᵀ y_i + [H̃_iᵀ y_M at F_T13],   x̃_12 = P̃ᵀ y_M,   x = W^{-1/2} D x̃

It squares the condition number of the chain blocks (K_i is a Gram matrix), which is why the
library eliminates along the chain tree instead.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from octopod_ros.core.dynamics.min_norm import DynamicsSolution, body_residual, checked_solution
from octopod_ros.core.dynamics.newton_euler import CHAIN_BLOCKS, F12_COL, N_CHAIN_UNKNOWNS, N_UNKNOWNS, NEBlocks, NERhs
from octopod_ros.core.params import LEG_MODULE, N_LEGS

_BODY_OF = np.array([body for body, _ in CHAIN_BLOCKS])
_SLOT_OF = np.array([slot for _, slot in CHAIN_BLOCKS])
_MODULE_OF_LEG = np.asarray(LEG_MODULE)


class SchurError(Exception):
    """A chain block or the Schur complement of the oracle is singular."""


def _dense_chains(Ct: Any) -> Any:
    """(..., 8, 12, 6, 6) chain blocks → the dense (..., 8, 30, 42) chain matrices."""
    lead = Ct.shape[:-3]
    dense = np.zeros((*lead, 5, 7, 6, 6))
    dense[..., _BODY_OF, _SLOT_OF, :, :] = Ct
    return np.swapaxes(dense, -3, -2).reshape(*lead, 30, 42)


def _solve_all(blocks: NEBlocks, rhs: list[NERhs], weights: Any) -> list[Any]:
    scale = blocks.mask if weights is None else blocks.mask / np.sqrt(np.asarray(weights, dtype=np.float64))
    s_chain = scale[..., :F12_COL].reshape(*scale.shape[:-1], N_LEGS, 7, 6)
    Ct = blocks.Cb * s_chain[..., _SLOT_OF, None, :]  # C̃_i blocks
    Ht = blocks.H * s_chain[..., None, 0, :]
    Pt = blocks.P * scale[..., None, F12_COL:]
    Cd = _dense_chains(Ct)  # (..., 8, 30, 42)
    K = Cd @ np.swapaxes(Cd, -1, -2)
    E3 = Ct[..., 0, :, :]  # E_i = [E3; 0]: body 3i's F_T13 block
    lead = K.shape[:-3]
    n_r = len(rhs)
    B = np.zeros((*lead, N_LEGS, 30, 6 + n_r))
    B[..., :6, :6] = E3
    for k, r in enumerate(rhs):
        B[..., 6 + k] = r.b_leg
    try:
        X = np.linalg.solve(K, B)
    except np.linalg.LinAlgError as err:
        raise SchurError(f'a chain block C_i C_iᵀ is singular ({err})') from err
    Z, zs = X[..., :6], [X[..., 6 + k] for k in range(n_r)]
    EtZ = np.swapaxes(E3, -1, -2) @ Z[..., :6, :]
    G = (Ht @ (np.eye(6) - EtZ) @ np.swapaxes(Ht, -1, -2)).reshape(*lead, 2, 4, 6, 6).sum(axis=-3)
    S = Pt @ np.swapaxes(Pt, -1, -2)
    S[..., :6, :6] += G[..., 0, :, :]
    S[..., 6:, 6:] += G[..., 1, :, :]
    out = []
    for r, z in zip(rhs, zs, strict=True):
        hz = np.einsum('...ij,...j->...i', Ht, np.einsum('...ji,...j->...i', E3, z[..., :6]))
        r_M = r.b_mod - hz.reshape(*lead, 2, 4, 6).sum(axis=-2).reshape(*lead, 12)
        try:
            y_M = np.linalg.solve(S, r_M[..., None])[..., 0]
        except np.linalg.LinAlgError as err:
            raise SchurError(f'the 12 x 12 Schur complement is singular ({err})') from err
        y_leg = y_M.reshape(*lead, 2, 6)[..., _MODULE_OF_LEG, :]
        hty = np.einsum('...ji,...j->...i', Ht, y_leg)  # H̃_iᵀ y_M
        y = z - np.einsum('...ij,...j->...i', Z, hty)
        xc = np.einsum('...ji,...j->...i', Cd, y)  # C̃_iᵀ y_i
        xc[..., :6] += hty
        x12 = np.einsum('...ji,...j->...i', Pt, y_M)
        out.append(np.concatenate([xc.reshape(*lead, N_LEGS * N_CHAIN_UNKNOWNS), x12], axis=-1) * scale)
    return out


def schur_min_norm_many(blocks: NEBlocks, rhs: list[Any], *, weights: Any = None,
                        refine: bool = True) -> list[DynamicsSolution]:
    """Minimum-norm solutions of ``blocks`` for the right-hand sides ``rhs`` (NERhs or pairs)."""
    rhs = [NERhs(*r) for r in rhs]
    if weights is not None:
        assert np.shape(weights) == (N_UNKNOWNS,)
    xs = _solve_all(blocks, rhs, weights)
    if refine:
        residuals = [body_residual(blocks, x, r) for x, r in zip(xs, rhs, strict=True)]
        xs = [x - dx for x, dx in zip(xs, _solve_all(blocks, residuals, weights), strict=True)]
    # the same feasibility check as the library (rank deficiency raises SingularityError)
    return [checked_solution(blocks, x, r) for x, r in zip(xs, rhs, strict=True)]


def schur_min_norm(blocks: NEBlocks, *, weights: Any = None, refine: bool = True) -> DynamicsSolution:
    """The minimum-norm solution of ``blocks`` by the Schur route (same signature as solve_min_norm)."""
    return schur_min_norm_many(blocks, [NERhs(blocks.b_mod, blocks.b_leg)], weights=weights, refine=refine)[0]

"""Fast path: the reduced contact QP of one sample, with what does not change between ticks kept.

The readable form is :func:`~.contact_reduced.reduced_qp` (the QP's matrices, any number of
samples; ``octopod_ros.core.control.wbc`` solves them with DAQP). A controller assembles the
QP of *one* sample per tick, at a new configuration but mostly with a stance pattern and ground
normals it has seen before. Of the QP (Silva Rico 2009, §3.3, the 309 × 342 system reduced to
z = (u₁..u₈, F₁₂); docs/decisions/octopod-dynamics-tree-solver.md) only the numbers of the chain
reduction change from tick to tick; the rest is structure [D]:

* per stance pattern (the free mask): which components of u are free (``u_cols``) and where each
  entry of the block-diagonal H = blockdiag(TᵢᵀTᵢ, I₃), of the passive rows Γᵢ and of the module
  rows HᵢTᵢ,₁₃ goes in H and A_eq — one gather per matrix instead of the readable form's scatter
  into (8, 12, 8, 12) arrays;
* per stance pattern and normals: the contact rows C z ≤ d (the pyramids, :mod:`.contact_model`),
  taken from the readable :func:`~.contact_reduced.reduced_qp` itself the first time.

The entries are copied, not recomputed, so the matrices are bit-identical to the readable form's
(tested). The cache is a pure function of its keys: a controller that keeps one gives the same bits
on every tick as one that does not.

The balance controller first tries the QP's equality-constrained optimum along the chain tree
(``octopod_ros.core.control.fast_qp``) and assembles these matrices only for the ticks where a
contact row or a torque limit binds (DAQP solves them); docs/decisions/octopod-control-balance-cost.md.

# code      meaning                                                             unit   shape
# H, f      objective ½ zᵀHz + fᵀz                                               mixed  (1, n, n), (1, n)
# A_eq, b_eq  passive and module rows                                             mixed  (1, 28, n), (1, 28)
# C, d      contact rows C z ≤ d                                                 N      (1, m, n), (m,)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.types import F64

from ..params import LEG_MODULE, N_LEGS
from .contact_model import ContactModel
from .contact_reduced import ReducedQP, reduced_qp
from .newton_euler import NEBlocks
from .reduction import N_U, ChainReduction, sum_per_module, u_mask

__all__ = ['ReducedQPCache']

_N_PASSIVE = 2 * N_LEGS  # passive rows of A_eq; the 12 module rows follow
_GRAM_COLS = N_U + 1  # Tᵢᵀ [Tᵢ | tᵢ] of one right-hand side: 12 + 1 columns


class _Pattern(NamedTuple):
    """Where the entries of one stance pattern's H, f and A_eq come from (flat indices)."""

    u_cols: NDArray[np.intp]  # free components of the flattened (8, 12) u, in z order
    h_to: NDArray[np.intp]  # flat positions in H (n, n) of the block-diagonal entries
    h_from: NDArray[np.intp]  # flat positions in gram (8, 12, 13) they are copied from
    f_from: NDArray[np.intp]  # flat positions in gram of the linear term Tᵢᵀtᵢ
    pass_to: NDArray[np.intp]  # flat positions in A_eq (28, n) of the passive rows' entries
    pass_from: NDArray[np.intp]  # flat positions in passive (8, 2, 13)
    mod_to: NDArray[np.intp]  # flat positions in A_eq of the module rows' u entries
    mod_from: NDArray[np.intp]  # flat positions in HT (8, 6, 12)


def _pattern(mask: F64) -> _Pattern:
    """The index maps of the stance pattern with free mask ``mask`` (342,)."""
    u_cols = np.flatnonzero(u_mask(mask) > 0)
    n = u_cols.size + 3
    leg, loc = u_cols // N_U, u_cols % N_U
    same = leg[:, None] == leg[None, :]  # H is block-diagonal over the chains
    a, b = np.nonzero(same)
    k = np.arange(2)[:, None]
    r = np.arange(6)[:, None]
    z = np.arange(u_cols.size)[None, :]
    module = np.asarray(LEG_MODULE)[leg]
    return _Pattern(
        u_cols=u_cols,
        h_to=a * n + b, h_from=leg[a] * N_U * _GRAM_COLS + loc[a] * _GRAM_COLS + loc[b],
        f_from=leg * N_U * _GRAM_COLS + loc * _GRAM_COLS + N_U,
        pass_to=((2 * leg[None, :] + k) * n + z).reshape(-1),
        pass_from=(leg[None, :] * 2 * _GRAM_COLS + k * _GRAM_COLS + loc[None, :]).reshape(-1),
        mod_to=((_N_PASSIVE + 6 * module[None, :] + r) * n + z).reshape(-1),
        mod_from=(leg[None, :] * 6 * N_U + r * N_U + loc[None, :]).reshape(-1))


class ReducedQPCache:
    """The reduced QP of one sample a tick, its structure kept per stance pattern, normals and
    contact model (module docstring)."""

    def __init__(self) -> None:
        self._patterns: dict[bytes, _Pattern] = {}
        self._rows: dict[tuple[bytes, ContactModel], tuple[F64, F64, NDArray[np.bool_]]] = {}

    def reduced_qp(self, blocks: NEBlocks, red: ChainReduction, normals: F64, model: ContactModel) -> ReducedQP:
        """:func:`~.contact_reduced.reduced_qp` of one sample (leading axis 1), bit for bit.

        Args:
            blocks: the system of one sample, leading axis 1.
            red: its :func:`~.reduction.chain_reduction` (first right-hand side used).
            normals: (8, 3) unit surface normals.
            model: the contact conditions (μ, f_min, faces).
        """
        mask = blocks.mask[0]
        key = mask.tobytes()
        pat = self._patterns.get(key)
        if pat is None:
            pat = self._patterns[key] = _pattern(mask)
        rows_key = (key + np.ascontiguousarray(normals, dtype=np.float64).tobytes(), model)
        rows = self._rows.get(rows_key)
        if rows is None:
            full = reduced_qp(blocks, red, normals[None], model)
            rows = self._rows[rows_key] = (full.C, full.d, full.friction_rows)
        n_u = pat.u_cols.size
        n = n_u + 3
        gram = red.gram()[0, ..., :_GRAM_COLS].reshape(-1)  # Tᵢᵀ [Tᵢ | tᵢ] of the first right-hand side
        passive = red.passive[0, ..., :_GRAM_COLS]  # (8, 2, 13)
        H = np.zeros((1, n, n))
        H[0].reshape(-1)[pat.h_to] = gram[pat.h_from]
        H[0, n_u:, n_u:] = np.eye(3)
        f = np.zeros((1, n))
        f[0, :n_u] = gram[pat.f_from]
        A_eq = np.zeros((1, _N_PASSIVE + 12, n))
        flat = A_eq[0].reshape(-1)
        flat[pat.pass_to] = passive.reshape(-1)[pat.pass_from]
        flat[pat.mod_to] = red.HT[0].reshape(-1)[pat.mod_from]
        A_eq[0, _N_PASSIVE:, n_u:] = blocks.P[0, :, :3]
        b_eq = np.empty((1, _N_PASSIVE + 12))
        b_eq[0, :_N_PASSIVE] = -passive[..., N_U].reshape(_N_PASSIVE)
        b_eq[0, _N_PASSIVE:] = red.b_mod[0, :, 0] - sum_per_module(red.Ht[0, ..., 0], 1).reshape(12)
        C, d, friction_rows = rows
        return ReducedQP(H=H, f=f, A_eq=A_eq, b_eq=b_eq, C=C, d=d, u_cols=pat.u_cols, friction_rows=friction_rows)

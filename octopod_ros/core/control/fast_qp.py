"""Fast path: the balance QP's usual answer, the equality-constrained optimum, along the chain tree.

The readable form is :func:`~.wbc.solve_balance_qp` with the reduced QP of
:mod:`~octopod_ros.core.dynamics.contact_reduced` and DAQP. Where no contact row and no torque
limit binds (the usual tick), the QP's optimum is the minimum of the thesis' ½‖x‖² (Silva Rico
2009, eq. 3.68) under ``A x = b`` alone, restricted to the stance pattern. That minimum is solved
here as the minimum-norm solver does (:mod:`~octopod_ros.core.dynamics.min_norm`, Appendix D;
docs/decisions/octopod-dynamics-tree-solver.md) on the controller's own chain reduction
x_i = T_i u_i + t_i: one 14 × 14 KKT block per chain (u_i and the multipliers of its two passive
rows Γ_i u_i + γ_i = 0) coupled by the 12 module multipliers λ through a 12 × 12 Schur complement::

    [TᵢᵀTᵢ + (I − D_i)  Γᵢᵀ] [uᵢ]     [Tᵢᵀtᵢ]   [(H_i Tᵢ,13)ᵀ]
    [Γᵢ                 0  ] [μᵢ] = − [γᵢ   ] − [0          ] λ_j(i)

    S λ = b_M − Σ_i H_i (Tᵢ,13 aᵢ + tᵢ,13),  S = −P₃P₃ᵀ + Σ_i H_i Tᵢ,13 Bᵢ,   uᵢ = aᵢ + Bᵢ λ_j(i),  F_12 = −P₃ᵀλ

(D_i the free mask of u_i: a constrained component solves to 0; P₃ the force columns of P).
The point is then checked against every inequality of the QP — the stance feet's rows
``R F_07 ≤ h`` (normal force, pyramid faces; :func:`~octopod_ros.core.dynamics.contact_model.contact_rows`)
and |τ| ≤ τ_max — and, where all hold, it is the QP's unique optimum (H ≻ 0, a convex problem);
otherwise the caller solves the QP with DAQP as the readable form does. Only the foot forces and
the 24 torques are read for the check, so no 89 × 89 KKT matrix and no reduced QP matrices are
formed on these ticks (one batched solve of eight 14 × 14 blocks and one 12 × 12) [D].

Its ‖A x − b‖ is that of the rows the reduction leaves (the passive and module rows); the
chains' body rows hold by construction of x_i = T_i u_i + t_i and the constraint rows by the mask,
to round-off. It is held to RESIDUAL_TOL (1 + ‖b_mod‖), stricter than the readable check's
(1 + ‖b‖); a tick that fails it goes to the readable path, which decides. Tested equal to the
readable form to 1e-9 in every output (test/octopod_ros/core/control/test_fast_paths.py);
docs/decisions/octopod-control-balance-cost.md.

# code      meaning                                                     unit   shape
# u         free wrenches (F_57, F_07) of every chain                   N, Nm  (8, 12)
# F12       force of the inter-module joint, axes of c1                 N      (3,)
# tau       actuator torques θ2, θ6, θ19 per leg                        N m    (8, 3)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgesv

from closed_chain_sim.core.types import F64

from ..dynamics.contact_model import ContactModel, contact_rows
from ..dynamics.min_norm import RESIDUAL_TOL, DynamicsSolution, unpack
from ..dynamics.newton_euler import F12_COL, MY, N_UNKNOWNS, T13, T34, T35, NEBlocks
from ..dynamics.reduction import N_U, ChainReduction, u_mask
from ..params import N_LEGS

__all__ = ['EqualityOptimum', 'FastQP']

_TAU_ROWS = np.array([6 * T13 + 5, 6 * T34 + MY, 6 * T35 + MY])  # τ1, τ2, τ3 in x_i
_U = np.arange(N_U)
_N_KKT = N_U + 2  # u_i and the multipliers of the two passive rows


class EqualityOptimum(NamedTuple):
    """The equality-constrained optimum where it satisfies the QP's inequalities.

    Attributes:
        solution: the distribution (every joint wrench, τ, F07) and its residual.
        active: (8,) stance feet with a pyramid face within 1e-6 N of its edge.
    """

    solution: DynamicsSolution
    active: NDArray[np.bool_]


class _Pattern(NamedTuple):
    """What one stance pattern fixes: the KKT blocks' constant part and the stance legs."""

    kkt: F64  # (8, 14, 14) with I − D_i on the constrained components of u_i, zeros elsewhere
    stance: NDArray[np.intp]  # stance legs (0-based)
    mask: F64  # (8, 42, 1) free mask of the chains' unknowns


class FastQP:
    """The equality-constrained optimum of the balance QP (module docstring), with the constant
    parts of the KKT blocks kept per stance pattern and the contact rows per (pattern, normals,
    contact model). A pure function of its keys: the same bits with or without the kept parts."""

    def __init__(self) -> None:
        self._patterns: dict[bytes, _Pattern] = {}
        self._rows: dict[tuple[bytes, ContactModel], tuple[F64, F64]] = {}

    def _pattern(self, mask: F64, stance: NDArray[np.bool_]) -> _Pattern:
        key = stance.tobytes()
        pat = self._patterns.get(key)
        if pat is None:
            kkt = np.zeros((N_LEGS, _N_KKT, _N_KKT))
            kkt[:, _U, _U] = 1.0 - u_mask(mask)
            chain_mask = mask[:F12_COL].reshape(N_LEGS, -1, 1)
            pat = self._patterns[key] = _Pattern(kkt=kkt, stance=np.flatnonzero(stance), mask=chain_mask)
        return pat

    def _contact(self, stance: NDArray[np.bool_], legs: NDArray[np.intp], normals: F64,
                 model: ContactModel) -> tuple[F64, F64]:
        """Rows ``R F_07 ≤ h`` of the stance feet: R (n_st, k + 1, 3), h (k + 1,)."""
        key = (stance.tobytes() + np.ascontiguousarray(normals, dtype=np.float64).tobytes(), model)
        rows = self._rows.get(key)
        if rows is None:
            rows = self._rows[key] = contact_rows(np.asarray(normals, dtype=np.float64)[legs], model)
        return rows

    def optimum(self, blocks: NEBlocks, red: ChainReduction, normals: F64, model: ContactModel,
                tau_max: float | None) -> EqualityOptimum | None:
        """The equality-constrained optimum of QP (1) of :mod:`.wbc`, or None where it violates an
        inequality (or a block is singular, or A x = b is not met): then the QP is solved by DAQP.

        Args:
            blocks: the system of one sample (no leading axis).
            red: its chain reduction (no leading axis; the first right-hand side is solved).
            normals: (8, 3) unit ground normals.
            model: the cones (μ_ctrl, f_min, faces).
            tau_max: |τ| limit [N m] or None.
        """
        stance = blocks.stance
        pat = self._pattern(blocks.mask, stance)
        Tt = red.Tt[..., :N_U + 1]  # (8, 42, 13): [T_i | t_i] of the first right-hand side
        T = Tt[..., :N_U]
        HT = red.HT  # (8, 6, 12)
        passive = red.passive[..., :N_U + 1]  # (8, 2, 13)
        gram = np.swapaxes(T, -1, -2) @ Tt  # Tᵢᵀ [Tᵢ | tᵢ]
        M = pat.kkt.copy()
        M[:, :N_U, :N_U] += gram[..., :N_U]
        M[:, :N_U, N_U:] = np.swapaxes(passive[..., :N_U], -1, -2)
        M[:, N_U:, :N_U] = passive[..., :N_U]
        rhs = np.zeros((N_LEGS, _N_KKT, 7))
        rhs[:, :N_U, 0] = gram[..., N_U]
        rhs[:, N_U:, 0] = passive[..., N_U]
        rhs[:, :N_U, 1:] = np.swapaxes(HT, -1, -2)
        try:
            X = np.linalg.solve(M, -rhs)
        except np.linalg.LinAlgError:
            return None
        aB = X[:, :N_U]  # u_i = a_i + B_i λ_j(i): a_i the first column, B_i the other six
        P3 = blocks.P[:, :3]
        S = -(P3 @ P3.T)
        hip = (HT @ aB).reshape(2, 4, 6, 7).sum(axis=1)  # Σ_i H_i Tᵢ,13 [aᵢ | Bᵢ] per module
        S[:6, :6] += hip[0, :, 1:]
        S[6:, 6:] += hip[1, :, 1:]
        r_M = blocks.b_mod - (hip[..., 0] + red.Ht[..., 0].reshape(2, 4, 6).sum(axis=1)).reshape(12)
        _, _, lam, info = dgesv(S, r_M)
        if info != 0:
            return None
        u = (aB[..., 0].reshape(2, 4, N_U) + (aB[..., 1:].reshape(2, 4, N_U, 6) @ lam.reshape(2, 1, 6, 1))[..., 0]
             ).reshape(N_LEGS, N_U)  # (8, 12)
        F12 = -(P3.T @ lam)
        # the inequalities: the stance feet's contact rows, then the torque limits
        legs = pat.stance
        R, h = self._contact(stance, legs, normals, model)
        rows = (R @ u[legs, 6:9, None])[..., 0] - h  # (n_st, k + 1)
        if not (rows <= 0.0).all():  # NaN fails too
            return None
        u1 = np.empty((N_LEGS, N_U + 1, 1))
        u1[:, :N_U, 0] = u
        u1[:, N_U] = 1.0
        x_chain = (Tt @ u1) * pat.mask  # (8, 42, 1): x_i = D (T_i u_i + t_i)
        tau = x_chain[:, _TAU_ROWS, 0]
        if tau_max is not None and not (np.abs(tau) <= tau_max).all():
            return None
        x = np.zeros(N_UNKNOWNS)
        x[:F12_COL] = x_chain.reshape(F12_COL)
        x[F12_COL:F12_COL + 3] = F12
        # ‖A x − b‖ of the rows the reduction leaves: passive rows, module rows (module docstring)
        r_pass = (passive @ u1)[..., 0]
        hx = (blocks.H @ x_chain[:, :6])[..., 0].reshape(2, 4, 6).sum(axis=1).reshape(12)
        r_mod = hx + P3 @ F12 - blocks.b_mod
        residual = np.sqrt(np.vdot(r_pass, r_pass) + np.vdot(r_mod, r_mod))
        # against ‖b_mod‖ ≤ ‖b‖: stricter than the readable check; where it fails the readable decides
        if not residual <= RESIDUAL_TOL * (1.0 + np.sqrt(np.vdot(blocks.b_mod, blocks.b_mod))):
            return None
        active = np.zeros(N_LEGS, dtype=bool)
        active[legs] = rows[:, 1:].max(axis=1) >= -1e-6
        return EqualityOptimum(solution=unpack(x, np.asarray(residual)), active=active)

"""The diamond dynamics body by body, structured as the thesis writes it (García Gálvez 2008, §4.5).

For every moving body i ∈ {2, …, 9} the thesis forms (thesis §4.5, Appendix A):

* ``∂L_i/∂q̇_j = e_jᵀ P_Ci q̇``  (T4.54–4.92) → the mass matrix ``[D] = Σ_i P_Ci`` (P_C6 = m6 I₂);
* ``d/dt(∂L_i/∂q̇_j) = D_ij q̈ + K_ij q̇`` with ``K_ij = e_jᵀ Ṗ_Ci`` (T4.93–4.108); the thesis
  never writes Ṗ_Ci, here it is the chain rule ``Σ_k ∂P_Ci/∂θ_k ω_k``;
* ``∂L_i/∂q_j = K̄_ij q̇ + G_ij`` (T4.109–4.128), K̄ from the printed formulas (with ``N_b2``,
  ``N_b4`` for bodies 2, 4, 8, 9 and ``S_k`` for bodies 3, 5, 7), ``G_ij = m_i gᵀ ∂R_Gi/∂q_j``;

and the model (T4.145–4.149) in the consistent signs of docs/decisions/diamond-dynamics-model.md [C]:
``[D] q̈ + Σ_i (K_i − K̄_i) q̇ − Σ_i G_i = J24ᵀ τ + F_e``. Corrections used (docs/decisions/diamond-dynamics-model.md):
P_B3 = n3 n3ᵀ, P_B5 = n5 n5ᵀ (not N3ᵀN3, N5ᵀN5), P_C8 with m₈, R'_G3 = [R(θ3)] r'_G3 (T4.11).

This module is the cross-check of :mod:`diamond_ros.core.dynamics` (joint-space assembly); the
two agree to 1e-12 (test). It is slower and meant for inspection and for publishing the per-body
breakdown, not for the control loop.

# code      thesis            meaning                                                unit    shape
# BODIES    2..9              body numbers along the body axis                       —       (8,)
# P_C       P_Ci              ∂L_i/∂q̇ = P_Ci q̇; Σ P_Ci = [D] (T4.62, 4.69, …, 4.90)    kg      (..., 8, 2, 2)
# K         K_ij q̇            e_jᵀ Ṗ_Ci q̇  (T4.101)                                  N       (..., 8, 2)
# Kbar      K̄_ij q̇            velocity part of ∂L_i/∂q_j  (T4.109–4.127)             N       (..., 8, 2)
# G_thesis  G_ij              m_i gᵀ ∂R_Gi/∂q_j = −∂V_i/∂q_j  (T4.110–4.128)          N       (..., 8, 2)
# a2..a5    a_k               x e⊥(θ) vectors of (T4.27), (T4.33), (T4.39), (T4.44)   m       (..., 2)
# M3, M5    M3, M5            [a3 b3], [a5 b5]  (T4.34), (T4.45)                      m       (..., 2, 2)
# b2, b4    b2, b4            N3ᵀ i, N5ᵀ i: ω2 = b2ᵀ q̇, ω4 = b4ᵀ q̇  (T4.29), (T4.40)   1/m     (..., 2)
# n3, n5    jᵀN3, jᵀN5        ω3 = n3ᵀ q̇, ω5 = n5ᵀ q̇                                1/m     (..., 2)
# Nb2, Nb4  N_b2, N_b4        ∂b/∂q = M_b J⁻¹  (TA.9), (TA.14)                       1/m²    (..., 2, 2)
# S2..S5    S_k               ∂(MN)ᵀ/∂θk (MN) + (MN)ᵀ ∂(MN)/∂θk  (T4.114), (T4.120)  1       (..., 2, 2)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.types import F64

from .ik import DiamondIK, ik_position, ik_velocity
from .params import DiamondParams
from .support import broadcast, check_finite_result, external_force, solve_2x2, vec2

__all__ = ['BODIES', 'ThesisTerms', 'inverse_dynamics_thesis', 'thesis_model', 'thesis_terms']

BODIES: tuple[int, ...] = (2, 3, 4, 5, 6, 7, 8, 9)


class ThesisTerms(NamedTuple):
    """Per-body terms at sample(s); the body axis (length 8) follows :data:`BODIES`."""

    P_C: F64       # (..., 8, 2, 2) [kg]
    K: F64         # (..., 8, 2) K_ij q̇ = e_jᵀ Ṗ_Ci q̇ [N]
    Kbar: F64      # (..., 8, 2) K̄_ij q̇ [N]
    G_thesis: F64  # (..., 8, 2) G_ij (thesis sign: −∂V_i/∂q_j) [N]


def _T(A: F64) -> F64:
    return np.swapaxes(A, -1, -2)


def _mv(A: F64, v: F64) -> F64:
    out: F64 = np.einsum('...ij,...j->...i', A, v)
    return out


def _dot(a: F64, b: F64) -> F64:
    out: F64 = np.einsum('...i,...i->...', a, b)
    return out


def _outer(a: F64, b: F64) -> F64:
    return a[..., :, None] * b[..., None, :]


def _cols(c0: F64, c1: F64) -> F64:
    """2×2 matrix with columns c0, c1."""
    return np.stack((c0, c1), -1)


def _e(t: F64) -> F64:
    return np.stack((np.cos(t), np.sin(t)), -1)


def _ep(t: F64) -> F64:
    return np.stack((-np.sin(t), np.cos(t)), -1)


def _rot_terms(mu: float, b: F64, Nb: F64, w: F64, qd: F64) -> tuple[F64, F64, F64]:
    """Bodies whose P_C = μ b bᵀ (2, 4, 8, 9): P_C, Ṗ_C q̇ and the N_b part of K̄ q̇.

    ḃ = N_b q̇ (TA.9) so Ṗ_C q̇ = μ (ḃ ω + b ḃᵀq̇); K̄ q̇ (second term of (T4.109)) = μ ω N_bᵀ q̇.
    """
    bd = _mv(Nb, qd)
    P = mu * _outer(b, b)
    K = mu * (bd * w[..., None] + b * _dot(bd, qd)[..., None])
    Kbar = mu * w[..., None] * _mv(_T(Nb), qd)
    return P, K, Kbar


def _loop_body(m: float, I: float, MN: F64, dMN: tuple[F64, F64], n: F64, dn: tuple[F64, F64],
               phi: tuple[F64, F64], w: tuple[F64, F64], wn: F64, qd: F64) -> tuple[F64, F64, F64]:
    """Bodies 3, 5, 7: P_C = m (MN)ᵀ(MN) + I n nᵀ, with S_k and ∂n/∂θ_k (T4.114–4.115, T4.120–4.121).

    Args:
        MN: M3 N3 (or M5 N5), the CG-velocity Jacobian; dMN: its θ-derivatives (θ2, θ3) / (θ4, θ5).
        n: angular-rate row (n3 or n5); dn: its θ-derivatives.
        phi: (∂θa/∂q, ∂θb/∂q) = (b2, n3) or (b4, n5), each (..., 2).
        w: (ωa, ωb); wn: the body's own rate (ω3 or ω5).
    """
    S = [_T(d) @ MN + _T(MN) @ d for d in dMN]
    P = m * _T(MN) @ MN + I * _outer(n, n)
    Pdot = m * (S[0] * w[0][..., None, None] + S[1] * w[1][..., None, None])
    nd = dn[0] * w[0][..., None] + dn[1] * w[1][..., None]
    Pdot = Pdot + I * (_outer(nd, n) + _outer(n, nd))
    K = _mv(Pdot, qd)
    qSq = [np.einsum('...i,...ij,...j->...', qd, s, qd) for s in S]
    dwn = [_dot(d, qd) for d in dn]  # ∂ω_n/∂θ_k at fixed q̇
    Kbar = (0.5 * m * (qSq[0][..., None] * phi[0] + qSq[1][..., None] * phi[1])
            + I * wn[..., None] * (dwn[0][..., None] * phi[0] + dwn[1][..., None] * phi[1]))
    return P, K, Kbar


def _terms(p: DiamondParams, ik: DiamondIK, qd: F64) -> ThesisTerms:
    I = p.centroidal_inertias()
    th = ik.theta
    t2, t3, t4, t5 = th[..., 0], th[..., 1], th[..., 2], th[..., 3]
    omega = ik_velocity(p, ik, qd)
    w2, w3, w4, w5 = omega[..., 0], omega[..., 1], omega[..., 2], omega[..., 3]
    N3, N5 = ik.N3, ik.N5
    zero = np.zeros((*th.shape[:-1], 2))
    # ∂N/∂θ_k = −N (∂J/∂θ_k) N (Appendix A; ∂J23/∂θ2 = [−x2 e(θ2), 0], …)
    dN3 = (-N3 @ _cols(-p.x2 * _e(t2), zero) @ N3, -N3 @ _cols(zero, -p.x3 * _e(t3)) @ N3)
    dN5 = (-N5 @ _cols(-p.x4 * _e(t4), zero) @ N5, -N5 @ _cols(zero, -p.x5 * _e(t5)) @ N5)
    b2, n3, b4, n5 = N3[..., 0, :], N3[..., 1, :], N5[..., 0, :], N5[..., 1, :]
    Nb2 = _cols(dN3[0][..., 0, :], dN3[1][..., 0, :]) @ N3  # (TA.9): [∂b2/∂θ2, ∂b2/∂θ3] J23⁻¹
    Nb4 = _cols(dN5[0][..., 0, :], dN5[1][..., 0, :]) @ N5  # (TA.14)
    dn3 = (dN3[0][..., 1, :], dN3[1][..., 1, :])
    dn5 = (dN5[0][..., 1, :], dN5[1][..., 1, :])
    a2, a3, a4, a5 = p.x2g * _ep(t2), p.x2 * _ep(t2), p.x4g * _ep(t4), p.x4 * _ep(t4)
    M3 = _cols(a3, p.x3g * _ep(t3))  # (T4.34), with R'_G3 = [R(θ3)] r'_G3 [C]
    M5 = _cols(a5, p.x5g * _ep(t5))  # (T4.45)
    MN3, MN5 = M3 @ N3, M5 @ N5
    dMN3 = (_cols(-p.x2 * _e(t2), zero) @ N3 + M3 @ dN3[0], _cols(zero, -p.x3g * _e(t3)) @ N3 + M3 @ dN3[1])
    dMN5 = (_cols(-p.x4 * _e(t4), zero) @ N5 + M5 @ dN5[0], _cols(zero, -p.x5g * _e(t5)) @ N5 + M5 @ dN5[1])
    gv = np.array([0.0, -p.g])
    m6t = p.m6_total

    # first terms of K̄_2j, K̄_4j, K̄_8j, K̄_9j: m (aᵀ ∂a/∂θ) ω² b (identically 0 in exact arithmetic)
    def first(m: float, a: F64, da: F64, w: F64, b: F64) -> F64:
        return m * (_dot(a, da) * w**2)[..., None] * b

    P2, K2, Kb2 = _rot_terms(p.m2 * p.x2g**2 + I[2], b2, Nb2, w2, qd)  # (T4.60–4.62), (T4.109)
    Kb2 = Kb2 + first(p.m2, a2, -p.x2g * _e(t2), w2, b2)
    P9, K9, Kb9 = _rot_terms(p.m9 * p.x2g**2 + I[9], b2, Nb2, w2, qd)  # (T4.90), (T4.127)
    Kb9 = Kb9 + first(p.m9, a2, -p.x2g * _e(t2), w2, b2)
    P8, K8, Kb8 = _rot_terms(p.m8 * p.x2**2, b2, Nb2, w2, qd)  # (T4.89) [C: with m8], (T4.126)
    Kb8 = Kb8 + first(p.m8, a3, -p.x2 * _e(t2), w2, b2)
    P4, K4, Kb4 = _rot_terms(p.m4 * p.x4g**2 + I[4], b4, Nb4, w4, qd)  # (T4.70–4.76), (T4.118)
    Kb4 = Kb4 + first(p.m4, a4, -p.x4g * _e(t4), w4, b4)
    P3, K3, Kb3 = _loop_body(p.m3, I[3], MN3, dMN3, n3, dn3, (b2, n3), (w2, w3), w3, qd)  # (T4.63–4.69)
    P7, K7, Kb7 = _loop_body(p.m7, I[7], MN3, dMN3, n3, dn3, (b2, n3), (w2, w3), w3, qd)  # (T4.85)
    P5, K5, Kb5 = _loop_body(p.m5, I[5], MN5, dMN5, n5, dn5, (b4, n5), (w4, w5), w5, qd)  # (T4.77–4.82)
    P6 = np.broadcast_to(m6t * np.eye(2), P2.shape)  # (T4.83–4.84)
    G = {
        2: p.m2 * (a2 @ gv)[..., None] * b2, 9: p.m9 * (a2 @ gv)[..., None] * b2,  # (T4.110), (T4.128)
        8: p.m8 * (a3 @ gv)[..., None] * b2,  # (T4.126)
        4: p.m4 * (a4 @ gv)[..., None] * b4,  # (T4.119)
        3: p.m3 * _mv(_T(MN3), gv), 7: p.m7 * _mv(_T(MN3), gv),  # (T4.115), (T4.125)
        5: p.m5 * _mv(_T(MN5), gv),  # (T4.121)
        6: np.broadcast_to(m6t * gv, b2.shape),  # (T4.123)
    }
    Ps = {2: P2, 3: P3, 4: P4, 5: P5, 6: P6, 7: P7, 8: P8, 9: P9}
    Ks = {2: K2, 3: K3, 4: K4, 5: K5, 6: zero, 7: K7, 8: K8, 9: K9}
    Kbs = {2: Kb2, 3: Kb3, 4: Kb4, 5: Kb5, 6: zero, 7: Kb7, 8: Kb8, 9: Kb9}

    def stack(d: dict[int, F64], ax: int) -> F64:
        return np.stack([d[i] for i in BODIES], axis=ax)

    return ThesisTerms(stack(Ps, -3), stack(Ks, -2), stack(Kbs, -2), stack(G, -2))


def thesis_terms(p: DiamondParams, q: F64, qd: F64) -> ThesisTerms:
    """Per-body P_C, K q̇, K̄ q̇ and G_ij at tool point(s) q with velocity q̇ ((T4.54)–(T4.128)).

    Args:
        p: robot description (inertia_about and payload_mass honoured; payload in body 6).
        q, qd: tool point [m], velocity [m/s], (..., 2), broadcastable.

    Returns:
        ThesisTerms with a body axis of length 8 (:data:`BODIES`) before the matrix axes.

    Raises:
        ShapeError, UnreachableError: as :func:`~diamond_ros.core.kinematics.ik_position`.
    """
    q, qd = broadcast((vec2(q, 'q'), 'q'), (vec2(qd, 'qd'), 'qd'))
    return _terms(p, ik_position(p, q), qd)


def thesis_model(p: DiamondParams, q: F64, qd: F64) -> tuple[F64, F64, F64]:
    """(D, K q̇, G) assembled as (T4.145–4.148) with the signs of docs/decisions/diamond-dynamics-model.md [C].

    ``D = Σ_i P_Ci``, ``K q̇ = Σ_i (K_i − K̄_i) q̇``, ``G = −Σ_i G_i`` (= ∂V/∂q).

    Raises:
        ShapeError, UnreachableError, SingularityError: as :func:`thesis_terms`; singular if not finite.
    """
    q, qd = broadcast((vec2(q, 'q'), 'q'), (vec2(qd, 'qd'), 'qd'))
    ik = ik_position(p, q)
    t = _terms(p, ik, qd)
    D = t.P_C.sum(axis=-3)
    Kqd = (t.K - t.Kbar).sum(axis=-2)
    G = -t.G_thesis.sum(axis=-2)
    check_finite_result(D, 'thesis_model', ik)
    return D, Kqd, G


def inverse_dynamics_thesis(p: DiamondParams, q: F64, qd: F64, qdd: F64, F_e: F64 | None = None) -> F64:
    """τ = 𝒟 q̈ + 𝒦 q̇ + 𝒢 with 𝒟 = J24⁻ᵀ[D], 𝒦 = J24⁻ᵀ[K], 𝒢 = J24⁻ᵀ[G − F_e]  (T4.149) [C].

    Raises:
        ShapeError, UnreachableError, SingularityError: as :func:`thesis_model`.
    """
    F = external_force(p, F_e)
    q, qd, qdd = broadcast((vec2(q, 'q'), 'q'), (vec2(qd, 'qd'), 'qd'), (vec2(qdd, 'qdd'), 'qdd'))
    ik = ik_position(p, q)
    D, Kqd, G = thesis_model(p, q, qd)
    J24T = _T(ik.J24)
    calD = np.stack([solve_2x2(J24T, D[..., :, k])[0] for k in range(2)], -1)  # 𝒟 = J24⁻ᵀ D
    calK, _ = solve_2x2(J24T, Kqd)
    calG, _ = solve_2x2(J24T, G - F)
    tau = _mv(calD, qdd) + calK + calG
    check_finite_result(tau, 'inverse_dynamics_thesis', ik)
    return tau

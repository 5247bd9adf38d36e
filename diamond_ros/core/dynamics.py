"""Diamond robot dynamics in task coordinates: D(q) q̈ + K(q, q̇) q̇ + G(q) = J24(q)ᵀ τ + F_e.

García Gálvez 2008, chapter 4 (§4.5.5, (T4.145)–(T4.149)) and Appendix A, in a consistent form
(docs/decisions/diamond-dynamics-model.md) [C]: the gravity vector is ``G = ∂V/∂q`` with ``V = +g Σ m_i y_Gi``
(thesis (T4.7); (T4.4) has the sign flipped), ``F_e`` is on the right-hand side, and the corrected
inertia terms P_B3 = n3 n3ᵀ, P_B5 = n5 n5ᵀ, P_C8 with m₈ are used. The production path is a
*joint-space assembly* (docs/decisions/diamond-dynamics-joint-space-assembly.md) [D]: the two open two-bar chains (bars
2, 3, 7, 8, 9 lumped on θ2, θ3;
bars 4, 5 on θ4, θ5) projected onto q by N3 = J23⁻¹ and N5 = J45⁻¹, plus the translating
end effector. :mod:`diamond_ros.core.dynamics_thesis` computes the same terms body by body
(P_C, K, K̄, G of (T4.54)–(T4.128)); a test holds the two to 1e-12.

Bars 7, 8, 9 follow kinematically ((T4.19)–(T4.22), (T4.50)–(T4.52)): θ7 = θ3, θ9 = θ2, body 8
translates with the left elbow. Their unspecified geometry (x0, x8, R'_G8) only adds constants to V
(docs/decisions/diamond-drawing-offsets.md).

# code    thesis        meaning                                                    unit     shape
# q       q = [x, y]    tool point                                                  m        (..., 2)
# qd, qdd q̇, q̈          tool-point velocity, acceleration                           m/s(²)   (..., 2)
# tau     τ = [τ2, τ4]  actuator torques on bars 2, 4 (CCW positive, §4.5.4)       N·m      (..., 2)
# F_e     F_e           external force on the end effector, base frame [A]         N        (..., 2)
# D       [D]           generalized mass matrix Σ P_Ci + m6 I  (T4.147) [C]         kg       (..., 2, 2)
# Kqd     [K] q̇         velocity (Coriolis/centrifugal) vector Ḋ q̇ − ½ ∂(q̇ᵀDq̇)/∂q  N        (..., 2)
# G       −Σ G_ij       gravity vector ∂V/∂q  [C]                                  N        (..., 2)
# J24     J24           [b2ᵀ; b4ᵀ] = ∂(θ2, θ4)/∂(x, y)  (T4.142)                    1/m      (..., 2, 2)
# mu22..  μ22, μ33, β23 lumped open-chain inertias of the left loop [D]            kg·m²    ()
# mu44..  μ44, μ55, β45 lumped open-chain inertias of the right loop                kg·m²    ()
# gam2..5 γ2..γ5        lumped first mass moments: V = g (γ2 s2 + γ3 s3 + γ4 s4 + γ5 s5 + …)  kg·m  ()
# m6t     m_6 + m_p     end-effector mass with the rigid payload [D]                kg       ()
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.types import F64

from . import fast
from .ik import DiamondIK, ik_acceleration, ik_position, ik_velocity
from .lumped import LumpedInertia, lumped_inertia
from .params import DiamondParams
from .support import broadcast, check_finite_result, external_force, solve_2x2, transpose, vec2

__all__ = [
    'DynamicsTerms',
    'LumpedInertia',
    'OpenChains',
    'actuated_jacobian',
    'dynamics_terms',
    'forward_dynamics',
    'gravity',
    'inverse_dynamics',
    'kinetic_energy',
    'lumped_inertia',
    'mass_matrix',
    'open_chains',
    'potential_energy',
    'velocity_term',
]


class DynamicsTerms(NamedTuple):
    """Breakdown of the inverse dynamics at sample(s) (leading shape of q), thesis §4.5.5."""

    D: F64    # (..., 2, 2) mass matrix [kg]
    Kqd: F64  # (..., 2) velocity term K(q, q̇) q̇ [N]
    G: F64    # (..., 2) gravity vector ∂V/∂q [N]
    J24: F64  # (..., 2, 2) actuated inverse-kinematic Jacobian [1/m]
    tau: F64  # (..., 2) actuator torques (τ2, τ4) [N·m]


# ---------------------------------------------------------------------------------------------
# the joint-space assembly: two open two-bar chains projected onto q
# (docs/decisions/diamond-dynamics-joint-space-assembly.md)
# ---------------------------------------------------------------------------------------------
class OpenChains(NamedTuple):
    """The two open chains at sample(s): inertia matrices and gravity torques in joint space."""

    M_L: F64  # (..., 2, 2) [[μ22, β23 cos(θ2 − θ3)], [β23 cos(θ2 − θ3), μ33]]  [kg m²]
    M_R: F64  # (..., 2, 2) [[μ44, β45 cos(θ4 − θ5)], [β45 cos(θ4 − θ5), μ55]]
    g_L: F64  # (..., 2) g [γ2 cos θ2, γ3 cos θ3]  [N m]
    g_R: F64  # (..., 2) g [γ4 cos θ4, γ5 cos θ5]


def _symmetric(a: F64, b: F64, c: F64) -> F64:
    """[[a, b], [b, c]] for broadcastable a, b, c."""
    a, b, c = np.broadcast_arrays(a, b, c)
    return np.stack((np.stack((a, b), -1), np.stack((b, c), -1)), -2)


def open_chains(p: DiamondParams, ik: DiamondIK) -> OpenChains:
    """M_L, M_R, g_L, g_R of the joint-space assembly at the angles of ``ik`` [D] (spec §4.8).

    Left chain: bars 2, 9 (θ2), 3, 7 (θ3), body 8 translating with the left elbow; right chain:
    bars 4 (θ4), 5 (θ5). ``V = g (γ2 sin θ2 + γ3 sin θ3 + γ4 sin θ4 + γ5 sin θ5) + g m6 y + const``.
    """
    L = lumped_inertia(p)
    t2, t3, t4, t5 = (ik.theta[..., k] for k in range(4))
    M_L = _symmetric(np.full_like(t2, L.mu22), L.beta23 * np.cos(t2 - t3), np.full_like(t2, L.mu33))
    M_R = _symmetric(np.full_like(t4, L.mu44), L.beta45 * np.cos(t4 - t5), np.full_like(t4, L.mu55))
    g_L = p.g * np.stack((L.gam2 * np.cos(t2), L.gam3 * np.cos(t3)), -1)
    g_R = p.g * np.stack((L.gam4 * np.cos(t4), L.gam5 * np.cos(t5)), -1)
    return OpenChains(M_L, M_R, g_L, g_R)


def _project(N: F64, M: F64) -> F64:
    """Nᵀ M N for stacked 2×2 matrices."""
    out: F64 = np.einsum('...ki,...kl,...lj->...ij', N, M, N)
    return out


def _project_vec(N: F64, f: F64) -> F64:
    """Nᵀ f for stacked 2×2 N and 2-vectors f."""
    out: F64 = np.einsum('...ki,...k->...i', N, f)
    return out


def _mass_matrix(p: DiamondParams, ik: DiamondIK, chains: OpenChains) -> F64:
    """D = N3ᵀ M_L N3 + N5ᵀ M_R N5 + (m6 + m_p) I₂, symmetrised exactly
    (docs/decisions/diamond-dynamics-joint-space-assembly.md)."""
    D = _project(ik.N3, chains.M_L) + _project(ik.N5, chains.M_R) + lumped_inertia(p).m6t * np.eye(2)
    return 0.5 * (D + transpose(D))


def _gravity(p: DiamondParams, ik: DiamondIK, chains: OpenChains) -> F64:
    """G = N3ᵀ g_L + N5ᵀ g_R + [0, g (m6 + m_p)]."""
    end_effector = np.array([0.0, p.g * lumped_inertia(p).m6t])
    G: F64 = _project_vec(ik.N3, chains.g_L) + _project_vec(ik.N5, chains.g_R) + end_effector
    return G


def _velocity_term(p: DiamondParams, ik: DiamondIK, chains: OpenChains, qd: F64) -> F64:
    """K q̇ = N3ᵀ (M_L α_L + h_L) + N5ᵀ (M_R α_R + h_R) (docs/decisions/diamond-dynamics-joint-space-assembly.md), exact.

    α_L, α_R: the bar accelerations at q̈ = 0 (the compact form of (T3.37)–(T3.49)); h the open
    chains' centrifugal terms ``h_L = β23 sin(θ2 − θ3) [ω3², −ω2²]``, ``h_R = β45 sin(θ4 − θ5) [ω5², −ω4²]``.
    """
    L = lumped_inertia(p)
    omega = ik_velocity(p, ik, qd)
    alpha = ik_acceleration(p, ik, omega, np.zeros_like(qd))
    t2, t3, t4, t5 = (ik.theta[..., k] for k in range(4))
    w2, w3, w4, w5 = (omega[..., k] for k in range(4))
    h_L = (L.beta23 * np.sin(t2 - t3))[..., None] * np.stack((w3**2, -(w2**2)), -1)
    h_R = (L.beta45 * np.sin(t4 - t5))[..., None] * np.stack((w5**2, -(w4**2)), -1)
    f_L = np.einsum('...ij,...j->...i', chains.M_L, alpha[..., 0:2]) + h_L
    f_R = np.einsum('...ij,...j->...i', chains.M_R, alpha[..., 2:4]) + h_R
    return _project_vec(ik.N3, f_L) + _project_vec(ik.N5, f_R)


# ---------------------------------------------------------------------------------------------
# public API
# ---------------------------------------------------------------------------------------------
def mass_matrix(p: DiamondParams, q: F64) -> F64:
    """Generalized mass matrix D(q) ((T4.147), by the joint-space assembly [D]).

    ``D = N3ᵀ M_L N3 + N5ᵀ M_R N5 + (m6 + m_p) I₂ = Σ_i (m_i Jv_iᵀ Jv_i + I_Gi n_i n_iᵀ)``,
    symmetric positive definite away from singularities.

    Args:
        p: robot description.
        q: tool point(s) [m], (..., 2).

    Returns:
        D [kg], (..., 2, 2).

    Raises:
        ShapeError: q not (..., 2) or not finite.
        UnreachableError: q outside the workspace (from :func:`ik_position`).
        SingularityError: exactly at a type I singularity (N3 or N5 unbounded).
    """
    ik = ik_position(p, q)
    D = _mass_matrix(p, ik, open_chains(p, ik))
    check_finite_result(D, 'mass_matrix', ik)
    return D


def velocity_term(p: DiamondParams, q: F64, qd: F64) -> F64:
    """Velocity vector K(q, q̇) q̇ = Ḋ q̇ − ½ ∂(q̇ᵀ D q̇)/∂q = Σ_i (K_i − K̄_i) q̇ ((T4.148) [C]).

    Exact (chain rule through the compact acceleration formula, no finite differences).

    Args:
        p: robot description.
        q, qd: tool point(s) [m] and velocity [m/s], (..., 2), broadcastable.

    Returns:
        K q̇ [N], (..., 2).

    Raises:
        ShapeError, UnreachableError, SingularityError: as :func:`mass_matrix`.
    """
    q, qd = broadcast((vec2(q, 'q'), 'q'), (vec2(qd, 'qd'), 'qd'))
    ik = ik_position(p, q)
    K = _velocity_term(p, ik, open_chains(p, ik), qd)
    check_finite_result(K, 'velocity_term', ik)
    return K


def gravity(p: DiamondParams, q: F64) -> F64:
    """Gravity vector G(q) = ∂V/∂q, V = g Σ_i m_i y_Gi (thesis (T4.7), docs/decisions/diamond-dynamics-model.md [C]).

    ``G = N3ᵀ g_L + N5ᵀ g_R + [0, g (m6 + m_p)]``, g_L = g [γ2 cos θ2, γ3 cos θ3],
    g_R = g [γ4 cos θ4, γ5 cos θ5].

    Args:
        p: robot description.
        q: tool point(s) [m], (..., 2).

    Returns:
        G [N], (..., 2).

    Raises:
        ShapeError, UnreachableError, SingularityError: as :func:`mass_matrix`.
    """
    ik = ik_position(p, q)
    G = _gravity(p, ik, open_chains(p, ik))
    check_finite_result(G, 'gravity', ik)
    return G


def actuated_jacobian(p: DiamondParams, q: F64) -> F64:
    """J24 = [b2ᵀ; b4ᵀ] = ∂(θ2, θ4)/∂(x, y) (thesis (T4.142)), (..., 2, 2) [1/m].

    Raises:
        ShapeError, UnreachableError: as :func:`ik_position`.
    """
    return ik_position(p, q).J24


def dynamics_terms(p: DiamondParams, q: F64, qd: F64, qdd: F64, F_e: F64 | None = None) -> DynamicsTerms:
    """All terms of the model and the torques, τ = J24⁻ᵀ (D q̈ + K q̇ + G − F_e) (thesis §4.5.5).

    This is the thesis's 𝒟 q̈ + 𝒦 q̇ + 𝒢 = τ (T4.149) with 𝒟 = J24⁻ᵀ D, 𝒦 = J24⁻ᵀ K,
    𝒢 = J24⁻ᵀ (G − F_e), signs of G and F_e as corrected in docs/decisions/diamond-dynamics-model.md [C].

    Args:
        p: robot description (options inertia_about, payload_mass, F_e honoured).
        q, qd, qdd: tool point [m], [m/s], [m/s²], (..., 2), broadcastable; time leads, e.g.
            (N, 2); one sample is (2,).
        F_e: external end-effector force [N], base frame, (..., 2); default ``p.F_e``.

    Returns:
        DynamicsTerms(D, Kqd, G, J24, tau) with the broadcast leading shape.

    Raises:
        ShapeError: an argument not (..., 2), not finite, or not broadcastable.
        UnreachableError: q outside the workspace (from :func:`ik_position`).
        SingularityError: D, K q̇ or τ not finite (type I/II singularity, docs/decisions/diamond-singularity-margin.md).
    """
    F = external_force(p, F_e)
    q, qd, qdd = broadcast((vec2(q, 'q'), 'q'), (vec2(qd, 'qd'), 'qd'), (vec2(qdd, 'qdd'), 'qdd'))
    if q.ndim == 1 and F.ndim == 1:  # one sample: the float form (tested equal; None: raise below)
        one = _dynamics_terms_floats(p, q, qd, qdd, F)
        if one is not None:
            return one
    ik = ik_position(p, q)
    chains = open_chains(p, ik)
    D, Kqd, G = _mass_matrix(p, ik, chains), _velocity_term(p, ik, chains, qd), _gravity(p, ik, chains)
    Q = np.einsum('...ij,...j->...i', D, qdd) + Kqd + G - F  # generalized force the actuators supply
    tau, _ = solve_2x2(transpose(ik.J24), Q)  # J24ᵀ τ = Q  (T4.144)
    check_finite_result(tau, 'inverse_dynamics', ik)
    return DynamicsTerms(D, Kqd, G, ik.J24, tau)


def _dynamics_terms_floats(p: DiamondParams, q: F64, qd: F64, qdd: F64, F: F64) -> DynamicsTerms | None:
    """:func:`dynamics_terms` of one sample by :mod:`diamond_ros.core.fast`; None where it is not finite."""
    x, y = float(q[0]), float(q[1])
    ik = fast.ik_floats(p, x, y)
    if ik is None:
        return None
    terms = fast.dynamics_floats(p, ik, float(qd[0]), float(qd[1]))
    tau = fast.inverse_dynamics_floats(ik, terms, float(qdd[0]), float(qdd[1]), float(F[0]), float(F[1]))
    if tau is None:
        return None
    return DynamicsTerms(np.reshape(terms.D, (2, 2)), np.array(terms.Kqd), np.array(terms.G),
                         np.array((ik.N3[:2], ik.N5[:2])), np.array(tau))


def inverse_dynamics(p: DiamondParams, q: F64, qd: F64, qdd: F64, F_e: F64 | None = None) -> F64:
    """Actuator torques τ = (τ2, τ4) = J24⁻ᵀ (D q̈ + K q̇ + G − F_e) (thesis (T4.149)).

    Signs of G and F_e: docs/decisions/diamond-dynamics-model.md.

    Args:
        p: robot description.
        q, qd, qdd: tool point [m], [m/s], [m/s²], (..., 2) (e.g. (N, 2) along time) or (2,).
        F_e: external end-effector force [N], base frame; default ``p.F_e``.

    Returns:
        tau [N·m], (..., 2).

    Raises:
        ShapeError, UnreachableError, SingularityError: as :func:`dynamics_terms`.
    """
    return dynamics_terms(p, q, qd, qdd, F_e).tau


def forward_dynamics(p: DiamondParams, q: F64, qd: F64, tau: F64, F_e: F64 | None = None) -> F64:
    """Tool-point acceleration q̈ = D⁻¹ (J24ᵀ τ + F_e − K q̇ − G) (thesis §5.3.1 step 4, corrected [C]).

    Args:
        p: robot description.
        q, qd: tool point [m], velocity [m/s], (..., 2).
        tau: actuator torques (τ2, τ4) [N·m], (..., 2).
        F_e: external end-effector force [N], base frame; default ``p.F_e``.

    Returns:
        qdd [m/s²], (..., 2).

    Raises:
        ShapeError, UnreachableError, SingularityError: as :func:`dynamics_terms`.
    """
    F = external_force(p, F_e)
    q, qd, tau = broadcast((vec2(q, 'q'), 'q'), (vec2(qd, 'qd'), 'qd'), (vec2(tau, 'tau'), 'tau'))
    if q.ndim == 1 and F.ndim == 1:  # one sample: the float form (tested equal; None: raise below)
        one = fast.forward_dynamics_floats(p, float(q[0]), float(q[1]), float(qd[0]), float(qd[1]), float(tau[0]),
                                           float(tau[1]), F_e=(float(F[0]), float(F[1])))
        if one is not None:
            return np.array(one)
    ik = ik_position(p, q)
    chains = open_chains(p, ik)
    D, Kqd, G = _mass_matrix(p, ik, chains), _velocity_term(p, ik, chains, qd), _gravity(p, ik, chains)
    rhs = np.einsum('...ji,...j->...i', ik.J24, tau) + F - Kqd - G  # J24ᵀ τ + F_e − K q̇ − G
    qdd, _ = solve_2x2(D, rhs)
    check_finite_result(qdd, 'forward_dynamics', ik)
    return qdd


def kinetic_energy(p: DiamondParams, q: F64, qd: F64) -> F64:
    """T = ½ q̇ᵀ D(q) q̇ (thesis (T4.2)–(T4.3)) [J], leading shape of q, qd.

    Raises:
        ShapeError, UnreachableError, SingularityError: as :func:`mass_matrix`.
    """
    q, qd = broadcast((vec2(q, 'q'), 'q'), (vec2(qd, 'qd'), 'qd'))
    D = mass_matrix(p, q)
    T: F64 = 0.5 * np.einsum('...i,...ij,...j->...', qd, D, qd)
    return T


def potential_energy(p: DiamondParams, q: F64) -> F64:
    """V = g Σ_i m_i y_Gi [J] (thesis (T4.7); (T4.4) has the sign flipped [C]), leading shape of q.

    Defined up to a constant: the unspecified auxiliary offsets (R_0, R'_8, R'_G8,
    docs/decisions/diamond-drawing-offsets.md) are taken as zero; the payload sits at the tool point
    (y), the end-effector CG at y + y_p.
    ``∂V/∂q == gravity(p, q)``.

    Raises:
        ShapeError, UnreachableError: as :func:`ik_position`.
    """
    q = vec2(q, 'q')
    L = lumped_inertia(p)
    s = np.sin(ik_position(p, q).theta)
    y = q[..., 1]
    return p.g * (L.gam2 * s[..., 0] + L.gam3 * s[..., 1] + L.gam4 * s[..., 2] + L.gam5 * s[..., 3]
                  + p.m6 * (y + p.yp) + p.payload_mass * y)

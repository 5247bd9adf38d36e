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

import math
from collections.abc import Callable, Sequence
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np

from closed_chain_sim.core.errors import ShapeError, SingularityError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite, check_shape

from .kinematics import DiamondIK, _ik_floats, ik_position
from .params import DiamondParams

__all__ = [
    'DynamicsTerms',
    'LumpedInertia',
    'actuated_jacobian',
    'dynamics_terms',
    'forward_dynamics',
    'forward_dynamics_floats',
    'gravity',
    'inverse_dynamics',
    'kinetic_energy',
    'lumped_inertia',
    'mass_matrix',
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


class LumpedInertia(NamedTuple):
    """Constant lumped coefficients of the joint-space assembly (docs/decisions/diamond-dynamics-joint-space-assembly.md
    [D])."""

    mu22: float  # (m2 + m9) x'G2² + I_G2 + I_G9 + (m3 + m7 + m8) x2²  [kg m²]
    mu33: float  # (m3 + m7) x'G3² + I_G3 + I_G7
    beta23: float  # (m3 + m7) x2 x'G3
    mu44: float  # m4 x'G4² + I_G4 + m5 x4²
    mu55: float  # m5 x'G5² + I_G5
    beta45: float  # m5 x4 x'G5
    gam2: float  # (m2 + m9) x'G2 + (m3 + m7 + m8) x2  [kg m]
    gam3: float  # (m3 + m7) x'G3
    gam4: float  # m4 x'G4 + m5 x4
    gam5: float  # m5 x'G5
    m6t: float  # m6 + payload_mass [kg]


@lru_cache(maxsize=64)
def lumped_inertia(p: DiamondParams) -> LumpedInertia:
    """Lumped coefficients from the Appendix-B table and the options of ``p``.

    ``inertia_about='pivot'`` uses I_G = I_tab − m x'_G² (docs/decisions/diamond-inertia-about.md), ``payload_mass``
    is added to m6 (docs/decisions/diamond-payload-and-external-force.md: a payload held rigidly by the translating end
    effector).
    """
    I = p.centroidal_inertias()
    m2, m3, m4, m5, m7, m8, m9 = p.m2, p.m3, p.m4, p.m5, p.m7, p.m8, p.m9
    return LumpedInertia(
        mu22=(m2 + m9) * p.x2g**2 + I[2] + I[9] + (m3 + m7 + m8) * p.x2**2,
        mu33=(m3 + m7) * p.x3g**2 + I[3] + I[7],
        beta23=(m3 + m7) * p.x2 * p.x3g,
        mu44=m4 * p.x4g**2 + I[4] + m5 * p.x4**2,
        mu55=m5 * p.x5g**2 + I[5],
        beta45=m5 * p.x4 * p.x5g,
        gam2=(m2 + m9) * p.x2g + (m3 + m7 + m8) * p.x2,
        gam3=(m3 + m7) * p.x3g,
        gam4=m4 * p.x4g + m5 * p.x4,
        gam5=m5 * p.x5g,
        m6t=p.m6_total,
    )


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------
def _vec(arr: object, name: str) -> F64:
    a = as_array(arr, name)
    check_shape(a, (2,), name)
    check_finite(a, name)
    return a


def _broadcast(*named: tuple[F64, str]) -> list[F64]:
    if all(a.shape == named[0][0].shape for a, _ in named):
        return [a for a, _ in named]
    try:
        shape = np.broadcast_shapes(*(a.shape for a, _ in named))
    except ValueError:
        shapes = ', '.join(f'{n} {a.shape}' for a, n in named)
        msg = f'cannot broadcast {shapes} to a common (..., 2)'
        raise ShapeError(msg) from None
    return [np.broadcast_to(a, shape) for a, _ in named]


def _check_finite_result(arr: F64, name: str, ik: DiamondIK) -> None:
    bad = ~np.isfinite(arr)
    if np.any(bad):
        index = tuple(int(i) for i in np.argwhere(bad)[0])[: ik.theta.ndim - 1]
        deg = np.degrees(ik.theta[index])
        msg = (f'{name}: not finite at sample {index}: singular configuration (theta = '
               f'{np.array2string(deg, precision=3)} deg; type I/II singularity, '
               f'docs/decisions/diamond-singularity-margin.md)')
        raise SingularityError(msg)


Num = float | F64
"""A component: a Python float for one sample, an array of the leading shape for a batch."""


class _Parts(NamedTuple):
    """Scalar components (each of the leading shape) of D, G and K q̇ (K = 0 when q̇ is not given)."""

    D00: Num
    D01: Num
    D11: Num
    G0: Num
    G1: Num
    K0: Num
    K1: Num
    b2: tuple[Num, Num]  # rows of J24 = [b2ᵀ; b4ᵀ]
    b4: tuple[Num, Num]


def _parts(p: DiamondParams, ik: DiamondIK, qd: F64 | None) -> _Parts:
    """The joint-space assembly (docs/decisions/diamond-dynamics-joint-space-assembly.md) at the sample(s) of ``ik``
    (:func:`_assemble`)."""
    if ik.theta.ndim == 1:  # one sample: Python floats (0-d array arithmetic costs ~10x more)
        return _assemble(p, ik.theta.tolist(), ik.N3.ravel().tolist(), ik.N5.ravel().tolist(),
                         None if qd is None else qd.tolist(), math.cos, math.sin)
    return _assemble(p, [ik.theta[..., k] for k in range(4)], [ik.N3[..., i, j] for i in (0, 1) for j in (0, 1)],
                     [ik.N5[..., i, j] for i in (0, 1) for j in (0, 1)],
                     None if qd is None else [qd[..., 0], qd[..., 1]], np.cos, np.sin)


def _assemble(p: DiamondParams, th: Sequence[Num], N3f: Sequence[Num], N5f: Sequence[Num],
              qdv: Sequence[Num] | None, cos: Callable[[Any], Any], sin: Callable[[Any], Any]) -> _Parts:
    """The joint-space assembly (docs/decisions/diamond-dynamics-joint-space-assembly.md), written out component-wise.

    Inputs: the angles θ2..θ5, N3 and N5 row-major and q̇ (None: K q̇ = 0) as components, Python
    floats with ``math.cos``/``math.sin`` for one sample or arrays with ``np.cos``/``np.sin``.
    Per loop (left: a, b = θ2, θ3; right: θ4, θ5) with rows b = N[0, :], n = N[1, :] of N3 (N5):

    * ``D = μ_a b bᵀ + β cos(θa − θb) (b nᵀ + n bᵀ) + μ_b n nᵀ``  (= Nᵀ M_L N, exactly symmetric),
    * ``G = g γ_a cos θa b + g γ_b cos θb n``  (= Nᵀ g_L),
    * ``K q̇ = f_a b + f_b n``, ``f = M_L α_v + h_L``: α_v = N (ℓa e(θa) ω_a² + ℓb e(θb) ω_b²) are
      the bar accelerations at q̈ = 0 (compact form of (T3.37)–(T3.49)) and
      ``h_L = β sin(θa − θb) [ω_b², −ω_a²]`` the open-chain centrifugal terms; exact, no differences;

    plus (m6 + m_p) I₂ in D and g (m6 + m_p) in G_y for the translating end effector.
    Spelled out instead of stacked 2×2 products: a single sample costs a few dozen scalar
    operations rather than tens of small-array calls (bench/bench_diamond_dynamics.py).
    """
    L = lumped_inertia(p)
    c = [cos(t) for t in th]
    s = [sin(t) for t in th]
    D00: Num = 0.0
    D01: Num = 0.0
    D11: Num = 0.0
    G0: Num = 0.0
    G1: Num = 0.0
    K0: Num = 0.0
    K1: Num = 0.0
    sides = ((N3f, 0, 1, L.mu22, L.mu33, L.beta23, L.gam2, L.gam3, p.x2, p.x3),
             (N5f, 2, 3, L.mu44, L.mu55, L.beta45, L.gam4, L.gam5, p.x4, p.x5))
    for (b0, b1, n0, n1), ia, ib, mua, mub, beta, gama, gamb, la, lb in sides:
        dab = th[ia] - th[ib]
        bc = beta * cos(dab)
        D00 = D00 + mua * b0 * b0 + 2.0 * bc * b0 * n0 + mub * n0 * n0
        D01 = D01 + mua * b0 * b1 + bc * (b0 * n1 + n0 * b1) + mub * n0 * n1
        D11 = D11 + mua * b1 * b1 + 2.0 * bc * b1 * n1 + mub * n1 * n1
        ga, gb = p.g * gama * c[ia], p.g * gamb * c[ib]
        G0 = G0 + ga * b0 + gb * n0
        G1 = G1 + ga * b1 + gb * n1
        if qdv is not None:
            wa = b0 * qdv[0] + b1 * qdv[1]  # ω_a = bᵀ q̇
            wb = n0 * qdv[0] + n1 * qdv[1]  # ω_b = nᵀ q̇
            wa2, wb2 = wa * wa, wb * wb
            c0 = la * c[ia] * wa2 + lb * c[ib] * wb2
            c1 = la * s[ia] * wa2 + lb * s[ib] * wb2
            aa, ab = b0 * c0 + b1 * c1, n0 * c0 + n1 * c1  # α_v = N c
            bs = beta * sin(dab)
            fa = mua * aa + bc * ab + bs * wb2
            fb = bc * aa + mub * ab - bs * wa2
            K0 = K0 + fa * b0 + fb * n0
            K1 = K1 + fa * b1 + fb * n1
    D00 = D00 + L.m6t
    D11 = D11 + L.m6t
    G1 = G1 + p.g * L.m6t
    b2, b4 = (N3f[0], N3f[1]), (N5f[0], N5f[1])
    return _Parts(D00, D01, D11, G0, G1, K0, K1, b2, b4)


def _split(a: F64) -> tuple[Num, Num]:
    """Components of a (..., 2) array; Python floats for a single (2,) vector."""
    if a.ndim == 1:
        return float(a[0]), float(a[1])
    return a[..., 0], a[..., 1]


def _pair(a: Num, b: Num) -> F64:
    """(..., 2) from two components (np.array for floats: cheaper than np.stack)."""
    if isinstance(a, float) and isinstance(b, float):
        return np.array((a, b))
    return np.stack((a, b), -1)


def _mat(D00: Num, D01: Num, D11: Num) -> F64:
    if isinstance(D00, float):
        return np.array(((D00, D01), (D01, D11)))
    return np.stack((np.stack((D00, D01), -1), np.stack((D01, D11), -1)), -2)


def _solve2(A: F64, b: F64) -> tuple[F64, F64]:
    """Solve A x = b for stacked 2×2 A by Cramer's rule; also return det A (used by dynamics_thesis)."""
    det = A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]
    with np.errstate(divide='ignore', invalid='ignore'):
        x0 = (A[..., 1, 1] * b[..., 0] - A[..., 0, 1] * b[..., 1]) / det
        x1 = (A[..., 0, 0] * b[..., 1] - A[..., 1, 0] * b[..., 0]) / det
    return np.stack((x0, x1), -1), det


def _F_e(p: DiamondParams, F_e: object) -> F64:
    return np.asarray(p.F_e, dtype=np.float64) if F_e is None else _vec(F_e, 'F_e')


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
    t = _parts(p, ik, None)
    D = _mat(t.D00, t.D01, t.D11)
    _check_finite_result(D, 'mass_matrix', ik)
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
    q, qd = _broadcast((_vec(q, 'q'), 'q'), (_vec(qd, 'qd'), 'qd'))
    ik = ik_position(p, q)
    t = _parts(p, ik, qd)
    K = _pair(t.K0, t.K1)
    _check_finite_result(K, 'velocity_term', ik)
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
    t = _parts(p, ik, None)
    G = _pair(t.G0, t.G1)
    _check_finite_result(G, 'gravity', ik)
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
    t, ik, tau = _tau(p, q, qd, qdd, F_e)
    return DynamicsTerms(_mat(t.D00, t.D01, t.D11), _pair(t.K0, t.K1), _pair(t.G0, t.G1), ik.J24, tau)


def _tau(p: DiamondParams, q: F64, qd: F64, qdd: F64, F_e: F64 | None) -> tuple[_Parts, DiamondIK, F64]:
    F = _F_e(p, F_e)
    q, qd, qdd = _broadcast((_vec(q, 'q'), 'q'), (_vec(qd, 'qd'), 'qd'), (_vec(qdd, 'qdd'), 'qdd'))
    ik = ik_position(p, q)
    t = _parts(p, ik, qd)
    (x, y), (F0, F1) = _split(qdd), _split(F)
    Q0 = t.D00 * x + t.D01 * y + t.K0 + t.G0 - F0
    Q1 = t.D01 * x + t.D11 * y + t.K1 + t.G1 - F1
    (b0, b1), (c0, c1) = t.b2, t.b4  # J24ᵀ = [[b0, c0], [b1, c1]]
    with np.errstate(divide='ignore', invalid='ignore'):
        det = b0 * c1 - c0 * b1
        tau = _pair((c1 * Q0 - c0 * Q1) / det, (b0 * Q1 - b1 * Q0) / det)
    _check_finite_result(tau, 'inverse_dynamics', ik)
    return t, ik, tau


def inverse_dynamics(p: DiamondParams, q: F64, qd: F64, qdd: F64, F_e: F64 | None = None) -> F64:
    """Actuator torques τ = (τ2, τ4) = J24⁻ᵀ (D q̈ + K q̇ + G − F_e) (thesis (T4.149), signs of
    docs/decisions/diamond-dynamics-model.md).

    Args:
        p: robot description.
        q, qd, qdd: tool point [m], [m/s], [m/s²], (..., 2) (e.g. (N, 2) along time) or (2,).
        F_e: external end-effector force [N], base frame; default ``p.F_e``.

    Returns:
        tau [N·m], (..., 2).

    Raises:
        ShapeError, UnreachableError, SingularityError: as :func:`dynamics_terms`.
    """
    return _tau(p, q, qd, qdd, F_e)[2]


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
    F = _F_e(p, F_e)
    q, qd, tau = _broadcast((_vec(q, 'q'), 'q'), (_vec(qd, 'qd'), 'qd'), (_vec(tau, 'tau'), 'tau'))
    ik = ik_position(p, q)
    with np.errstate(divide='ignore', invalid='ignore'):
        qdd = _pair(*_accelerations(_parts(p, ik, qd), _split(tau), _split(F)))
    _check_finite_result(qdd, 'forward_dynamics', ik)
    return qdd


def _accelerations(t: _Parts, tau: tuple[Num, Num], F: tuple[Num, Num]) -> tuple[Num, Num]:
    """q̈ = D⁻¹ (J24ᵀ τ + F_e − K q̇ − G) by Cramer's rule, component-wise (floats or arrays)."""
    (b0, b1), (c0, c1) = t.b2, t.b4
    (t2, t4), (F0, F1) = tau, F
    r0 = b0 * t2 + c0 * t4 + F0 - t.K0 - t.G0  # J24ᵀ τ + F_e − K q̇ − G
    r1 = b1 * t2 + c1 * t4 + F1 - t.K1 - t.G1
    det = t.D00 * t.D11 - t.D01 * t.D01
    return (t.D11 * r0 - t.D01 * r1) / det, (t.D00 * r1 - t.D01 * r0) / det


def forward_dynamics_floats(p: DiamondParams, x: float, y: float, xd: float, yd: float, tau2: float,
                            tau4: float) -> tuple[float, float] | None:
    """:func:`forward_dynamics` of one sample on Python floats, unchecked: the plant integrator's
    right-hand side, evaluated at every Runge–Kutta stage (:func:`diamond_ros.core.simulate.step`).

    The same operations as :func:`forward_dynamics` on a (2,) sample (:func:`_assemble`,
    :func:`_accelerations`), so the same bits (tested), without the argument checks and the small
    numpy arrays, which cost ~3/4 of a single-sample call (bench/bench_diamond_plant.py). The
    caller passes finite floats; ``F_e`` is ``p.F_e``.

    Returns:
        (ẍ, ÿ) [m/s²], or None outside the workspace or where q̈ is not finite (a singularity).
    """
    ik = _ik_floats(p, x, y)
    if ik is None:
        return None
    try:
        qdd = _accelerations(_assemble(p, ik.theta, ik.N3, ik.N5, (xd, yd), math.cos, math.sin), (tau2, tau4),
                             (float(p.F_e[0]), float(p.F_e[1])))
    except ZeroDivisionError:
        return None
    if not (math.isfinite(qdd[0]) and math.isfinite(qdd[1])):
        return None
    return float(qdd[0]), float(qdd[1])


def kinetic_energy(p: DiamondParams, q: F64, qd: F64) -> F64:
    """T = ½ q̇ᵀ D(q) q̇ (thesis (T4.2)–(T4.3)) [J], leading shape of q, qd.

    Raises:
        ShapeError, UnreachableError, SingularityError: as :func:`mass_matrix`.
    """
    q, qd = _broadcast((_vec(q, 'q'), 'q'), (_vec(qd, 'qd'), 'qd'))
    D = mass_matrix(p, q)
    T: F64 = 0.5 * np.einsum('...i,...ij,...j->...', qd, D, qd)
    return T


def potential_energy(p: DiamondParams, q: F64) -> F64:
    """V = g Σ_i m_i y_Gi [J] (thesis (T4.7); (T4.4) has the sign flipped [C]), leading shape of q.

    Defined up to a constant: the unspecified auxiliary offsets (R_0, R'_8, R'_G8,
    docs/decisions/diamond-drawing-offsets.md) are
    taken as zero; the payload sits at the tool point (y), the end-effector CG at y + y_p.
    ``∂V/∂q == gravity(p, q)``.

    Raises:
        ShapeError, UnreachableError: as :func:`ik_position`.
    """
    q = _vec(q, 'q')
    L = lumped_inertia(p)
    s = np.sin(ik_position(p, q).theta)
    y = q[..., 1]
    return p.g * (L.gam2 * s[..., 0] + L.gam3 * s[..., 1] + L.gam4 * s[..., 2] + L.gam5 * s[..., 3]
                  + p.m6 * (y + p.yp) + p.payload_mass * y)


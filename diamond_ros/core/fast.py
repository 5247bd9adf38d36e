"""One sample of the IK and the dynamics on Python floats: the fast path of the nodes and the plant step.

The diamond graph misses its real-time goal (docs/decisions/speed-graph-goals.md;
``bench/bench_graph.py``). Its nodes call the IK and the dynamics on one sample per tick,
and the plant step evaluates the forward dynamics at every Runge–Kutta stage (~14 a tick); on one
sample the readable numpy forms cost 5–15× more (numpy's per-call overhead on (2,) arrays:
``bench/bench_diamond_plant.py`` prints both side by side). These functions compute the same
equations as the readable modules for one point, component by component, without argument checks
(the caller passes finite floats), and are tested equal to them (``test/diamond/test_fast.py``).
The public functions of :mod:`~diamond_ros.core.ik` and :mod:`~diamond_ros.core.dynamics` take
this path for a single (2,) sample and fall back to the readable one (which raises the error)
where it returns None.

* :func:`ik_floats` — :func:`~diamond_ros.core.ik.ik_position` ((T3.6)–(T3.24), (TA.1), (T4.35)).
* :func:`dynamics_floats`, :func:`forward_dynamics_floats` — :func:`~diamond_ros.core.dynamics.dynamics_terms`
  and :func:`~diamond_ros.core.dynamics.forward_dynamics` (the joint-space assembly of
  docs/decisions/diamond-dynamics-joint-space-assembly.md, Cramer's rule for the 2×2 solves).
* :func:`margin_floats` — :func:`~diamond_ros.core.ik.reach_slack` and
  :func:`~diamond_ros.core.fk.singularity_margins` of one point (the plant's stop test).

# code        meaning                                              unit
# th          θ2, θ3, θ4, θ5                                       rad
# N3, N5      J23⁻¹, J45⁻¹ row-major (b, n rows: ω_a = bᵀq̇, ω_b = nᵀq̇)  1/m
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.trig import RATIO_TOL

from .lumped import LumpedInertia, lumped_inertia
from .params import DiamondParams

__all__ = ['DynamicsFloats', 'IKFloats', 'dynamics_floats', 'forward_dynamics_floats', 'ik_floats',
           'inverse_dynamics_floats', 'margin_floats']

Quad = tuple[float, float, float, float]


class IKFloats(NamedTuple):
    """One sample of :class:`~diamond_ros.core.ik.DiamondIK` as Python floats (matrices row-major)."""

    theta: Quad
    J23: Quad
    J45: Quad
    N3: Quad
    N5: Quad


class DynamicsFloats(NamedTuple):
    """D (row-major), K q̇ and G of one sample as floats (as in :class:`~diamond_ros.core.dynamics.DynamicsTerms`)."""

    D: Quad
    Kqd: tuple[float, float]
    G: tuple[float, float]


def ik_floats(p: DiamondParams, x: float, y: float) -> IKFloats | None:
    """θ2..θ5, N3 and N5 of one tool point (x, y); None when it is not strictly reachable.

    θ_k = atan2(B, A) + sign_k arccos(−C/√(A² + B²)) wrapped to (−π, π]; N = J⁻¹ by the closed
    form ``N3 = [[x3 c3, x3 s3], [−x2 c2, −x2 s2]] / (x2 x3 sin(θ3 − θ2))`` (likewise N5).
    """
    uL, uR, v = x + p.x1 - p.x6, x - p.x1 + p.x6, y + p.y6 + p.yp
    eqs = ((p.x2, p.x3, uL), (p.x3, p.x2, uL), (p.x4, p.x5, uR), (p.x5, p.x4, uR))
    th = []
    for (a, b, u), sign in zip(eqs, p.branch, strict=True):
        A, B, C = -2.0 * a * u, -2.0 * a * v, a * a - b * b + u * u + v * v
        h = math.hypot(A, B)
        if not h > 0.0:
            return None
        ratio = -C / h
        if not abs(ratio) <= 1.0 + RATIO_TOL:
            return None
        t = math.atan2(B, A) + sign * math.acos(min(1.0, max(-1.0, ratio)))
        th.append(math.pi - (math.pi - t) % (2.0 * math.pi))  # wrap to (−π, π]
    t2, t3, t4, t5 = th
    l2s, l2c, l3s, l3c = p.x2 * math.sin(t2), p.x2 * math.cos(t2), p.x3 * math.sin(t3), p.x3 * math.cos(t3)
    l4s, l4c, l5s, l5c = p.x4 * math.sin(t4), p.x4 * math.cos(t4), p.x5 * math.sin(t5), p.x5 * math.cos(t5)
    detL, detR = l2c * l3s - l2s * l3c, l4c * l5s - l4s * l5c  # x2 x3 Δ_L, x4 x5 Δ_R
    if detL == 0.0 or detR == 0.0:
        return None
    return IKFloats((t2, t3, t4, t5), (-l2s, -l3s, l2c, l3c), (-l4s, -l5s, l4c, l5c),
                    (l3c / detL, l3s / detL, -l2c / detL, -l2s / detL),
                    (l5c / detR, l5s / detR, -l4c / detR, -l4s / detR))


def dynamics_floats(p: DiamondParams, ik: IKFloats, xd: float, yd: float,
                    L: LumpedInertia | None = None) -> DynamicsFloats:
    """D, K q̇ and G of one sample from its IK, by the joint-space assembly written out.

    Per loop (left: a, b = θ2, θ3, rows b, n of N3; right: θ4, θ5 of N5):
    ``D += μa b bᵀ + β cos(θa − θb)(b nᵀ + n bᵀ) + μb n nᵀ``, ``G += g γa cos θa b + g γb cos θb n``,
    ``K q̇ += fa b + fb n`` with ``f = M α_v + h``, α_v = N (ℓa e(θa) ωa² + ℓb e(θb) ωb²) and
    ``h = β sin(θa − θb) [ωb², −ωa²]``; then (m6 + m_p) I₂ in D and g (m6 + m_p) in G_y.
    ``L``: ``lumped_inertia(p)``, when the caller has it (a loop over stages need not look it up each time).
    """
    L = lumped_inertia(p) if L is None else L
    th = ik.theta
    c = [math.cos(t) for t in th]
    s = [math.sin(t) for t in th]
    D00 = D01 = D11 = G0 = G1 = K0 = K1 = 0.0
    sides = ((ik.N3, 0, 1, L.mu22, L.mu33, L.beta23, L.gam2, L.gam3, p.x2, p.x3),
             (ik.N5, 2, 3, L.mu44, L.mu55, L.beta45, L.gam4, L.gam5, p.x4, p.x5))
    for (b0, b1, n0, n1), ia, ib, mua, mub, beta, gama, gamb, la, lb in sides:
        bc = beta * math.cos(th[ia] - th[ib])
        D00 += mua * b0 * b0 + 2.0 * bc * b0 * n0 + mub * n0 * n0
        D01 += mua * b0 * b1 + bc * (b0 * n1 + n0 * b1) + mub * n0 * n1
        D11 += mua * b1 * b1 + 2.0 * bc * b1 * n1 + mub * n1 * n1
        ga, gb = p.g * gama * c[ia], p.g * gamb * c[ib]
        G0 += ga * b0 + gb * n0
        G1 += ga * b1 + gb * n1
        wa, wb = b0 * xd + b1 * yd, n0 * xd + n1 * yd  # ω_a = bᵀ q̇, ω_b = nᵀ q̇
        wa2, wb2 = wa * wa, wb * wb
        c0 = la * c[ia] * wa2 + lb * c[ib] * wb2
        c1 = la * s[ia] * wa2 + lb * s[ib] * wb2
        aa, ab = b0 * c0 + b1 * c1, n0 * c0 + n1 * c1  # α_v = N c
        bs = beta * math.sin(th[ia] - th[ib])
        fa = mua * aa + bc * ab + bs * wb2
        fb = bc * aa + mub * ab - bs * wa2
        K0 += fa * b0 + fb * n0
        K1 += fa * b1 + fb * n1
    D00 += L.m6t
    D11 += L.m6t
    G1 += p.g * L.m6t
    return DynamicsFloats((D00, D01, D01, D11), (K0, K1), (G0, G1))


def inverse_dynamics_floats(ik: IKFloats, terms: DynamicsFloats, xdd: float, ydd: float, Fx: float,
                            Fy: float) -> tuple[float, float] | None:
    """τ = J24⁻ᵀ (D q̈ + K q̇ + G − F_e) of one sample from its IK and terms; None where not finite."""
    (D00, D01, _, D11), (K0, K1), (G0, G1) = terms
    Q0 = D00 * xdd + D01 * ydd + K0 + G0 - Fx
    Q1 = D01 * xdd + D11 * ydd + K1 + G1 - Fy
    (b0, b1), (c0, c1) = ik.N3[:2], ik.N5[:2]  # J24ᵀ = [[b0, c0], [b1, c1]]
    det = b0 * c1 - c0 * b1
    if det == 0.0:
        return None
    tau2, tau4 = (c1 * Q0 - c0 * Q1) / det, (b0 * Q1 - b1 * Q0) / det
    if not (math.isfinite(tau2) and math.isfinite(tau4)):
        return None
    return tau2, tau4


def forward_dynamics_floats(p: DiamondParams, x: float, y: float, xd: float, yd: float, tau2: float,
                            tau4: float, F_e: tuple[float, float] | None = None,
                            L: LumpedInertia | None = None) -> tuple[float, float] | None:
    """q̈ = D⁻¹ (J24ᵀ τ + F_e − K q̇ − G) of one sample; None outside the workspace or at a singularity.

    ``F_e`` defaults to ``p.F_e``; J24 = [b2ᵀ; b4ᵀ], the first rows of N3 and N5.
    """
    Fx, Fy = p.F_e if F_e is None else F_e
    ik = ik_floats(p, x, y)
    if ik is None:
        return None
    (D00, D01, _, D11), (K0, K1), (G0, G1) = dynamics_floats(p, ik, xd, yd, L)
    (b0, b1), (c0, c1) = ik.N3[:2], ik.N5[:2]
    r0 = b0 * tau2 + c0 * tau4 + Fx - K0 - G0
    r1 = b1 * tau2 + c1 * tau4 + Fy - K1 - G1
    det = D00 * D11 - D01 * D01
    if det == 0.0:
        return None
    xdd, ydd = (D11 * r0 - D01 * r1) / det, (D00 * r1 - D01 * r0) / det
    if not (math.isfinite(xdd) and math.isfinite(ydd)):
        return None
    return xdd, ydd


def margin_floats(p: DiamondParams, x: float, y: float) -> float:
    """min(type I, type II) singularity margin of one point; the (negative) reach slack outside.

    ``np.hypot`` for the reach distances keeps every value equal to :func:`reach_slack`'s.
    """
    uL, uR, v = x + p.x1 - p.x6, x - p.x1 + p.x6, y + p.y6 + p.yp
    dL, dR = float(np.hypot(uL, v)), float(np.hypot(uR, v))
    (loL, hiL), (loR, hiR) = p.reach_left, p.reach_right
    slack = min(dL - loL, hiL - dL, dR - loR, hiR - dR)
    if slack <= 0.0:
        return slack
    ik = ik_floats(p, x, y)
    if ik is None:  # strictly reachable but det J23 or det J45 = 0: on a type I singularity
        return 0.0
    t2, t3, t4, t5 = ik.theta
    return min(abs(math.sin(t3 - t2)), abs(math.sin(t5 - t4)), abs(math.sin(t5 - t3)))

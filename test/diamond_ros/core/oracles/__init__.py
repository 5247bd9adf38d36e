"""Independent oracles for the diamond dynamics (test dependencies, never imported by the library).

Each oracle computes the actuator torques τ = (τ2, τ4) from the body geometry alone, by a route
that shares no code with ``diamond_ros.core.dynamics``:

* :mod:`.pinocchio_diamond`: open tree + RNEA + closure-Jacobian projection (Pinocchio 4.1).
* :mod:`.mujoco_diamond`: MJCF with ``<connect site1= site2=>`` loops, ``mj_inverse`` with the
  constraints disabled, projection with ``mj_jacSite`` (MuJoCo 4.0).
* :mod:`.sympy_diamond`: symbolic Lagrangian in the redundant coordinates (θ2, θ3, θ4, θ5, x, y)
  with the two loop equations as constraints and Lagrange multipliers (sympy 1.14).

This module holds what they share: an independent closed-chain kinematics (geometric circle
intersection, not the (T3.6)–(T3.24) A/B/C form of the library), the cosmetic auxiliary geometry
(x0, x8, bar-8 CG; docs/decisions/diamond-drawing-offsets.md: they do not change the dynamics) and a flat-parallelogram
distance.

# code      thesis     meaning                                         unit  shape
# th        θ2..θ5     absolute bar angles                             rad   (N, 4)
# om        ω2..ω5     angular rates                                   rad/s (N, 4)
# al        α2..α5     angular accelerations                           rad/s² (N, 4)
# R0        R_0        base pivot of bar 9 relative to O2, (T4.21)     m     (2,)
# R8p       R'_8       bar-7 pivot on bar 8 relative to E_L, (T4.19)   m     (2,)
# RG8p      R'_G8      bar-8 CG relative to E_L (unspecified [A])       m     (2,)
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]

BETA0 = math.radians(141.68)  # β0 [T] (T4.19)
X0 = 0.03  # |R_0| [A] docs/decisions/diamond-drawing-offsets.md (cosmetic)
X8 = 0.02  # |R'_8| [A] docs/decisions/diamond-drawing-offsets.md (cosmetic)
RG8P = (0.004, -0.007)  # bar-8 CG offset from E_L [A]; deliberately non-zero: it must drop out


def aux_vectors() -> tuple[F64, F64, F64]:
    """R_0, R'_8 (β0 + β8 = 270°) and R'_G8 as 2-vectors [m]."""
    R0 = X0 * np.array([math.cos(BETA0), math.sin(BETA0)])
    R8p = np.array([0.0, -X8])
    return R0, R8p, np.array(RG8P)


class ChainState(NamedTuple):
    """Closed-chain joint state from the tool point (oracle-side kinematics)."""

    th: F64  # (N, 4) θ2, θ3, θ4, θ5 [rad]
    om: F64  # (N, 4) [rad/s]
    al: F64  # (N, 4) [rad/s²]


def _elbow(O: F64, P: F64, l1: float, l2: float, side: float) -> F64:
    """Intersection of circle (O, l1) and circle (P, l2); ``side`` picks the elbow (+1 = left of O→P)."""
    d = P - O
    dist = np.hypot(d[:, 0], d[:, 1])
    a = (l1**2 - l2**2 + dist**2) / (2.0 * dist)
    h2 = l1**2 - a**2
    if np.any(h2 < 0.0):
        msg = 'oracle kinematics: target out of reach'
        raise ValueError(msg)
    h = np.sqrt(h2)
    u = d / dist[:, None]
    u_perp = np.stack([-u[:, 1], u[:, 0]], axis=-1)
    return O + a[:, None] * u + side * h[:, None] * u_perp


def chain_state(p: Any, q: F64, qd: F64, qdd: F64) -> ChainState:
    """θ, ω, α of bars 2..5 for tool-point samples ``q, qd, qdd`` (N, 2), diamond assembly mode.

    Positions by circle intersection; rates and accelerations by solving the differentiated loop
    equations ``x_a e⊥(θa) ω_a + x_b e⊥(θb) ω_b = q̇`` (and the second derivative) with
    ``np.linalg.solve``.
    """
    if tuple(p.branch) != (1, -1, -1, 1):
        msg = 'oracles implement the diamond mode (+1, -1, -1, +1) only'
        raise NotImplementedError(msg)
    q, qd, qdd = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (q, qd, qdd))
    n = q.shape[0]
    P3 = np.stack([q[:, 0] - p.x6, q[:, 1] + p.y6 + p.yp], axis=-1)
    P5 = P3 + np.array([2.0 * p.x6, 0.0])
    O2 = np.broadcast_to(np.array([-p.x1, 0.0]), (n, 2))
    O4 = np.broadcast_to(np.array([p.x1, 0.0]), (n, 2))
    EL = _elbow(O2, P3, p.x2, p.x3, -1.0)  # left elbow: clockwise of O2→P3 (outboard, hanging robot)
    ER = _elbow(O4, P5, p.x4, p.x5, +1.0)
    ang = lambda v: np.arctan2(v[:, 1], v[:, 0])  # noqa: E731
    th = np.stack([ang(EL - O2), ang(P3 - EL), ang(ER - O4), ang(P5 - ER)], axis=-1)
    om = np.empty((n, 4))
    al = np.empty((n, 4))
    lengths = ((p.x2, p.x3), (p.x4, p.x5))
    for side, (la, lb) in enumerate(lengths):
        ta, tb = th[:, 2 * side], th[:, 2 * side + 1]
        ea = np.stack([np.cos(ta), np.sin(ta)], -1)
        eb = np.stack([np.cos(tb), np.sin(tb)], -1)
        A = np.stack([la * np.stack([-ea[:, 1], ea[:, 0]], -1), lb * np.stack([-eb[:, 1], eb[:, 0]], -1)], -1)
        w = np.linalg.solve(A, qd[..., None])[..., 0]
        rhs = qdd + la * ea * w[:, :1] ** 2 + lb * eb * w[:, 1:] ** 2
        om[:, 2 * side:2 * side + 2] = w
        al[:, 2 * side:2 * side + 2] = np.linalg.solve(A, rhs[..., None])[..., 0]
    return ChainState(th, om, al)


def flat_distance(th: F64) -> F64:
    """Angular distance [rad] to the nearest flat-parallelogram configuration (environment.md).

    Parallelogram 1 is flat when bar 2 is parallel to R_0 (θ2 ≡ β0 mod π); parallelogram 2 when
    bar 3 is parallel to R'_8 (θ3 ≡ −90° mod π).
    """
    d1 = np.abs(np.angle(np.exp(2j * (th[..., 0] - BETA0)))) / 2.0
    d2 = np.abs(np.angle(np.exp(2j * (th[..., 1] + math.pi / 2)))) / 2.0
    return np.minimum(d1, d2)


def body_inertias(p: Any) -> dict[int, float]:
    """Centroidal inertias of the rotating bars per ``p.inertia_about`` (docs/decisions/diamond-inertia-about.md),
    computed here."""
    tab = {2: (p.Ig2, p.m2, p.x2g), 3: (p.Ig3, p.m3, p.x3g), 4: (p.Ig4, p.m4, p.x4g),
           5: (p.Ig5, p.m5, p.x5g), 7: (p.Ig7, p.m7, p.x3g), 9: (p.Ig9, p.m9, p.x2g)}
    if p.inertia_about == 'cg':
        return {k: v[0] for k, v in tab.items()}
    return {k: ig - m * xg**2 for k, (ig, m, xg) in tab.items()}

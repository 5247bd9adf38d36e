"""The thesis' literal velocity and acceleration formulas, corrected [C] (García Gálvez 2008, (T3.25)–(T3.49)).

ω_k = (V_k1 ẋ + V_k2 ẏ) / V_k3 and α_k = (H_k1 ẍ + H_k2 ÿ + H_k3 ẋ² + H_k4 ẏ² + H_k5 ẋẏ) / V_k3, as
printed, with the typos of docs/decisions/diamond-ik-corrected-coefficients.md corrected. The
library computes ω and α by the matrix forms of :mod:`diamond_ros.core.ik` (identical on the
constraint manifold); these are kept as a regression reference (tests hold the two equal).

# code       thesis       meaning                                          unit   shape
# Va, Vb, Vc V_k1..V_k3   velocity coefficients (T3.27), (T3.30), (T3.33), (T3.36)  m, m²  (...)
# H1..H5     H_k1..H_k5   acceleration coefficients (T3.39), (T3.43), (T3.46), (T3.49)  —  (...)
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import checked_array

from .ik import DiamondIK, coefficients
from .params import DiamondParams

__all__ = ['ik_acceleration_thesis', 'ik_velocity_thesis']


def _thesis_V(p: DiamondParams, q: F64, theta: F64) -> tuple[tuple[F64, F64, F64], ...]:
    """V_k1, V_k2, V_k3 of (T3.27), (T3.30), (T3.33), (T3.36) [C: V51 sign]."""
    x, y = q[..., 0], q[..., 1]
    _, _, _, A1, B1, _, A2, B2, _, A3, B3, _, A4, B4, _ = coefficients(p, q)
    c2, c3, c4, c5 = (np.cos(theta[..., k]) for k in range(4))
    s2, s3, s4, s5 = (np.sin(theta[..., k]) for k in range(4))
    V2 = (-2.0 * (p.x1 - p.x6 - p.x2 * c2 + x), -2.0 * (p.y6 + p.yp - p.x2 * s2 + y), B1 * c2 - A1 * s2)
    V3 = (-2.0 * (p.x1 - p.x6 - p.x3 * c3 + x), 2.0 * p.x3 * s3 - 2.0 * (p.y6 + p.yp + y), B2 * c3 - A2 * s3)
    V4 = (2.0 * (p.x1 - p.x6 + p.x4 * c4 - x), -2.0 * (p.y6 + p.yp - p.x4 * s4 + y), B3 * c4 - A3 * s4)
    V5 = (2.0 * (p.x1 - p.x6 + p.x5 * c5 - x), 2.0 * p.x5 * s5 - 2.0 * (p.y6 + p.yp + y), B4 * c5 - A4 * s5)
    return V2, V3, V4, V5


def ik_velocity_thesis(p: DiamondParams, q: F64, ik: DiamondIK, qd: F64) -> F64:
    """ω_k = (V_k1 ẋ + V_k2 ẏ) / V_k3, (T3.26), (T3.29), (T3.32), (T3.35), V51 corrected [C].

    Kept for regression against :func:`~diamond_ros.core.ik.ik_velocity`; shapes as there.
    """
    q, qd = checked_array(q, (2,), 'q'), checked_array(qd, (2,), 'qd')
    xd, yd = qd[..., 0], qd[..., 1]
    return np.stack([(Va * xd + Vb * yd) / Vc for Va, Vb, Vc in _thesis_V(p, q, ik.theta)], axis=-1)


def ik_acceleration_thesis(p: DiamondParams, q: F64, ik: DiamondIK, qd: F64, qdd: F64) -> F64:
    """α_k = (H_k1 ẍ + H_k2 ÿ + H_k3 ẋ² + H_k4 ẏ² + H_k5 ẋẏ) / V_k3, (T3.38)–(T3.49) [C].

    Generic H terms of (T3.37)–(T3.49) with the corrections H24 (+4 V23 x2), H33/H35 (θ3), (T3.47) s5
    and (T3.48) H51…H55. Kept for regression against :func:`~diamond_ros.core.ik.ik_acceleration`.
    """
    q, qd, qdd = checked_array(q, (2,), 'q'), checked_array(qd, (2,), 'qd'), checked_array(qdd, (2,), 'qdd')
    xd, yd, xdd, ydd = qd[..., 0], qd[..., 1], qdd[..., 0], qdd[..., 1]
    _, _, _, A1, B1, _, A2, B2, _, A3, B3, _, A4, B4, _ = coefficients(p, q)
    coeffs = ((p.x2, A1, B1), (p.x3, A2, B2), (p.x4, A3, B3), (p.x5, A4, B4))
    out = []
    for k, ((Va, Vb, Vc), (ell, A, B)) in enumerate(zip(_thesis_V(p, q, ik.theta), coeffs, strict=True)):
        c, s = np.cos(ik.theta[..., k]), np.sin(ik.theta[..., k])
        Vc2 = Vc**2
        H1, H2 = Va, Vb
        H3 = (-2.0 * Vc2 + Va**2 * A * c + Va * (-4.0 * Vc * ell + Va * B) * s) / Vc2
        H4 = -2.0 + Vb * (4.0 * Vc * ell + Vb * A) * c / Vc2 + Vb**2 * B * s / Vc2
        H5 = (2.0 * Va * (2.0 * Vc * ell + Vb * A) * c + 2.0 * Vb * (-2.0 * Vc * ell + Va * B) * s) / Vc2
        out.append((H1 * xdd + H2 * ydd + H3 * xd**2 + H4 * yd**2 + H5 * xd * yd) / Vc)
    return np.stack(out, axis=-1)

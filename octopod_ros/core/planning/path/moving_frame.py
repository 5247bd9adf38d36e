"""Moving frames and their time derivatives in closed form: unit vectors, cross products, rotations.

The planner differentiates the unit tangent, the unit normal and the module frames by these
formulas instead of normalising symbolically (expression swell;
docs/decisions/octopod-planning-symbolic-derivatives.md): with v = u w, w = ‖v‖,
u′ = (v′ − u w′)/w, u″ = (v″ − 2u′w′ − u w″)/w, u‴ = (v‴ − 3u″w′ − 3u′w″ − u w‴)/w, and the
product rule for a × b. Every argument is (..., 3); a tuple holds a value and its derivatives.
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.types import F64


def dot(a: F64, b: F64) -> F64:
    out: F64 = np.einsum('...i,...i->...', a, b)
    return out


def unit3(v: F64, vd: F64, vdd: F64) -> tuple[F64, F64, F64]:
    """u = v/‖v‖ and its first two derivatives (v = u w, w = ‖v‖, w' = u·v', w'' = u'·v' + u·v'')."""
    w = np.linalg.norm(v, axis=-1)[..., None]
    u = v / w
    w1 = dot(u, vd)[..., None]
    u1 = (vd - u * w1) / w
    w2 = (dot(u1, vd) + dot(u, vdd))[..., None]
    u2 = (vdd - 2.0 * u1 * w1 - u * w2) / w
    return u, u1, u2


def unit4(v: F64, v1: F64, v2: F64, v3: F64) -> tuple[F64, F64, F64, F64]:
    """As :func:`unit3` plus the third derivative, u''' = (v''' − 3u''w' − 3u'w'' − u w''')/w."""
    u, u1, u2 = unit3(v, v1, v2)
    w = np.linalg.norm(v, axis=-1)[..., None]
    w1 = dot(u, v1)[..., None]
    w2 = (dot(u1, v1) + dot(u, v2))[..., None]
    w3 = (dot(u2, v1) + 2.0 * dot(u1, v2) + dot(u, v3))[..., None]
    u3 = (v3 - 3.0 * u2 * w1 - 3.0 * u1 * w2 - u * w3) / w
    return u, u1, u2, u3


def cross3(a: tuple[F64, F64, F64], b: tuple[F64, F64, F64]) -> tuple[F64, F64, F64]:
    """a × b and its first two derivatives (product rule)."""
    return (np.cross(a[0], b[0]),
            np.cross(a[1], b[0]) + np.cross(a[0], b[1]),
            np.cross(a[2], b[0]) + 2.0 * np.cross(a[1], b[1]) + np.cross(a[0], b[2]))


def vee(M: F64) -> F64:
    """Axial vector of the skew part of M (..., 3, 3) → (..., 3)."""
    return 0.5 * np.stack([M[..., 2, 1] - M[..., 1, 2],
                           M[..., 0, 2] - M[..., 2, 0],
                           M[..., 1, 0] - M[..., 0, 1]], axis=-1)


def frame3(ex: tuple[F64, F64, F64], ey: tuple[F64, F64, F64], ez: tuple[F64, F64, F64]) -> tuple[F64, F64, F64]:
    """Columns → R, Ṙ, R̈ (..., 3, 3)."""
    R, R_d, R_dd = (np.stack([ex[k], ey[k], ez[k]], axis=-1) for k in range(3))
    return R, R_d, R_dd

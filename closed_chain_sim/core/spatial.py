"""Vector algebra in 3-D on the last axis, broadcasting the leading ones.

Both robots write their mechanics with the cross product and its matrix ``S(r)`` (the octopod's
wrench transforms, Silva Rico 2009, section 3.1; the diamond's planar loops embed in it), and with
rotations applied to stacks of vectors (``R x``, ``Rᵀ x``). These helpers are the one place those
operations are written; every core imports them from here.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from .types import F64

_NEXT = np.array([1, 2, 0])  # components y, z, x
_PREV = np.array([2, 0, 1])  # components z, x, y


def cross(a: ArrayLike, b: ArrayLike) -> F64:
    """``a × b`` on the last axis: ``(a_y b_z − a_z b_y, a_z b_x − a_x b_z, a_x b_y − a_y b_x)``.

    The same products and differences as ``numpy.cross`` (identical results), with less per-call
    overhead on the small arrays of one sample.

    Args:
        a, b: (..., 3), broadcastable.

    Returns:
        (..., 3), the broadcast shape.
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    out: F64 = a.take(_NEXT, axis=-1) * b.take(_PREV, axis=-1) - a.take(_PREV, axis=-1) * b.take(_NEXT, axis=-1)
    return out


def skew(r: ArrayLike) -> F64:
    """Cross-product matrix ``S(r)`` with ``S(r) v = r × v``: (..., 3) → (..., 3, 3).

    ``S(r) = [[0, −r_z, r_y], [r_z, 0, −r_x], [−r_y, r_x, 0]]`` (Silva Rico 2009, section 3.1).
    """
    r = np.asarray(r, dtype=np.float64)
    out = np.zeros((*r.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -r[..., 2], r[..., 1]
    out[..., 1, 0], out[..., 1, 2] = r[..., 2], -r[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -r[..., 1], r[..., 0]
    return out


def rotate(R: F64, x: F64) -> F64:
    """``R x`` for stacks: R (..., 3, 3), x (..., 3) → (..., 3), as ``Σ_j R_ij x_j``."""
    out: F64 = np.sum(R * x[..., None, :], axis=-1)
    return out


def rotate_back(R: F64, x: F64) -> F64:
    """``Rᵀ x`` for stacks: R (..., 3, 3), x (..., 3) → (..., 3), as ``Σ_j R_ji x_j``.

    With R a rotation from frame b to frame a, this expresses a vector given in a in frame b.
    """
    out: F64 = np.einsum('...ji,...j->...i', R, x)
    return out


def quaternions(R: ArrayLike, *, scalar_first: bool = False) -> F64:
    """Unit quaternions of rotation matrices (..., 3, 3) → (..., 4): (x, y, z, w) as ROS writes
    them, or (w, x, y, z) (MuJoCo's order) with ``scalar_first``."""
    R = np.asarray(R, dtype=np.float64)
    q = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat(scalar_first=scalar_first)
    return np.asarray(q, dtype=np.float64).reshape(*R.shape[:-2], 4)

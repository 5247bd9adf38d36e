"""Small 3-D vector helpers shared by the cores."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]

_P, _Q = np.array([1, 2, 0]), np.array([2, 0, 1])
_GATHER_MAX = 240  # at or below this many entries, gathered components beat strided slices


def cross(a: F64, b: F64) -> F64:
    """``a × b`` on the last axis, broadcasting the leading ones (same arithmetic as ``np.cross``,
    without its per-call overhead: gathered components for small inputs, strided for batches)."""
    if a.size <= _GATHER_MAX and b.size <= _GATHER_MAX:
        return a.take(_P, axis=-1) * b.take(_Q, axis=-1) - a.take(_Q, axis=-1) * b.take(_P, axis=-1)
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out

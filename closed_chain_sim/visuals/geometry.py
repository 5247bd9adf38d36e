"""Drawing geometry shared by both robots (numpy only): arrows as line segments."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.spatial import cross
from closed_chain_sim.core.types import F64

_X, _Y = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])


def arrow_segments(starts_ends: ArrayLike, head: float = 0.25) -> F64:
    """Arrows (..., K, 2, 3) as segments (..., 3 K, 2, 3): the shaft and two head strokes.

    The strokes go back from the tip by ``head`` times the length, spread by half of that, in
    the plane of the arrow and the world y axis (the x axis for an arrow along y): an arrow in the
    world x–z plane (the diamond's) keeps its head in that plane. A zero-length arrow gives three
    zero-length segments.
    """
    se = np.asarray(starts_ends, dtype=np.float64)
    start, end = se[..., 0, :], se[..., 1, :]
    d = end - start
    length = np.linalg.norm(d, axis=-1, keepdims=True)
    side = cross(_Y, d)
    flat = np.linalg.norm(side, axis=-1, keepdims=True) <= 1e-9 * length
    if flat.any():
        side = np.where(flat, cross(_X, d), side)
    n = np.linalg.norm(side, axis=-1, keepdims=True)
    side = np.divide(side, n, out=np.zeros_like(side), where=n > 0.0) * length
    back = end - head * d
    spread = 0.5 * head * side
    segs = np.stack([start, end, end, back + spread, end, back - spread], axis=-2)  # (..., K, 6, 3)
    return segs.reshape(*se.shape[:-3], -1, 2, 3)

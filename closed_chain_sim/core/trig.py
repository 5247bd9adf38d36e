"""Solution of ``A cos θ + B sin θ + C = 0``, shared by both robots."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .errors import UnreachableError

F64 = NDArray[np.float64]


def solve_trig(A: F64, B: F64, C: F64, sign: int, *, where: str, tol: float = 1e-12) -> F64:
    """Solve ``A cos θ + B sin θ + C = 0`` (diamond (T3.8), octopod eq. 2.26).

    θ = atan2(B, A) + sign · arccos(−C / √(A² + B²)); atan2, not tan⁻¹(B/A) [A].

    Args:
        A, B, C: coefficients, broadcastable, e.g. (N,) or (N, 8).
        sign: +1 or −1, the assembly branch.
        where: equation and angle, for the error, e.g. ``'T3.8 theta2'``.
        tol: slack on ``|ratio| <= 1`` for round-off at the workspace boundary.

    Returns:
        θ [rad], the broadcast shape of A, B, C.

    Raises:
        UnreachableError: ``|C| > √(A² + B²)``, or A = B = 0, somewhere (the first index is named).
    """
    A, B, C = np.broadcast_arrays(np.asarray(A, float), np.asarray(B, float), np.asarray(C, float))
    with np.errstate(divide='ignore', invalid='ignore'):
        ratio = -C / np.hypot(A, B)
    bad = ~(np.abs(ratio) <= 1.0 + tol)  # NaN counts as bad: nothing unchecked flows on
    if np.any(bad):
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise UnreachableError(where, index=index, ratio=float(ratio[index]))
    return np.arctan2(B, A) + sign * np.arccos(np.clip(ratio, -1.0, 1.0))

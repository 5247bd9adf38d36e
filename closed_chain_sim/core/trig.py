"""Angles and the equation ``A cos θ + B sin θ + C = 0``, shared by both robots.

Both theses reduce every closed-form inverse-kinematics step to this equation: García Gálvez 2008,
(T3.8), (T3.13), (T3.19), (T3.24); Silva Rico 2009, eqs. 2.21, 2.26 and 2.43. Its two roots are

    θ = δ ± γ,   δ = atan2(B, A),   γ = arccos(−C / √(A² + B²)) ∈ [0, π],

real iff ``|C| ≤ √(A² + B²)``. atan2 is used where the theses print tan⁻¹(B/A), which loses the
quadrant (docs/decisions/octopod-kinematics-roots.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .errors import UnreachableError
from .types import F64

RATIO_TOL = 1e-12
"""Slack on ``|C| / √(A² + B²) ≤ 1`` for round-off at the workspace boundary."""


def wrap(angle: ArrayLike) -> F64:
    """Angles wrapped to (−π, π]: ``π − ((π − a) mod 2π)``."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=np.float64), 2.0 * np.pi)


@dataclass(frozen=True, slots=True)
class TrigRoots:
    """Both roots ``δ ± γ`` of ``A cos θ + B sin θ + C = 0`` (arrays of the broadcast shape).

    Attributes:
        delta: δ = atan2(B, A) [rad].
        gamma: γ = arccos(−C / √(A² + B²)) ∈ [0, π] [rad].
        ratio: −C / √(A² + B²); ``|ratio| ≤ 1`` (up to :data:`RATIO_TOL`) everywhere.
    """

    delta: F64
    gamma: F64
    ratio: F64

    def root(self, sign: int | F64) -> F64:
        """The root ``δ + sign · γ`` (sign +1 or −1, or an array of signs)."""
        return self.delta + sign * self.gamma

    @property
    def margin(self) -> F64:
        """``1 − |C| / √(A² + B²)``: 0 where the two roots meet (the workspace boundary)."""
        return 1.0 - np.abs(self.ratio)


def trig_ratio(A: ArrayLike, B: ArrayLike, C: ArrayLike) -> F64:
    """``−C / √(A² + B²)``, NaN or ±inf where A = B = 0 (no warning)."""
    with np.errstate(divide='ignore', invalid='ignore'):
        return -np.asarray(C, dtype=np.float64) / np.hypot(A, B)


def first_unreachable(ratio: F64, tol: float = RATIO_TOL) -> tuple[int, ...] | None:
    """Index of the first sample with ``|ratio| > 1 + tol`` or NaN (no real root), else None."""
    bad = ~(np.abs(ratio) <= 1.0 + tol)  # NaN counts as bad: nothing unchecked flows on
    if not bad.any():
        return None
    return tuple(int(i) for i in np.argwhere(bad)[0])


def trig_roots(A: ArrayLike, B: ArrayLike, C: ArrayLike, *,
               where: str | Callable[[tuple[int, ...]], str], detail: str = '',
               tol: float = RATIO_TOL) -> TrigRoots:
    """Both roots of ``A cos θ + B sin θ + C = 0``, or an error naming the first bad sample.

    Args:
        A, B, C: coefficients, broadcastable, e.g. (N,) or (N, 8).
        where: equation and angle for the error, e.g. ``'T3.8 theta2'``, or a function of the
            offending index that returns it (e.g. to name a leg).
        detail: the violated geometric bound, in words, appended to the message.
        tol: slack on ``|ratio| ≤ 1``.

    Raises:
        UnreachableError: ``|C| > √(A² + B²)``, or A = B = 0, somewhere (the first index is named).
    """
    ratio = trig_ratio(A, B, C)
    index = first_unreachable(ratio, tol)
    if index is not None:
        name = where(index) if callable(where) else where
        raise UnreachableError(name, index=index, ratio=float(ratio[index]), detail=detail)
    delta = np.arctan2(B, A)
    gamma = np.arccos(np.clip(ratio, -1.0, 1.0))
    return TrigRoots(delta=delta, gamma=gamma, ratio=ratio)


def solve_trig(A: ArrayLike, B: ArrayLike, C: ArrayLike, sign: int | F64, *, where: str,
               tol: float = RATIO_TOL) -> F64:
    """The root ``atan2(B, A) + sign · arccos(−C / √(A² + B²))`` of ``A cos θ + B sin θ + C = 0``.

    Args:
        A, B, C: coefficients, broadcastable, e.g. (N,) or (N, 8).
        sign: +1 or −1 (or an array of signs broadcastable to the coefficients), the assembly branch.
        where: equation and angle, for the error, e.g. ``'T3.8 theta2'``.
        tol: slack on ``|ratio| <= 1`` for round-off at the workspace boundary.

    Returns:
        θ [rad], the broadcast shape of A, B, C.

    Raises:
        UnreachableError: ``|C| > √(A² + B²)``, or A = B = 0, somewhere (the first index is named).
    """
    A, B, C = np.broadcast_arrays(np.asarray(A, float), np.asarray(B, float), np.asarray(C, float))
    return trig_roots(A, B, C, where=where, tol=tol).root(sign)

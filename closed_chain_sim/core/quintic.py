"""Rest-to-rest quintic time scaling, shared by both robots.

s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ with τ = t / T clipped to [0, 1]: s(0) = 0, s(1) = 1 and zero first and
second derivatives at both ends. Octopod: Silva Rico 2009, Appendix B, eqs. B.6–B.8 (scaled by the
arc length, eq. 4.3; the printed coefficients "a3 = 10(t/t_f)³" … read as a3 = 10 S/t_f³ …).
Diamond: García Gálvez 2008, §5.2.1 names a quintic profile without printing it; this is the
rest-to-rest quintic (docs/decisions/diamond-quintic-on-ellipse-angle.md).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .errors import ParameterError
from .types import F64


class QuinticSample(NamedTuple):
    """Profile value and its time derivatives, each the shape of ``t``."""

    s: F64    # [1] (or scaled length, see ``quintic_profile``)
    sd: F64   # [1/s]
    sdd: F64  # [1/s²]


def quintic_profile(t: ArrayLike, T: float, scale: float = 1.0) -> QuinticSample:
    """Evaluate ``scale · s(t / T)`` and its first two time derivatives.

    Args:
        t: time [s], any shape; values outside [0, T] are held at the end points (at rest).
        T: duration [s], > 0.
        scale: total travel (1 for a normalised profile, the arc length for a path) [any unit].

    Returns:
        QuinticSample of arrays the shape of ``t``.

    Raises:
        ParameterError: ``T`` not positive and finite.
    """
    if not (np.isfinite(T) and T > 0.0):
        msg = f'quintic duration T must be > 0 s, got {T!r}'
        raise ParameterError(msg)
    tau = np.clip(np.asarray(t, dtype=np.float64) / T, 0.0, 1.0)
    s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
    sd = 30.0 * tau**2 * (1.0 - tau) ** 2 / T
    sdd = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / T**2
    return QuinticSample(scale * s, scale * sd, scale * sdd)

"""Body time laws: module 1's arc length s(t) along its CG path, from rest to rest.

Silva Rico 2009, Appendix B (eqs. B.6–B.8, 4.3): the thesis moves the body with one quintic over
the whole run, ``s = S (10τ³ − 15τ⁴ + 6τ⁵)``, τ = t/t_f — peak speed 1.875 S/t_f at mid-run
(0.141 m/s for 3 m in 40 s). Because the gait is scheduled by arc length
(docs/decisions/octopod-planning-arc-length-scheduling.md), the body speed sets how long a swing
lasts: a leg must move one stride in a quarter of a step, so at the quintic's peak speed a swing
lasts 0.18 s and its foot accelerates at 35 m/s² (docs/decisions/octopod-planning-swing-trajectory.md).
``law = 'cruise'`` walks the same path in the same time at a lower peak speed: a constant cruise
speed between two smooth ramps [A] (docs/decisions/octopod-planning-cruise-time-law.md)::

    ṡ(t) = v_c q(t/t_r)                 0 ≤ t ≤ t_r          (ramp up)
    ṡ(t) = v_c                          t_r ≤ t ≤ t_f − t_r
    ṡ(t) = v_c q((t_f − t)/t_r)         t_f − t_r ≤ t ≤ t_f  (ramp down)

with q the rest-to-rest quintic ``q(τ) = 10τ³ − 15τ⁴ + 6τ⁵`` (so ṡ, s̈ and the jerk's first jump
are smooth: s̈ = 0 at both ends of each ramp); a ramp covers v_c t_r / 2, so ``v_c = S/(t_f − t_r)``
(3 m in 40 s with t_r = 5 s: 0.0857 m/s, 61 % of the quintic's peak).

# code     meaning                                             unit   shape
# law      'quintic' (thesis, Appendix B) or 'cruise'          —      ()
# ramp     t_r, duration of each ramp of the cruise law         s      ()
# s, s_d, s_dd  arc length of module 1's CG path, ṡ, s̈          m…     (N,)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.quintic import QuinticSample, quintic_profile
from closed_chain_sim.core.types import F64

__all__ = ['TIME_LAWS', 'BodyTiming', 'cruise_profile']

TIME_LAWS = ('quintic', 'cruise')
"""Body time laws: ``'quintic'`` (the thesis, Appendix B) and ``'cruise'`` (module docstring)."""


def _antiderivative(tau: F64) -> F64:
    """∫₀^τ q, q(τ) = 10τ³ − 15τ⁴ + 6τ⁵: 2.5τ⁴ − 3τ⁵ + τ⁶ (τ ∈ [0, 1]; 1/2 at τ = 1)."""
    return tau**4 * (2.5 + tau * (-3.0 + tau))


def cruise_profile(t: ArrayLike, duration: float, S: float, ramp: float) -> QuinticSample:
    """s(t), ṡ, s̈ of the cruise law (module docstring), held at the ends outside [0, t_f].

    Args:
        t: times [s], any shape.
        duration: t_f [s].
        S: total arc length [m].
        ramp: t_r, the duration of each ramp [s], 0 < t_r ≤ t_f / 2.

    Raises:
        ParameterError: a ramp outside (0, t_f / 2].
    """
    if not (math.isfinite(ramp) and 0.0 < ramp <= 0.5 * duration):
        msg = f'timing ramp = {ramp!r} s: expected 0 < ramp <= duration / 2 = {0.5 * duration!r} s'
        raise ParameterError(msg)
    tt = np.clip(np.asarray(t, dtype=np.float64), 0.0, duration)
    v_c = S / (duration - ramp)
    up = np.clip(tt / ramp, 0.0, 1.0)
    down = np.clip((duration - tt) / ramp, 0.0, 1.0)
    q_up, q_down = quintic_profile(up, 1.0), quintic_profile(down, 1.0)
    # s = distance of the up-ramp so far + cruise + what the down-ramp has left to cover
    s = v_c * (ramp * _antiderivative(up) + np.clip(tt - ramp, 0.0, duration - 2.0 * ramp)
               + ramp * (0.5 - _antiderivative(down)))
    s_d = v_c * np.minimum(q_up.s, q_down.s)
    s_dd = v_c * (q_up.sd - q_down.sd) / ramp  # q_up.sd, q_down.sd are dq/dτ (T = 1)
    return QuinticSample(s, s_d, s_dd)


@dataclass(frozen=True, slots=True, kw_only=True)
class BodyTiming:
    """How module 1 travels its path in time (module docstring).

    Attributes:
        law: :data:`TIME_LAWS`; ``'quintic'`` is the thesis (Appendix B).
        ramp: t_r of the ``'cruise'`` law [s] (ignored by ``'quintic'``).

    Raises:
        ParameterError: unknown law or a ramp that is not a positive number.
    """

    law: Literal['quintic', 'cruise'] = 'quintic'
    ramp: float = 5.0

    def __post_init__(self) -> None:
        if self.law not in TIME_LAWS:
            msg = f'timing law: expected one of {list(TIME_LAWS)}, got {self.law!r}'
            raise ParameterError(msg)
        value = self.ramp
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
            msg = f'timing ramp: expected a finite number > 0 s, got {value!r}'
            raise ParameterError(msg)
        object.__setattr__(self, 'ramp', float(value))

    def profile(self, t: ArrayLike, duration: float, S: float) -> QuinticSample:
        """s(t), ṡ(t), s̈(t) [m, m/s, m/s²] of a walk of length S in ``duration`` seconds.

        Raises:
            ParameterError: the cruise ramp is longer than half the duration.
        """
        if self.law == 'quintic':
            return quintic_profile(t, duration, S)
        return cruise_profile(t, duration, S, self.ramp)

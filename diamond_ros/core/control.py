"""Feedback laws for the diamond robot (the testbed the thesis proposes as future work, ch. 6).

Both are callables ``tau_fb = law(t, q, qd, ref)`` whose output is **added** to the feedforward
torque (the ideal torques of thesis §5.2.2, exact or tabulated) by :func:`simulate`.

# code     meaning                                                        unit         shape
# kp, kd   gains: JointPD on (θ2, θ4) [N·m/rad, N·m·s/rad]; ComputedTorque [1/s², 1/s]   () or (2,)
# ref      ReferencePoint (q, q̇, q̈ of the trajectory at t)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from .dynamics import inverse_dynamics
from .kinematics import ik_position, ik_velocity, wrap_angle
from .params import APPENDIX_B, DiamondParams

if TYPE_CHECKING:
    from .trajectory import ReferencePoint


__all__ = ['ComputedTorque', 'JointPD']

_ACT = (0, 2)  # θ2, θ4 in the (θ2, θ3, θ4, θ5) vector


def _gain(name: str, value: object) -> F64:
    g = np.broadcast_to(np.asarray(value, dtype=np.float64), (2,)).copy()
    if not np.all(np.isfinite(g)) or np.any(g < 0.0):
        msg = f'{name}: expected finite gains >= 0 (scalar or (2,)), got {value!r}'
        raise ParameterError(msg)
    return g


@dataclass(frozen=True)
class _GainLaw:
    """Gains ``kp``, ``kd`` (scalar or (2,), validated and stored as (2,) arrays) and the model."""

    kp: float | F64
    kd: float | F64
    p: DiamondParams = field(default=APPENDIX_B)

    def __post_init__(self) -> None:
        """Validate and store gains as (2,) arrays."""
        object.__setattr__(self, 'kp', _gain('kp', self.kp))
        object.__setattr__(self, 'kd', _gain('kd', self.kd))


@dataclass(frozen=True)
class JointPD(_GainLaw):
    """PD on the actuated angles: ``τ_fb = kp (θ_ref − θ) + kd (ω_ref − ω)`` for (θ2, θ4) [A].

    θ_ref, ω_ref come from the IK of the reference point (thesis §3.3); the angle error is wrapped
    to (−π, π]. Decentralised, model-free, what a real motor drive would do.

    Attributes:
        kp: [N·m/rad], scalar or (τ2, τ4).
        kd: [N·m·s/rad].
        p: robot description used for the IK.
    """

    def __call__(self, t: float, q: F64, qd: F64, ref: ReferencePoint) -> F64:
        """Feedback torque (2,) [N·m] (time-invariant: ``t`` is part of the controller signature only)."""
        del t
        ik, ik_r = ik_position(self.p, q), ik_position(self.p, ref.q)
        w, w_r = ik_velocity(self.p, ik, qd), ik_velocity(self.p, ik_r, ref.qd)
        e = wrap_angle(ik_r.theta[..., _ACT] - ik.theta[..., _ACT])
        return self.kp * e + self.kd * (w_r[..., _ACT] - w[..., _ACT])


@dataclass(frozen=True)
class ComputedTorque(_GainLaw):
    """Task-space computed torque (inverse-dynamics control) [A].

    ``q̈_cmd = q̈_ref + kd (q̇_ref − q̇) + kp (q_ref − q)``, ``τ = ID(q, q̇, q̈_cmd)``
    (docs/decisions/diamond-controllers.md);
    returned as the correction to the reference feedforward,
    ``τ_fb = ID(q, q̇, q̈_cmd) − ID(q_ref, q̇_ref, q̈_ref)``, so that with the exact feedforward the
    total torque is exactly the computed-torque law and the error obeys ë + kd ė + kp e = 0.

    Attributes:
        kp: [1/s²], scalar or (x, y).
        kd: [1/s].
        p: robot description used for the model.
    """

    def __call__(self, t: float, q: F64, qd: F64, ref: ReferencePoint) -> F64:
        """Feedback torque (2,) [N·m] (time-invariant: ``t`` is part of the controller signature only)."""
        del t
        qdd_cmd = ref.qdd + self.kd * (ref.qd - qd) + self.kp * (ref.q - q)
        return inverse_dynamics(self.p, q, qd, qdd_cmd) - inverse_dynamics(self.p, ref.q, ref.qd, ref.qdd)

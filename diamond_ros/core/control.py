"""Feedback laws for the diamond robot (the testbed the thesis proposes as future work, ch. 6).

Both are callables ``tau_fb = law(t, q, qd, ref)`` whose output is **added** to the feedforward
torque (the ideal torques of thesis §5.2.2, exact or tabulated) by :func:`simulate`.

:class:`DisturbanceObserver` estimates, from the measured acceleration, the actuator torque the
controller's model lacks (an unknown payload's weight and inertia): added to the command one tick
later (docs/decisions/diamond-disturbance-observer.md).

# code     meaning                                                        unit         shape
# kp, kd   gains: JointPD on (θ2, θ4) [N·m/rad, N·m·s/rad]; ComputedTorque [1/s², 1/s]   () or (2,)
# ref      ReferencePoint (q, q̇, q̈ of the trajectory at t)
# d_hat    estimated disturbance torque on (θ2, θ4)                       N·m          (..., 2)
# tau_f    first-order filter time constant of the observer (0: none)     s            ()
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from .dynamics import inverse_dynamics
from .kinematics import ik_position, ik_velocity, wrap_angle
from .params import APPENDIX_B, DiamondParams

if TYPE_CHECKING:
    from .trajectory import ReferencePoint


__all__ = ['ComputedTorque', 'DisturbanceObserver', 'JointPD', 'PayloadEstimator']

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


@dataclass(frozen=True)
class DisturbanceObserver:
    """The torque the controller's model lacks, from the measured motion over the last tick [A].

    The plant obeys τ = ID_true(q, q̇, q̈) (thesis (T4.149) with the true masses); the controller's
    model gives ID(q, q̇, q̈). Over the tick [t_k−1, t_k] the controller knows the torque it applied
    (its mean ``tau_mean``) and measures the tool point and its rate at both ends; the
    disturbance is ``d = τ̄ − ID(q̄, q̄̇, (q̇_k − q̇_k−1) / dt)`` at the tick's midpoint (the means of
    the two measurements): zero, to O(dt²), when the model is exact, and an unknown payload's
    weight and inertia (J24ᵀ-mapped) otherwise. Nothing but the measured q, q̇ and the command is
    used: no acceleration sensor and no knowledge of the plant's masses. The command of the next
    tick adds the estimate ``d_hat``, passed through a first-order low-pass of time constant
    ``tau_f`` (discrete: ``d_hat += a (d − d_hat)``, ``a = dt / (tau_f + dt)``; ``tau_f = 0``:
    the raw estimate).

    With the one-tick delay the loop on the estimate has the gain (D_true − D)·D_true⁻¹ (the
    payload's share of the inertia, < 1): stable for any payload
    (docs/decisions/diamond-disturbance-observer.md).

    Attributes:
        dt: tick [s].
        tau_f: filter time constant [s] (>= 0).
        p: the controller's model.
    """

    dt: float
    tau_f: float = 0.0
    p: DiamondParams = field(default=APPENDIX_B)

    def __post_init__(self) -> None:
        """Validate ``dt`` > 0 and ``tau_f`` >= 0."""
        if not (np.isfinite(self.dt) and self.dt > 0.0):
            msg = f'dt: expected a finite tick > 0 s, got {self.dt!r}'
            raise ParameterError(msg)
        if not (np.isfinite(self.tau_f) and self.tau_f >= 0.0):
            msg = f'tau_f: expected a finite time constant >= 0 s, got {self.tau_f!r}'
            raise ParameterError(msg)

    def disturbance(self, tau_mean: F64, state_prev: F64, state: F64) -> F64:
        """``d`` over one tick (..., 2) [N·m] from the mean applied torque (..., 2) and the measured
        states (x, y, ẋ, ẏ) (..., 4) at its start and end (batch over leading axes)."""
        state_prev, state = np.asarray(state_prev, dtype=np.float64), np.asarray(state, dtype=np.float64)
        mid = 0.5 * (state_prev + state)
        qdd = (state[..., 2:] - state_prev[..., 2:]) / self.dt
        return np.asarray(tau_mean, dtype=np.float64) - inverse_dynamics(self.p, mid[..., :2], mid[..., 2:], qdd)

    def update(self, d_hat: F64, tau_mean: F64, state_prev: F64, state: F64) -> F64:
        """The filtered estimate after the tick that ended in ``state`` (2,) [N·m]."""
        a = self.dt / (self.tau_f + self.dt)
        return np.asarray(d_hat + a * (self.disturbance(tau_mean, state_prev, state) - d_hat), dtype=np.float64)


@dataclass(frozen=True)
class PayloadEstimator:
    """The held payload's mass, online, from the measured motion [A] (least squares, one parameter).

    The dynamics are linear in the payload m_p (it adds to m6, thesis (T4.149)):
    ``ID_true = ID(q, q̇, q̈) + m_p · Y(q, q̇, q̈)`` with the regressor ``Y = ID_{+1 kg} − ID``
    (the torque of 1 kg at the tool). Over each tick the payload is held, the disturbance ``d`` of
    :class:`DisturbanceObserver` (the controller's model without payload) gives one equation
    ``d ≈ m_p · Y`` (two rows); the estimate is their least-squares solution over the ticks held
    since the pick, ``m̂ = max(0, Σ Yᵀd / Σ YᵀY)`` (0 until ``Σ YᵀY`` passes ``min_excitation``).
    Nothing of the plant's masses is read: the measured q, q̇ and the command alone
    (docs/decisions/diamond-payload-estimate.md).

    Attributes:
        dt: tick [s].
        p: the controller's model (without the payload).
        min_excitation: the Σ YᵀY below which the estimate stays 0 [N²·m²/kg²].
    """

    dt: float
    p: DiamondParams = field(default=APPENDIX_B)
    min_excitation: float = 1e-6

    def __post_init__(self) -> None:
        """Validate ``dt`` > 0 and the model with 1 kg more at the tool."""
        DisturbanceObserver(self.dt, 0.0, self.p)  # validates dt
        object.__setattr__(self, '_unit', replace(self.p, payload_mass=self.p.payload_mass + 1.0))

    def regressor(self, q: F64, qd: F64, qdd: F64) -> F64:
        """``Y`` (..., 2) [N·m/kg]: the actuator torques of 1 kg at the tool (batch)."""
        unit: DiamondParams = object.__getattribute__(self, '_unit')
        return np.asarray(inverse_dynamics(unit, q, qd, qdd) - inverse_dynamics(self.p, q, qd, qdd), dtype=np.float64)

    def equation(self, tau_mean: F64, state_prev: F64, state: F64) -> tuple[float, float]:
        """(Yᵀd, YᵀY) of one tick from the mean applied torque and the measured states at its ends."""
        state_prev, state = np.asarray(state_prev, dtype=np.float64), np.asarray(state, dtype=np.float64)
        mid = 0.5 * (state_prev + state)
        qdd = (state[2:] - state_prev[2:]) / self.dt
        y = self.regressor(mid[:2], mid[2:], qdd)
        d = np.asarray(tau_mean, dtype=np.float64) - inverse_dynamics(self.p, mid[:2], mid[2:], qdd)
        return float(y @ d), float(y @ y)

    def estimate(self, yd: float, yy: float) -> float:
        """``m̂`` from the sums of :meth:`equation` [kg]."""
        return max(0.0, yd / yy) if yy > self.min_excitation else 0.0

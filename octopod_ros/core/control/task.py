"""Task-space feedback of the balance controller: desired module and swing-foot accelerations.

The modules' motion has nine degrees of freedom, ν = (a₁, α₁, α₂): module 1's CG acceleration and
both angular accelerations (world axes). Module 2's CG acceleration follows from the spherical
joint, which both modules share (Silva Rico 2009, §4.2.2; ``p_s = x_c1 + R1 r_s1 = x_c2 + R2 r_s2``,
differentiated twice) [D]::

    a₂ = a₁ + α₁ × r₁ + Ω₁ × (Ω₁ × r₁) − α₂ × r₂ − Ω₂ × (Ω₂ × r₂),    r_j = R_j r_sj

so any ν gives kinematically consistent module accelerations. The desired ν is the plan's plus a
PD law on the measured error (MIT Cheetah's balance controller, ``calc_PDcontrol``; Focchi et
al. 2017, eq. 4) [D]::

    a₁,d = a₁ + kp_x (x₁ − x̂₁) + kd_x (v₁ − v̂₁)
    α_j,d = α_j + kp_r log(R_j R̂_jᵀ) + kd_r (Ω_j − Ω̂_j)            (j = 1, 2)

with hats for the measured values and log the rotation vector (world axes) that turns the
measured frame onto the planned one. Module 2's position error is not a task of its own: its CG
follows from module 1's and the two orientations. A swing foot follows its planned world path::

    p̈_d = p̈ + kp_sw (p − p̂) + kd_sw (ṗ − p̂̇)

# code     meaning                                                     unit     shape
# nu       ν = (a₁, α₁, α₂)                                            m/s², rad/s²  (9,)
# r        r_j = R_j r_sj, CG j → spherical joint, world axes            m        (2, 3)
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.spatial import cross
from closed_chain_sim.core.types import F64

from ..kinematics.frames import ModuleAccel
from .config import BalanceConfig
from .reference import MeasuredState, Reference

__all__ = ['desired_nu', 'module_accel', 'plan_nu', 'relaxation_weights', 'rotation_vector', 'swing_acceleration']


_SKEW_PLUS = np.array([7, 2, 3])  # R21, R02, R10 of a flattened 3 x 3
_SKEW_MINUS = np.array([5, 6, 1])  # R12, R20, R01
_DIAGONAL = np.array([0, 4, 8])


def rotation_vector(R: F64) -> F64:
    """log(R) as a rotation vector (..., 3, 3) → (..., 3) [rad] (angle < π):
    ``angle / (2 sin angle) · (R21 − R12, R02 − R20, R10 − R01)``, cos angle = (tr R − 1)/2."""
    flat = R.reshape(*R.shape[:-2], 9)
    tr = np.minimum(np.maximum((flat[..., _DIAGONAL].sum(axis=-1) - 1.0) * 0.5, -1.0), 1.0)
    angle = np.arccos(tr)
    w = flat[..., _SKEW_PLUS] - flat[..., _SKEW_MINUS]
    s = np.sin(angle)
    big = s > 1e-9
    scale = np.where(big, angle / np.where(big, 2.0 * s, 1.0), 0.5 + angle**2 / 12.0)
    out: F64 = scale[..., None] * w
    return out


def module_accel(nu: F64, R: F64, omega: F64, r_s: F64) -> ModuleAccel:
    """Both modules' accelerations from ν (module docstring), for one ν (9,) or several (K, 9).

    Args:
        nu: (..., 9) (a₁, α₁, α₂).
        R: (2, 3, 3) module frames (measured).
        omega: (2, 3) module angular velocities (measured).
        r_s: (2, 3) the joint in each module frame (``params.r_s``).
    """
    nu = np.asarray(nu, dtype=np.float64)
    a1, al = nu[..., 0:3], nu[..., 3:9].reshape(*nu.shape[:-1], 2, 3)  # (a₁), (α₁, α₂)
    r = (R @ r_s[..., None])[..., 0]  # r_j = R_j r_sj
    centripetal = cross(omega, cross(omega, r))  # Ω_j × (Ω_j × r_j)
    turn = cross(al, r)  # α_j × r_j
    a_c = np.empty(al.shape)
    a_c[..., 0, :] = a1
    a_c[..., 1, :] = a1 + turn[..., 0, :] - turn[..., 1, :] + (centripetal[0] - centripetal[1])
    return ModuleAccel(a_c=a_c, alpha=al)


def desired_nu(ref: Reference, meas: MeasuredState, cfg: BalanceConfig) -> F64:
    """ν_d: the plan's ν plus the PD law of the module docstring (9,)."""
    e_R = rotation_vector(ref.R @ np.swapaxes(meas.R, -1, -2))  # log(R_plan R_measᵀ)
    out = np.empty(9)
    out[0:3] = ref.a[0] + cfg.kp_x * (ref.x[0] - meas.x[0]) + cfg.kd_x * (ref.v[0] - meas.v[0])
    out[3:9] = (ref.alpha + cfg.kp_r * e_R + cfg.kd_r * (ref.omega - meas.omega)).reshape(6)
    return out


def plan_nu(ref: Reference) -> F64:
    """The plan's own ν (9,): (a₁, α₁, α₂)."""
    return np.concatenate([ref.a[0], ref.alpha[0], ref.alpha[1]])


def swing_acceleration(ref: Reference, feet: F64, feet_v: F64, cfg: BalanceConfig) -> F64:
    """Desired world foot accelerations (8, 3): the plan's plus the swing PD (0 for stance feet)."""
    acc = ref.feet_a + cfg.kp_sw * (ref.feet_p - feet) + cfg.kd_sw * (ref.feet_v - feet_v)
    out: F64 = np.where(ref.stance[:, None], 0.0, acc)
    return out


def relaxation_weights(cfg: BalanceConfig) -> F64:
    """Diagonal weights (9,) of ‖ν − ν_d‖² in the relaxation: 1 for a₁, L² for α₁ and α₂."""
    L2 = cfg.orient_length**2
    return np.array([1.0, 1.0, 1.0, L2, L2, L2, L2, L2, L2])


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


def rotation_vector(R: F64) -> F64:
    """log(R) as a rotation vector (..., 3, 3) → (..., 3) [rad] (angle < π)."""
    tr = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) * 0.5, -1.0, 1.0)
    angle = np.arccos(tr)
    w = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], axis=-1)
    s = np.sin(angle)
    scale = np.where(s > 1e-9, angle / np.where(s > 1e-9, 2.0 * s, 1.0), 0.5 + angle**2 / 12.0)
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
    a1, al1, al2 = nu[..., 0:3], nu[..., 3:6], nu[..., 6:9]
    r = np.einsum('jab,jb->ja', R, r_s)
    bias = cross(omega[0], cross(omega[0], r[0])) - cross(omega[1], cross(omega[1], r[1]))
    a2 = a1 + cross(al1, r[0]) - cross(al2, r[1]) + bias
    return ModuleAccel(a_c=np.stack([a1, a2], axis=-2), alpha=np.stack([al1, al2], axis=-2))


def desired_nu(ref: Reference, meas: MeasuredState, cfg: BalanceConfig) -> F64:
    """ν_d: the plan's ν plus the PD law of the module docstring (9,)."""
    e_x = ref.x[0] - meas.x[0]
    e_v = ref.v[0] - meas.v[0]
    e_R = rotation_vector(np.einsum('jab,jcb->jac', ref.R, meas.R))  # log(R_plan R_measᵀ)
    e_w = ref.omega - meas.omega
    a1 = ref.a[0] + cfg.kp_x * e_x + cfg.kd_x * e_v
    al = ref.alpha + cfg.kp_r * e_R + cfg.kd_r * e_w
    return np.concatenate([a1, al[0], al[1]])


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


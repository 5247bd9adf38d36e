"""Fast path: the joint rates and accelerations of the controller's tick, from the loop closures.

The readable form is :func:`~octopod_ros.core.kinematics.rates.leg_rates_accelerations` (Silva Rico
2009, §2.3–2.4, eqs. 2.48–2.65, derived afresh by implicit differentiation of the scalar position
equations of §2.2 with second-order jets; docs/decisions/octopod-kinematics-exact-rates.md). The
controller needs θ̇, θ̈ of θ2, θ19, θ21, θ6, θ12, θ9 once per tick at the measured configuration
(``spherical=False``). This module differentiates the same kinematics in its vector form instead:
every joint but the hip turns about the y axis of frame 2i, so both loops of a leg are planar in
that frame (Fig. 2.5) and their rates come from 2 × 2 systems [D]. In frame 2i (``Ry`` about y,
``ŷ × v = (v_z, 0, −v_x)``, ``v′ = (v_x, 0, v_z)``):

* the foot (upper chain): ``p = r_h + Rz(θ2) s``, ``s = r_19 + e1 + e2``, ``e1 = Ry(θ19) r_1921``,
  ``e2 = Ry(σ) r_21f``, σ = θ19 + θ21; with b = Rzᵀ ṗ and c = Rzᵀ p̈ (ṗ, p̈ the foot's motion in the
  module frame)::

      b = θ̇2 ẑ × s + θ̇19 ŷ × e1 + σ̇ ŷ × e2,   θ̇2 = b_y / s_x
      c = θ̈2 ẑ × s + 2 θ̇2 ẑ × ṡ + θ̇2² ẑ × (ẑ × s) + θ̈19 ŷ × e1 − θ̇19² e1′ + σ̈ ŷ × e2 − σ̇² e2′

  (x and z rows: θ̇19, σ̇ and θ̈19, σ̈ from one 2 × 2 matrix [[e1_z, e2_z], [−e1_x, −e2_x]]);
* the five-bar (lower loop): ``a6 + a9 = r_19 − r_5 + e1 − w`` with ``a6 = Ry(θ6) r_69``,
  ``a9 = Ry(φ) r_912``, φ = θ6 + θ9, ``w = Ry(σ) r_2112`` (joint 12 → joint 21 in frame 12i)::

      θ̇6 ŷ × a6 + φ̇ ŷ × a9 = θ̇19 ŷ × e1 − σ̇ ŷ × w
      θ̈6 ŷ × a6 + φ̈ ŷ × a9 = θ̈19 ŷ × e1 − σ̈ ŷ × w + θ̇6² a6′ + φ̇² a9′ − θ̇19² e1′ + σ̇² w′

  then θ̇21 = σ̇ − θ̇19, θ̇9 = φ̇ − θ̇6, θ̇12 = σ̇ − φ̇ (the angle closure θ6 + θ9 + θ12 = σ), and the same
  for the accelerations.

All arm vectors of the model lie in the x-y plane of their frames (z = 0), so a rotation about y
moves their x component only. Each 2 × 2 system is solved by Cramer's rule. No checks of the
inputs (the controller's own, already checked); where s_x or a determinant vanishes (relative to
the arms, below 1e-9) it returns None and the caller calls the readable form, whose error names
the leg and the angle.

Tested equal to the readable form to 1e-9 (test/octopod_ros/core/control/test_fast_paths.py);
docs/decisions/octopod-control-balance-cost.md.

# code         meaning                                                  unit    shape
# b, c         the foot's velocity and acceleration in frame 2i          m/s…    (2, ..., 8, 3)
# theta_dot    θ̇ in IK order; θ̇15..17 NaN (not computed)                rad/s   (..., 8, 9)
# theta_ddot   θ̈ in IK order; θ̈15..17 NaN                               rad/s²  (..., 8, 9)
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.spatial import cross
from closed_chain_sim.core.types import F64

from ..kinematics.frames import ModuleAccel, ModuleTwist
from ..kinematics.ik import LegIK
from ..kinematics.rates import LegRates
from ..model import OctopodModel
from ..params import THETA2, THETA6, THETA9, THETA12, THETA19, THETA21

__all__ = ['controller_rates']

_SINGULAR = 1e-9  # |s_x| / |r_21f,x| or |det| / (product of its arms) below which a leg counts as singular
_J21 = 5  # model.arm[:, 5]: joint 21 in frame 12i, from joint 12 (the F_57 transform of body 7i)


def _cramer(m00: F64, m01: F64, m10: F64, m11: F64, det: F64, r0: F64, r1: F64) -> tuple[F64, F64]:
    """The solution (x0, x1) of [[m00, m01], [m10, m11]] x = r, det = m00 m11 − m01 m10."""
    return (r0 * m11 - m01 * r1) / det, (m00 * r1 - m10 * r0) / det


def controller_rates(model: OctopodModel, ik: LegIK, tw: ModuleTwist, foot_vel: F64, acc: ModuleAccel,
                     foot_acc: F64) -> LegRates | None:
    """θ̇ and θ̈ (..., 8, 9) of θ2, θ19, θ21, θ6, θ12, θ9 (θ15..17 NaN), or None where singular.

    Args:
        model: the robot model.
        ik: the position solution (the controller's :func:`~.fast_ik.controller_ik`: theta, p, R_c).
        tw, acc: module twists and accelerations (..., 2, 3), world axes.
        foot_vel, foot_acc: (..., 8, 3) world foot velocities and accelerations.
    """
    g, legs = model.geom, model.leg_module
    theta, p, R = ik.theta, ik.p, ik.R_c
    # the foot in the module frame and its derivatives (p = Rᵀ(d0 − x_c), ω^b = Rᵀ Ω, α^b = Rᵀ α):
    # ṗ = Rᵀ Δ̇ − ω^b × p,  p̈ = Rᵀ Δ̈ − α^b × p − ω^b × (Rᵀ Δ̇ + ṗ), the four Rᵀ in one product
    world = np.stack([tw.omega[..., legs, :], acc.alpha[..., legs, :], foot_vel - tw.v_c[..., legs, :],
                      foot_acc - acc.a_c[..., legs, :]], axis=-1)  # (..., 8, 3, 4)
    body = np.swapaxes(R, -1, -2) @ world
    w_b, a_b, q1 = body[..., 0], body[..., 1], body[..., 2]
    motion = np.empty((2, *p.shape))  # ṗ, p̈
    motion[0] = q1 - cross(w_b, p)
    motion[1] = body[..., 3] - cross(a_b, p) - cross(w_b, q1 + motion[0])
    # the angles' cosines and sines at once: θ2, θ19, σ, θ6, φ
    q19, q6 = theta[..., THETA19], theta[..., THETA6]
    angles = np.stack([theta[..., THETA2], q19, q19 + theta[..., THETA21], q6, q6 + theta[..., THETA9]])
    cos, sin = np.cos(angles), np.sin(angles)
    # arms in frame 2i: x and z of Ry(angle) v for v = (v_x, v_y, 0) are (c v_x, −s v_x)
    vx = np.stack([model.r_1921[:, 0], model.r_21f[:, 0], model.r_69[:, 0], model.r_912[:, 0],
                   model.arm[:, _J21, 0]]).reshape(5, *(1,) * (theta.ndim - 2), 8)  # against (5, ..., 8)
    which = [1, 2, 3, 4, 2]  # e1: θ19, e2: σ, a6: θ6, a9: φ, w: σ
    ax, az = cos[which] * vx, -sin[which] * vx
    e1x, e2x, a6x, a9x, wx = ax
    e1z, e2z, a6z, a9z, wz = az
    s_x = g.r_19[:, 0] + e1x + e2x
    s_y = g.r_19[:, 1] + model.r_21f[:, 1]
    # b, c = Rz(θ2)ᵀ (ṗ, p̈)
    c2, s2 = cos[0], sin[0]
    bx = c2 * motion[..., 0] + s2 * motion[..., 1]
    by = c2 * motion[..., 1] - s2 * motion[..., 0]
    bz = motion[..., 2]
    # upper chain: θ̇2 from the y row, (θ̇19, σ̇) from the x and z rows
    det = e2z * e1x - e1z * e2x  # of [[e1_z, e2_z], [−e1_x, −e2_x]]
    td2 = by[0] / s_x
    td19, tds = _cramer(e1z, e2z, -e1x, -e2x, det, bx[0] + td2 * s_y, bz[0])
    sdx = td19 * e1z + tds * e2z  # ṡ_x (ṡ_y = 0)
    tdd2 = (by[1] - 2.0 * td2 * sdx + td2 * td2 * s_y) / s_x
    td19_2, tds_2 = td19 * td19, tds * tds
    tdd19, tdds = _cramer(e1z, e2z, -e1x, -e2x, det,
                          bx[1] + tdd2 * s_y + td2 * td2 * s_x + td19_2 * e1x + tds_2 * e2x,
                          bz[1] + td19_2 * e1z + tds_2 * e2z)
    # lower loop: (θ̇6, φ̇) and (θ̈6, φ̈)
    det6 = a9z * a6x - a6z * a9x  # of [[a6_z, a9_z], [−a6_x, −a9_x]]
    td6, tdp = _cramer(a6z, a9z, -a6x, -a9x, det6, td19 * e1z - tds * wz, -td19 * e1x + tds * wx)
    td6_2, tdp_2 = td6 * td6, tdp * tdp
    tdd6, tddp = _cramer(a6z, a9z, -a6x, -a9x, det6,
                         tdd19 * e1z - tdds * wz + td6_2 * a6x + tdp_2 * a9x - td19_2 * e1x + tds_2 * wx,
                         -tdd19 * e1x + tdds * wx + td6_2 * a6z + tdp_2 * a9z - td19_2 * e1z + tds_2 * wz)
    ok = ((np.abs(s_x) > _SINGULAR * np.abs(vx[1])) & (np.abs(det) > _SINGULAR * np.abs(vx[0] * vx[1]))
          & (np.abs(det6) > _SINGULAR * np.abs(vx[2] * vx[3])))
    if not ok.all():  # NaN fails too
        return None
    td = np.full(theta.shape, np.nan)
    tdd = np.full(theta.shape, np.nan)
    td[..., THETA2], td[..., THETA19], td[..., THETA21] = td2, td19, tds - td19
    td[..., THETA6], td[..., THETA9], td[..., THETA12] = td6, tdp - td6, tds - tdp
    tdd[..., THETA2], tdd[..., THETA19], tdd[..., THETA21] = tdd2, tdd19, tdds - tdd19
    tdd[..., THETA6], tdd[..., THETA9], tdd[..., THETA12] = tdd6, tddp - tdd6, tdds - tddp
    return LegRates(theta_dot=td, theta_ddot=tdd)

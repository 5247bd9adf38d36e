"""Fast path: the joint rates and accelerations of the controller's tick, only the six angles it reads.

The readable form is :func:`~octopod_ros.core.kinematics.rates.leg_rates_accelerations` (Silva Rico
2009, §2.3–2.4, eqs. 2.48–2.65, derived afresh by implicit differentiation of the position
solution of §2.2 with second-order jets; docs/decisions/octopod-kinematics-exact-rates.md). The
controller needs θ̇, θ̈ of θ2, θ19, θ21, θ6, θ12, θ9 once per tick at the measured configuration
(``spherical=False``). This module differentiates the same equations in the same order::

    θ2:  A = v, B = −u, C = C1                        (type T, eq. 2.21)
    θ19: A = −2 d20 X, B = 2 d20 Z, C = X² + Z² + d20² − d14²   (type T, eq. 2.26), X = u cθ2 + v sθ2 − d4
    θ21: θ = atan2(B, A), (A + d20, −B) = Rot(θ19) (X, Z)     (type P, eq. 2.28), σ = θ19 + θ21
    θ6:  A7, B7, C7 of eq. 2.43 (type T);  θ12: atan2(B8, A8) + σ (type P, eq. 2.44);  θ9 = σ − θ6 − θ12

with type T ``A cθ + B sθ + C = 0``: D = B cθ − A sθ, θ̇ = −(Ȧ cθ + Ḃ sθ + Ċ)/D,
θ̈ = −(Ä cθ + B̈ sθ + C̈ + 2θ̇ (Ḃ cθ − Ȧ sθ) + θ̇² C)/D; type P ``θ = atan2(B, A) + offset``:
θ̇ = (A Ḃ − B Ȧ)/N2, θ̈ = (A B̈ − B Ä)/N2 − 2 (A Ḃ − B Ȧ)(A Ȧ + B Ḃ)/N2² with N2 = A² + B² [D].
The jets (value, first and second derivative) are stacked on a leading axis of length 3, so one
array operation carries all three orders of a linear combination (A7, B7, C7, B8, A8 are linear in
the jets of cos and sin of θ19, σ, θ21, θ6); the products of jets are written out term by term
(the product rule), the rotated pair (A + d20, −B) by the derivatives of a rotation
(ẇ = Rot q̇ + θ̇ J w, ẅ = Rot q̈ + 2θ̇ J Rot q̇ + θ̈ J w − θ̇² w, J the quarter turn). No checks of
the inputs (the controller's own, already checked); where a denominator vanishes (|D| ≤
1e-12 √(A² + B²), A² + B² ≤ 1e-12) it returns None and the caller calls the readable form, whose
error names the leg and the angle.

Tested equal to the readable form to 1e-9 (test/octopod_ros/core/control/test_fast_paths.py);
docs/decisions/octopod-control-balance-cost.md.

# code         meaning                                                  unit    shape
# jets         (value, 1st, 2nd time derivative) on a leading axis      —       (3, ..., 8)
# theta_dot    θ̇ in IK order; θ̇15..17 NaN (not computed)                rad/s   (..., 8, 9)
# theta_ddot   θ̈ in IK order; θ̈15..17 NaN                               rad/s²  (..., 8, 9)
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.spatial import cross
from closed_chain_sim.core.types import F64

from ..kinematics.frames import ModuleAccel, ModuleTwist
from ..kinematics.ik import LegIK
from ..kinematics.rates import SINGULAR, LegRates
from ..model import OctopodModel
from ..params import THETA2, THETA6, THETA9, THETA12, THETA19, THETA21

__all__ = ['controller_rates']


def _trig(c: F64, s: F64, td: F64, tdd: F64) -> tuple[F64, F64]:
    """Stacked jets (3, ...) of cos θ and sin θ from cos θ, sin θ, θ̇, θ̈."""
    td2 = td * td
    cos = np.empty((3, *c.shape))
    sin = np.empty((3, *c.shape))
    cos[0], sin[0] = c, s
    cos[1], sin[1] = -s * td, c * td
    cos[2], sin[2] = -c * td2 - s * tdd, -s * td2 + c * tdd
    return cos, sin


def _type_t(A: F64, B: F64, C: F64, c: F64, s: F64) -> tuple[F64, F64, F64, F64]:
    """(θ̇, θ̈, D, A² + B²) of ``A cθ + B sθ + C = 0`` for stacked jets A, B, C (3, ...)."""
    L = A[1:] * c + B[1:] * s + C[1:]  # Ȧ c + Ḃ s + Ċ, Ä c + B̈ s + C̈
    D = B[0] * c - A[0] * s
    td = -L[0] / D
    tdd = -(L[1] + 2.0 * td * (B[1] * c - A[1] * s) + td * td * C[0]) / D
    return td, tdd, D, A[0] * A[0] + B[0] * B[0]


def _type_p(A: F64, B: F64) -> tuple[F64, F64, F64]:
    """(θ̇, θ̈, A² + B²) of ``θ = atan2(B, A)`` for stacked jets A, B (3, ...)."""
    N2 = A[0] * A[0] + B[0] * B[0]
    w = A[0] * B[1] - B[0] * A[1]
    td = w / N2
    tdd = (A[0] * B[2] - B[0] * A[2]) / N2 - 2.0 * w * (A[0] * A[1] + B[0] * B[1]) / (N2 * N2)
    return td, tdd, N2


def controller_rates(model: OctopodModel, ik: LegIK, tw: ModuleTwist, foot_vel: F64, acc: ModuleAccel,
                     foot_acc: F64) -> LegRates | None:
    """θ̇ and θ̈ (..., 8, 9) of θ2, θ19, θ21, θ6, θ12, θ9 (θ15..17 NaN), or None where singular.

    Args:
        model: the robot model.
        ik: the position solution (the controller's :func:`~.fast_ik.controller_ik`: theta, p, X, Z, R_c).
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
    w_b, a_b, q1, q2 = body[..., 0], body[..., 1], body[..., 2], body[..., 3]
    pd = q1 - cross(w_b, p)
    pdd = q2 - cross(a_b, p) - cross(w_b, q1 + pd)
    uvz = np.stack([p, pd, pdd])  # (3, ..., 8, 3): jets of u, v, Z (before their offsets)
    u, v, Z = uvz[..., 0], uvz[..., 1], uvz[..., 2]
    # θ2 (type T): A = v, B = −u, C = C1 (offsets of u, v enter the values only)
    c2, s2 = np.cos(theta[..., THETA2]), np.sin(theta[..., THETA2])
    u0, v0 = u[0] - g.d_x, v[0] - g.d_y
    L2 = v[1:] * c2 - u[1:] * s2  # Ȧ c + Ḃ s (Ċ = 0)
    D2 = -u0 * c2 - v0 * s2
    Fd = u[1] * c2 + v[1] * s2  # −(Ḃ c − Ȧ s)
    td2 = -L2[0] / D2
    tdd2 = -(L2[1] - 2.0 * td2 * Fd + td2 * td2 * model.C1) / D2
    # X = u cθ2 + v sθ2 − d4: its value is the IK's; Ẋ, Ẍ by the product rule
    E = v0 * c2 - u0 * s2
    X = np.empty((3, *c2.shape))
    X[0] = ik.X
    X[1] = Fd + td2 * E
    X[2] = u[2] * c2 + v[2] * s2 + 2.0 * td2 * L2[0] + tdd2 * E - td2 * td2 * (u0 * c2 + v0 * s2)
    Zj = np.empty((3, *c2.shape))
    Zj[0] = ik.Z
    Zj[1:] = Z[1:]
    # θ19 (type T): A2 = −2 d20 X, B2 = 2 d20 Z, C2 = X² + Z² + d20² − d14²
    C19 = np.empty((3, *c2.shape))
    C19[0] = X[0] * X[0] + Zj[0] * Zj[0] + (g.d20**2 - g.d14**2)
    C19[1] = 2.0 * (X[0] * X[1] + Zj[0] * Zj[1])
    C19[2] = 2.0 * (X[1] * X[1] + X[0] * X[2] + Zj[1] * Zj[1] + Zj[0] * Zj[2])
    c19, s19 = np.cos(theta[..., THETA19]), np.sin(theta[..., THETA19])
    td19, tdd19, D19, N19 = _type_t(-2.0 * g.d20 * X, 2.0 * g.d20 * Zj, C19, c19, s19)
    # θ21 (type P): (A + d20, −B) = Rot(θ19) (X, Z), differentiated as a rotated vector
    ra = X * c19 - Zj * s19  # Rot(θ19) applied to each order of (X, Z)
    rb = X * s19 + Zj * c19
    A21 = np.empty((3, *c2.shape))
    B21 = np.empty((3, *c2.shape))
    A21[0] = ra[0] - g.d20
    B21[0] = -rb[0]
    A21[1] = ra[1] - td19 * rb[0]
    B21[1] = -(rb[1] + td19 * ra[0])
    A21[2] = ra[2] - 2.0 * td19 * rb[1] - tdd19 * rb[0] - td19 * td19 * ra[0]
    B21[2] = -(rb[2] + 2.0 * td19 * ra[1] + tdd19 * ra[0] - td19 * td19 * rb[0])
    td21, tdd21, N21 = _type_p(A21, B21)
    sd, sdd = td19 + td21, tdd19 + tdd21  # σ = θ19 + θ21
    # jets of cos and sin of θ19, σ and θ21, then the linear A7, B7, C7 (eq. 2.43)
    q19, q21 = theta[..., THETA19], theta[..., THETA21]
    sigma = q19 + q21
    cos19, sin19 = _trig(c19, s19, td19, tdd19)
    cos_s, sin_s = _trig(np.cos(sigma), np.sin(sigma), sd, sdd)
    cos21 = _trig(np.cos(q21), np.sin(q21), td21, tdd21)[0]
    d7, d13, d18, d20 = g.d7, g.d13, g.d18, g.d20
    A7 = -2.0 * d7 * (d20 * cos19 - d13 * cos_s)
    B7 = -2.0 * d7 * (d20 * sin19 - d13 * sin_s)
    B7[0] -= 2.0 * d7 * d18
    C7 = -2.0 * d13 * d20 * cos21 + 2.0 * d18 * d20 * sin19 - 2.0 * d13 * d18 * sin_s
    C7[0] += model.C7_0
    c6, s6 = np.cos(theta[..., THETA6]), np.sin(theta[..., THETA6])
    td6, tdd6, D6, N6 = _type_t(A7, B7, C7, c6, s6)
    cos6, sin6 = _trig(c6, s6, td6, tdd6)
    # θ12 (type P with offset σ, eq. 2.44)
    B8 = -d20 * sin19 + d7 * sin6 + d13 * sin_s
    B8[0] -= d18
    A8 = d20 * cos19 - d7 * cos6 - d13 * cos_s
    td12, tdd12, N8 = _type_p(A8, B8)
    td12, tdd12 = td12 + sd, tdd12 + sdd
    tiny = SINGULAR**2  # |D| > SINGULAR √(A² + B²), compared squared, as the readable form
    ok = ((tiny * (u0 * u0 + v0 * v0) < D2 * D2) & (tiny * N19 < D19 * D19) & (tiny * N6 < D6 * D6)
          & (N21 > SINGULAR) & (N8 > SINGULAR))
    if not ok.all():
        return None
    td = np.full(theta.shape, np.nan)
    tdd = np.full(theta.shape, np.nan)
    td[..., THETA2], td[..., THETA19], td[..., THETA21], td[..., THETA6], td[..., THETA12] = td2, td19, td21, td6, td12
    tdd[..., THETA2], tdd[..., THETA19], tdd[..., THETA21] = tdd2, tdd19, tdd21
    tdd[..., THETA6], tdd[..., THETA12] = tdd6, tdd12
    td[..., THETA9] = sd - td6 - td12  # the angle closure θ6 + θ9 + θ12 = θ19 + θ21
    tdd[..., THETA9] = sdd - tdd6 - tdd12
    return LegRates(theta_dot=td, theta_ddot=tdd)

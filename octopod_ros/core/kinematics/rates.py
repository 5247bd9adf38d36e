"""Joint rates and accelerations of the 8 legs by exact implicit differentiation.

Silva Rico 2009, §2.3–2.4 (eqs. 2.48–2.65, Appendix C) differentiates each scalar position
equation in the order of the position solution. This module does the same derivation afresh rather
than transcribing the V/H terms of Appendix C, several of which are garbled in print
(docs/decisions/octopod-kinematics-exact-rates.md): every step of §2.2 is differentiated in closed form —

* type T, ``A cθ + B sθ + C = 0`` (θ2, θ19, θ6): with D = B cθ − A sθ (the thesis' V1, V11, V55),
  ``θ̇ = −(Ȧ cθ + Ḃ sθ + Ċ)/D`` and ``θ̈ = −(Ä cθ + B̈ sθ + C̈ + 2θ̇(Ḃ cθ − Ȧ sθ) + θ̇² C)/D``;
* type P, ``θ = atan2(B, A) + offset`` (θ21, θ12): with N2 = A² + B²,
  ``θ̇ = (A Ḃ − B Ȧ)/N2 + offset˙`` and ``θ̈ = (A B̈ − B Ä)/N2 − 2(A Ḃ − B Ȧ)(A Ȧ + B Ḃ)/N2² + offset¨``;
* θ9 by the angle closure θ6 + θ9 + θ12 = θ19 + θ21;
* the spherical joint from ``E_s q̇_s = −R_12ᵀ Ω7`` (frame 17i does not rotate), singular at cθ16 = 0.

The coefficients A, B, C are carried as second-order jets (value, first and second time
derivative), i.e. exact forward-mode differentiation of the same expressions as the position
solution (:mod:`.ik`).

# code        thesis            meaning                                         unit    shape
# foot_vel    ḋ_x0i..           world foot velocity (0 for stance)              m/s     (N, 8, 3)
# foot_acc    d̈_x0i..           world foot acceleration                         m/s²    (N, 8, 3)
# theta_dot   θ̇_ki              joint rates, IK_ORDER                           rad/s   (N, 8, 9)
# theta_ddot  θ̈_ki              joint accelerations, IK_ORDER                   rad/s²  (N, 8, 9)
# module_twists   ModuleTwist   (v_c, Ω) world axes (frames.module_twist from Euler rates)
# module_accs     ModuleAccel   (a_c, α) world axes (frames.module_accel from Euler accelerations)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import SingularityError
from closed_chain_sim.core.spatial import cross, rotate_back
from closed_chain_sim.core.types import F64, Bool
from closed_chain_sim.core.validate import checked_array

from ..model import OctopodModel, as_model
from ..params import (
    THETA2,
    THETA6,
    THETA9,
    THETA12,
    THETA15,
    THETA16,
    THETA17,
    THETA19,
    THETA21,
    OctopodParams,
)
from .frames import ModuleAccel, ModuleTwist
from .ik import LegIK

__all__ = ['GIMBAL_MARGIN', 'LegRates', 'leg_accelerations', 'leg_rates', 'leg_rates_accelerations']

SINGULAR = 1e-12
"""Relative size below which a type-T denominator D (or a type-P A² + B²) counts as zero."""
GIMBAL_MARGIN = 1e-6
"""|cθ16| below which the spherical-joint rates are singular (docs/decisions/octopod-kinematics-exact-rates.md)."""


class LegRates(NamedTuple):
    """Rates and accelerations of all legs (IK_ORDER on the last axis).

    Attributes:
        theta_dot: (..., 8, 9) [rad/s].
        theta_ddot: (..., 8, 9) [rad/s²].
    """

    theta_dot: F64
    theta_ddot: F64


def leg_rates(
    model: OctopodModel | OctopodParams,
    ik: LegIK,
    module_twists: ModuleTwist,
    foot_vel: ArrayLike,
    *,
    spherical: bool = True,
) -> F64:
    """Joint rates θ̇ (..., 8, 9) from the module twists and world foot velocities.

    The thesis' eqs. 2.48c–2.56c (V terms), derived afresh (module docstring).

    Args:
        model: the robot model or its description.
        ik: position solution (:func:`.ik.leg_ik`) of the same samples.
        module_twists: v_c (..., 2, 3) and omega (..., 2, 3), world axes (build from Euler rates
            with :func:`.frames.module_twist`).
        foot_vel: (..., 8, 3) world foot velocities (zero for stance feet).
        spherical: compute θ̇15, θ̇16, θ̇17 (singular at cθ16 = 0, the nominal stance is near it);
            with False those columns are NaN and no gimbal-lock check is made (the dynamics needs
            only θ2, θ6, θ9, θ12, θ19, θ21).

    Returns:
        θ̇ (..., 8, 9) in IK_ORDER [rad/s].

    Raises:
        ShapeError: shapes do not match ``ik`` or NaN/inf.
        SingularityError: a denominator (V1, V11, V55 of the type-T steps, A² + B² of the type-P
            steps) vanishes, or |cθ16| < GIMBAL_MARGIN with ``spherical=True``; names the leg.
    """
    return _differentiate(as_model(model), ik, module_twists, foot_vel, None, None, spherical).theta_dot


def leg_accelerations(
    model: OctopodModel | OctopodParams,
    ik: LegIK,
    module_twists: ModuleTwist,
    foot_vel: ArrayLike,
    module_accs: ModuleAccel,
    foot_acc: ArrayLike,
    *,
    spherical: bool = True,
) -> F64:
    """Joint accelerations θ̈ (..., 8, 9): the thesis' eqs. 2.57–2.65 (H and V terms), derived afresh.

    Args:
        model, ik, module_twists, foot_vel: as :func:`leg_rates`.
        module_accs: a_c (..., 2, 3) and alpha (..., 2, 3), world axes (from Euler accelerations
            with :func:`.frames.module_accel`).
        foot_acc: (..., 8, 3) world foot accelerations.

    Returns:
        θ̈ (..., 8, 9) in IK_ORDER [rad/s²].

    Raises:
        ShapeError, SingularityError: as :func:`leg_rates`.
    """
    return _differentiate(as_model(model), ik, module_twists, foot_vel, module_accs, foot_acc,
                          spherical).theta_ddot


def leg_rates_accelerations(
    model: OctopodModel | OctopodParams,
    ik: LegIK,
    module_twists: ModuleTwist,
    foot_vel: ArrayLike,
    module_accs: ModuleAccel,
    foot_acc: ArrayLike,
    *,
    spherical: bool = True,
) -> LegRates:
    """θ̇ and θ̈ in one pass (half the work of calling :func:`leg_rates` and :func:`leg_accelerations`).

    Raises:
        ShapeError, SingularityError: as :func:`leg_rates`.
    """
    return _differentiate(as_model(model), ik, module_twists, foot_vel, module_accs, foot_acc, spherical)


# ---------------------------------------------------------------------------- jets
class _J:
    """Second-order jet: a quantity with its first and second time derivative (value v, d, a)."""

    __slots__ = ('a', 'd', 'v')
    __array_ufunc__ = None  # ndarray (op) _J defers to the _J reflected operator

    def __init__(self, v: F64, d: F64, a: F64) -> None:
        self.v, self.d, self.a = v, d, a

    def __add__(self, o: _J | F64 | float) -> _J:
        if isinstance(o, _J):
            return _J(self.v + o.v, self.d + o.d, self.a + o.a)
        return _J(self.v + o, self.d, self.a)

    __radd__ = __add__

    def __neg__(self) -> _J:
        return _J(-self.v, -self.d, -self.a)

    def __sub__(self, o: _J | F64 | float) -> _J:
        if isinstance(o, _J):
            return _J(self.v - o.v, self.d - o.d, self.a - o.a)
        return _J(self.v - o, self.d, self.a)

    def __rsub__(self, o: F64 | float) -> _J:
        return _J(o - self.v, -self.d, -self.a)

    def __mul__(self, o: _J | F64 | float) -> _J:
        if isinstance(o, _J):  # product rule: (uw)˙ = u̇w + uẇ, (uw)¨ = üw + 2u̇ẇ + uẅ
            return _J(self.v * o.v, self.d * o.v + self.v * o.d, self.a * o.v + 2.0 * self.d * o.d + self.v * o.a)
        return _J(self.v * o, self.d * o, self.a * o)

    __rmul__ = __mul__


def _cos_sin(t: _J, c: F64 | None = None, s: F64 | None = None) -> tuple[_J, _J]:
    """Jets of cos t and sin t (``c``, ``s``: cos and sin of ``t.v`` if already known)."""
    c = np.cos(t.v) if c is None else c
    s = np.sin(t.v) if s is None else s
    cos = _J(c, -s * t.d, -c * t.d**2 - s * t.a)
    sin = _J(s, c * t.d, -s * t.d**2 + c * t.a)
    return cos, sin


def _singular(ok: Bool, D: F64, angle: str, what: str) -> None:
    """SingularityError naming the first leg (and sample) where ``ok`` is False."""
    if ok.all():
        return
    index = tuple(int(i) for i in np.argwhere(~ok)[0])
    sample = f' at sample {index[:-1]}' if len(index) > 1 else ''
    msg = (f'leg {index[-1] + 1} {angle}{sample}: {what} = {float(D[index]):.3g} vanishes '
           f'(singular configuration of the thesis §2.3 rate equations)')
    raise SingularityError(msg)


def _type_t(A: _J, B: _J, C: _J, theta: F64, angle: str) -> tuple[_J, _J, _J]:
    """θ̇, θ̈ of ``A cθ + B sθ + C = 0`` (type T, module docstring), with the cos/sin jets of θ."""
    c, s = np.cos(theta), np.sin(theta)
    D = B.v * c - A.v * s
    # |D| > SINGULAR √(A² + B²), compared squared
    _singular(SINGULAR**2 * (A.v * A.v + B.v * B.v) < D * D, D, angle, 'D = B cos - A sin')
    td = -(A.d * c + B.d * s + C.d) / D
    tdd = -(A.a * c + B.a * s + C.a + 2.0 * td * (B.d * c - A.d * s) + td * td * C.v) / D
    t = _J(theta, td, tdd)
    return (t, *_cos_sin(t, c, s))


def _type_p(B: _J, A: _J, theta: F64, offset: _J | None, angle: str) -> _J:
    """θ̇, θ̈ of ``θ = atan2(B, A) + offset`` (type P, module docstring)."""
    N2 = A.v * A.v + B.v * B.v
    _singular(np.abs(N2) > SINGULAR, N2, angle, 'A^2 + B^2')
    w = A.v * B.d - B.v * A.d
    td = w / N2
    tdd = (A.v * B.a - B.v * A.a) / N2 - 2.0 * w * (A.v * A.d + B.v * B.d) / N2**2
    if offset is not None:
        td, tdd = td + offset.d, tdd + offset.a
    return _J(theta, td, tdd)


# ---------------------------------------------------------------------------- the derivation
def _differentiate(
    model: OctopodModel,
    ik: LegIK,
    tw: ModuleTwist,
    foot_vel: ArrayLike,
    acc: ModuleAccel | None,
    foot_acc: ArrayLike | None,
    spherical: bool,
) -> LegRates:
    """θ̇, θ̈ of all legs (module docstring); without accelerations the inputs' are taken as 0."""
    theta = ik.theta
    lead = theta.shape[:-2]
    zeros = np.zeros((*lead, 8, 3))

    def arg(value: ArrayLike | None, tail: tuple[int, ...], name: str) -> F64 | None:
        return None if value is None else checked_array(value, tail, name, lead=lead, lead_of='ik.theta')

    v_c = checked_array(tw.v_c, (2, 3), 'module_twists.v_c', lead=lead, lead_of='ik.theta')
    om = checked_array(tw.omega, (2, 3), 'module_twists.omega', lead=lead, lead_of='ik.theta')
    fv = checked_array(foot_vel, (8, 3), 'foot_vel', lead=lead, lead_of='ik.theta')
    a_c = arg(None if acc is None else acc.a_c, (2, 3), 'module_accs.a_c')
    al = arg(None if acc is None else acc.alpha, (2, 3), 'module_accs.alpha')
    fa = arg(foot_acc, (8, 3), 'foot_acc')
    g, legs = model.geom, model.leg_module
    R = ik.R_c
    Om = om[..., legs, :]  # (..., 8, 3) Ω_j of each leg's module, world axes
    Al = zeros if al is None else al[..., legs, :]

    # Foot in the module frame and its derivatives (p = Rᵀ(d0 − x_c), ω^b = Rᵀ Ω, α^b = Rᵀ α):
    # ṗ = Rᵀ Δ̇ − ω^b × p,  p̈ = Rᵀ Δ̈ − ω^b × (Rᵀ Δ̇) − α^b × p − ω^b × ṗ.
    p = ik.p
    w_b = rotate_back(R, Om)
    a_b = rotate_back(R, Al)
    q1 = rotate_back(R, fv - v_c[..., legs, :])  # Rᵀ Δ̇
    pd = q1 - cross(w_b, p)
    delta_dd = (zeros if fa is None else fa) - (zeros if a_c is None else a_c[..., legs, :])
    pdd = rotate_back(R, delta_dd) - cross(w_b, q1) - cross(a_b, p) - cross(w_b, pd)
    u = _J(p[..., 0] - g.d_x, pd[..., 0], pdd[..., 0])
    v = _J(p[..., 1] - g.d_y, pd[..., 1], pdd[..., 1])
    Z = _J(p[..., 2] - g.d_z - g.d3 + g.d18, pd[..., 2], pdd[..., 2])
    zero = zeros[..., 0]

    # θ2 (type T, eq. 2.21): A1 = v, B1 = −u, C1 = d22 − d5.
    t2, c2, s2 = _type_t(v, -u, _J(model.C1 + zero, zero, zero), theta[..., THETA2], 'theta2')
    X = u * c2 + v * s2 - g.d4
    # θ19 (type T, eq. 2.26).
    A2 = -2.0 * g.d20 * X
    B2 = 2.0 * g.d20 * Z
    C2 = X * X + Z * Z + (g.d20**2 - g.d14**2)
    t19, c19, s19 = _type_t(A2, B2, C2, theta[..., THETA19], 'theta19')
    # θ21 (type P, eq. 2.28).
    t21 = _type_p(-(X * s19 + Z * c19), X * c19 - Z * s19 - g.d20, theta[..., THETA21], None, 'theta21')
    sigma = t19 + t21
    cs, ss = _cos_sin(sigma)
    c21, _ = _cos_sin(t21)
    # θ6 (type T, eq. 2.43).
    d7, d13, d18, d20 = g.d7, g.d13, g.d18, g.d20
    A7 = -2.0 * d7 * (d20 * c19 - d13 * cs)
    B7 = -2.0 * d7 * (d18 + d20 * s19 - d13 * ss)
    C7 = model.C7_0 - 2.0 * d13 * d20 * c21 + 2.0 * d18 * d20 * s19 - 2.0 * d13 * d18 * ss
    t6, c6, s6 = _type_t(A7, B7, C7, theta[..., THETA6], 'theta6')
    # θ12 (type P with offset σ, eq. 2.44).
    B8 = -d18 - d20 * s19 + d7 * s6 + d13 * ss
    A8 = d20 * c19 - d7 * c6 - d13 * cs
    t12 = _type_p(B8, A8, theta[..., THETA12], sigma, 'theta12')

    td = np.empty_like(theta)
    tdd = np.empty_like(theta)
    for i, jet in ((THETA2, t2), (THETA19, t19), (THETA21, t21), (THETA6, t6), (THETA12, t12)):
        td[..., i], tdd[..., i] = jet.d, jet.a
    # θ9 by the angle closure θ6 + θ9 + θ12 = θ19 + θ21.
    td[..., THETA9] = sigma.d - t6.d - t12.d
    tdd[..., THETA9] = sigma.a - t6.a - t12.a
    if not spherical:
        td[..., [THETA15, THETA16, THETA17]] = np.nan
        tdd[..., [THETA15, THETA16, THETA17]] = np.nan
        return LegRates(theta_dot=td, theta_ddot=tdd)
    d15, d16, d17, a15, a16, a17 = _spherical_rates(ik, theta, Om, Al, t2, sigma, cs, ss)
    td[..., THETA15], td[..., THETA16], td[..., THETA17] = d15, d16, d17
    tdd[..., THETA15], tdd[..., THETA16], tdd[..., THETA17] = a15, a16, a17
    return LegRates(theta_dot=td, theta_ddot=tdd)


def _spherical_rates(ik: LegIK, theta: F64, Om: F64, Al: F64, t2: _J, sigma: _J, cs: _J,
                     ss: _J) -> tuple[F64, F64, F64, F64, F64, F64]:
    """θ̇15..17 and θ̈15..17 from ``E_s q̇_s = −R_12ᵀ Ω7``, ``E_s q̈_s = −R_12ᵀ α7 − Ė_s q̇_s``.

    In the axes of frame 12i: Ω7 = Ω_j + θ̇2 k2 + σ̇ j2 and
    α7 = α_j + θ̈2 k2 + Ω_j × θ̇2 k2 + σ̈ j2 + Ω3 × σ̇ j2 with Ω3 = Ω_j + θ̇2 k2, where
    R_12ᵀ k2 = (−sσ, 0, cσ) and R_12ᵀ j2 = e2 because R_12 = R_c Rz(θ2) Ry(σ) (k2 = z of c_j,
    j2 = y of 2i). The cross products are written out per component.
    """
    w = rotate_back(ik.R_12, Om)  # R_12ᵀ Ω_j
    al = rotate_back(ik.R_12, Al)  # R_12ᵀ α_j
    w0, w1, w2 = w[..., 0], w[..., 1], w[..., 2]
    sd = sigma.d
    h0, h2 = -t2.d * ss.v, t2.d * cs.v  # θ̇2 R_12ᵀ k2 (its y component is 0)
    W = (-(w0 + h0), -(w1 + sd), -(w2 + h2))  # −R_12ᵀ Ω7
    Wa = (-(al[..., 0] - t2.a * ss.v + w1 * h2 - (w2 + h2) * sd),  # −R_12ᵀ α7
          -(al[..., 1] + sigma.a + w2 * h0 - w0 * h2),
          -(al[..., 2] + t2.a * cs.v - w1 * h0 + (w0 + h0) * sd))
    q15, q16 = theta[..., THETA15], theta[..., THETA16]
    c15, s15, c16, s16 = np.cos(q15), np.sin(q15), np.cos(q16), np.sin(q16)
    _singular(np.abs(c16) > GIMBAL_MARGIN, c16, 'theta16',
              'cos(theta16) (spherical-joint gimbal lock, |cos| < GIMBAL_MARGIN)')

    def solve_es(r0: F64, r1: F64, r2: F64) -> tuple[F64, F64, F64]:
        """E_s⁻¹ r for E_s = [e1 | (0, c15, s15) | (s16, −s15 c16, c15 c16)], det E_s = cθ16."""
        x16 = r1 * c15 + r2 * s15
        x17 = (r2 * c15 - r1 * s15) / c16
        return r0 - x17 * s16, x16, x17

    d15, d16, d17 = solve_es(*W)
    # Ė_s q̇_s = θ̇16 θ̇15 (e1 × col2) + θ̇17 (ρ × col3), ρ = θ̇15 e1 + θ̇16 col2,
    # e1 × col2 = (0, −s15, c15), col3 = (s16, −s15 c16, c15 c16); per component.
    rho0, rho1, rho2 = d15, d16 * c15, d16 * s15
    k0, k1, k2 = s16, -s15 * c16, c15 * c16
    e = d16 * d15
    E0 = d17 * (rho1 * k2 - rho2 * k1)
    E1 = -e * s15 + d17 * (rho2 * k0 - rho0 * k2)
    E2 = e * c15 + d17 * (rho0 * k1 - rho1 * k0)
    a15, a16, a17 = solve_es(Wa[0] - E0, Wa[1] - E1, Wa[2] - E2)
    return d15, d16, d17, a15, a16, a17

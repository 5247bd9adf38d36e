"""Joint rates and accelerations of the 8 legs by exact implicit differentiation (spec octopod §3.2).

Not a transcription of Appendix C (Q13): every step of the position solution (§2) is differentiated
in closed form — type T (``A cθ + B sθ + C = 0``: θ2, θ19, θ6), type P (``θ = atan2(B, A) + offset``:
θ21, θ12), the angle closure (θ9), and the spherical joint from ``E_s q̇_s = −R_12ᵀ Ω_7`` (§3.2
"alternative", singular at cθ16 = 0). The coefficients A, B, C are propagated with second-order
jets (value, first and second time derivative), i.e. exact forward-mode differentiation.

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
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ShapeError, SingularityError
from closed_chain_sim.core.spatial import cross as _cross
from closed_chain_sim.core.validate import as_array, check_shape

from .frames import ModuleAccel, ModuleTwist
from .ik import LegIK, all_true, check_finite_fast, leg_constants, mtv
from .params import (
    LEG_MODULE,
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

F64 = NDArray[np.float64]
_LEG_MODULE = np.array(LEG_MODULE)
_SINGULAR = 1e-12
_SINGULAR_0D, _SINGULAR2 = np.array(_SINGULAR), np.array(_SINGULAR**2)  # 0-d: cheaper operands
GIMBAL_MARGIN = 1e-6
"""|cθ16| below which the spherical-joint rates are singular (Q14)."""
_GIMBAL_0D = np.array(GIMBAL_MARGIN)

__all__ = ['LegRates', 'leg_accelerations', 'leg_rates', 'leg_rates_accelerations']


class LegRates(NamedTuple):
    """Rates and accelerations of all legs (IK_ORDER on the last axis).

    Attributes:
        theta_dot: (..., 8, 9) [rad/s].
        theta_ddot: (..., 8, 9) [rad/s²].
    """

    theta_dot: F64
    theta_ddot: F64


def leg_rates(
    params: OctopodParams,
    ik: LegIK,
    module_twists: ModuleTwist,
    foot_vel: ArrayLike,
    *,
    spherical: bool = True,
) -> F64:
    """Joint rates θ̇ (..., 8, 9) from the module twists and world foot velocities (spec §3.2).

    Equivalent to the thesis' eqs. 2.48c–2.56c (V terms), derived afresh (Q13).

    Args:
        params: robot description.
        ik: position solution (:func:`leg_ik`) of the same samples.
        module_twists: v_c (..., 2, 3) and omega (..., 2, 3), world axes (build from Euler rates
            with :func:`frames.module_twist`).
        foot_vel: (..., 8, 3) world foot velocities (zero for stance feet).
        spherical: compute θ̇15, θ̇16, θ̇17 (singular at cθ16 = 0, the nominal stance is near it);
            with False those columns are NaN and no gimbal-lock check is made (the dynamics needs
            only θ2, θ6, θ9, θ12, θ19, θ21, spec §3.2 caveat 3).

    Returns:
        θ̇ (..., 8, 9) in IK_ORDER [rad/s].

    Raises:
        ShapeError: shapes do not match ``ik`` or NaN/inf.
        SingularityError: a denominator of §3.1 (V1, V11, V55 of the type-T steps, A² + B² of the
            type-P steps) vanishes, or |cθ16| < GIMBAL_MARGIN with ``spherical=True``; names the leg.
    """
    return _propagate(params, ik, module_twists, foot_vel, None, None, spherical).theta_dot


def leg_accelerations(
    params: OctopodParams,
    ik: LegIK,
    module_twists: ModuleTwist,
    foot_vel: ArrayLike,
    module_accs: ModuleAccel,
    foot_acc: ArrayLike,
    *,
    spherical: bool = True,
) -> F64:
    """Joint accelerations θ̈ (..., 8, 9) (spec §3.2: second derivatives of the same steps).

    Equivalent to the thesis' eqs. 2.57–2.65 (H and V terms), derived afresh (Q13).

    Args:
        params, ik, module_twists, foot_vel: as :func:`leg_rates`.
        module_accs: a_c (..., 2, 3) and alpha (..., 2, 3), world axes (from Euler accelerations
            with :func:`frames.module_accel`).
        foot_acc: (..., 8, 3) world foot accelerations.

    Returns:
        θ̈ (..., 8, 9) in IK_ORDER [rad/s²].

    Raises:
        ShapeError, SingularityError: as :func:`leg_rates`.
    """
    return _propagate(params, ik, module_twists, foot_vel, module_accs, foot_acc, spherical).theta_ddot


def leg_rates_accelerations(
    params: OctopodParams,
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
    return _propagate(params, ik, module_twists, foot_vel, module_accs, foot_acc, spherical)


# ---------------------------------------------------------------------------- jets
class _J:
    """Second-order jet (value, first, second time derivative), exact forward-mode AD."""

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
        if isinstance(o, _J):  # 2 d ẇ as (d + d) ẇ: the same bits, no Python-float operand
            return _J(self.v * o.v, self.d * o.v + self.v * o.d,
                      self.a * o.v + (self.d + self.d) * o.d + self.v * o.a)
        return _J(self.v * o, self.d * o, self.a * o)

    __rmul__ = __mul__


def _trig(t: _J, c: F64, s: F64) -> tuple[_J, _J]:
    """Jets of cos t and sin t, given c = cos t.v and s = sin t.v."""
    d2 = t.d * t.d
    ns = -s
    return (_J(c, ns * t.d, (-c) * d2 - s * t.a), _J(s, c * t.d, ns * d2 + c * t.a))


def _cos_sin(t: _J) -> tuple[_J, _J]:
    return _trig(t, np.cos(t.v), np.sin(t.v))


def _singular(ok: NDArray[np.bool_], D: F64, angle: str, what: str) -> None:
    """SingularityError naming the first leg (and sample) where ``ok`` is False."""
    if all_true(ok):
        return
    index = tuple(int(i) for i in np.argwhere(~ok)[0])
    sample = f' at sample {index[:-1]}' if len(index) > 1 else ''
    msg = (f'leg {index[-1] + 1} {angle}{sample}: {what} = {float(D[index]):.3g} vanishes '
           f'(singular configuration, spec §3.1/§3.2)')
    raise SingularityError(msg)


def _type_t(A: _J, B: _J, C: _J, theta: F64, angle: str) -> tuple[_J, _J, _J]:
    """θ̇, θ̈ of A cθ + B sθ + C = 0 (spec §3.2 type T), D = B cθ − A sθ; also the cos/sin jets."""
    c, s = np.cos(theta), np.sin(theta)
    D = B.v * c - A.v * s
    # |D| > 1e-12 √(A² + B²), squared (no hypot: only a threshold)
    _singular(_SINGULAR2 * (A.v * A.v + B.v * B.v) < D * D, D, angle, 'D = B cos - A sin')
    td = -(A.d * c + B.d * s + C.d) / D
    tdd = -(A.a * c + B.a * s + C.a + (td + td) * (B.d * c - A.d * s) + td * td * C.v) / D
    t = _J(theta, td, tdd)
    return (t, *_trig(t, c, s))


def _type_p(B: _J, A: _J, theta: F64, offset: _J | None, angle: str) -> _J:
    """θ̇, θ̈ of θ = atan2(B, A) + offset (spec §3.2 type P)."""
    N2 = A.v * A.v + B.v * B.v
    _singular(np.abs(N2) > _SINGULAR_0D, N2, angle, 'A^2 + B^2')
    w = A.v * B.d - B.v * A.d
    td = w / N2
    tdd = (A.v * B.a - B.v * A.a) / N2 - (w + w) * (A.v * A.d + B.v * B.d) / (N2 * N2)
    if offset is not None:
        td, tdd = td + offset.d, tdd + offset.a
    return _J(theta, td, tdd)




def _input(value: ArrayLike | None, tail: tuple[int, ...], lead: tuple[int, ...], name: str) -> F64 | None:
    if value is None:
        return None
    arr = as_array(value, name)
    check_shape(arr, tail, name)
    if arr.shape[: arr.ndim - len(tail)] != lead:
        msg = (f'{name}: expected leading shape {lead} (that of ik.theta {(*lead, 8, 9)}), '
               f'got {arr.shape}')
        raise ShapeError(msg)
    check_finite_fast(arr, name)
    return arr


def _propagate(
    params: OctopodParams,
    ik: LegIK,
    tw: ModuleTwist,
    foot_vel: ArrayLike,
    acc: ModuleAccel | None,
    foot_acc: ArrayLike | None,
    spherical: bool,
) -> LegRates:
    theta = ik.theta
    lead = theta.shape[:-2]
    v_c = _input(tw.v_c, (2, 3), lead, 'module_twists.v_c')
    om = _input(tw.omega, (2, 3), lead, 'module_twists.omega')
    fv = _input(foot_vel, (8, 3), lead, 'foot_vel')
    a_c = _input(None if acc is None else acc.a_c, (2, 3), lead, 'module_accs.a_c')
    al = _input(None if acc is None else acc.alpha, (2, 3), lead, 'module_accs.alpha')
    fa = _input(foot_acc, (8, 3), lead, 'foot_acc')
    zeros = np.zeros((*lead, 8, 3))
    g = params.geom
    k = leg_constants(params)
    R = ik.R_c
    lm = _LEG_MODULE
    Om = om.take(lm, axis=-2)
    Al = zeros if al is None else al.take(lm, axis=-2)  # (..., 8, 3) world

    # Foot in the module frame and its derivatives (spec §3.2 "input derivatives").
    p = ik.p
    wb = mtv(R, Om)
    ab = mtv(R, Al)
    q1 = mtv(R, fv - v_c.take(lm, axis=-2))
    pd = q1 - _cross(wb, p)
    fa_rel = (zeros if fa is None else fa) - (zeros if a_c is None else a_c.take(lm, axis=-2))
    pdd = mtv(R, fa_rel) - _cross(wb, q1) - _cross(ab, p) - _cross(wb, pd)
    uvz = p - k.off  # p − (d_x, d_y, d_z)
    u = _J(uvz[..., 0], pd[..., 0], pdd[..., 0])
    v = _J(uvz[..., 1], pd[..., 1], pdd[..., 1])
    Z = _J(uvz[..., 2] - g.d3 + g.d18, pd[..., 2], pdd[..., 2])
    zero = zeros[..., 0]

    # θ2 (type T): A1 = v, B1 = −u, C1 = d22 − d5.
    t2, c2, s2 = _type_t(v, -u, _J(k.C1 + zero, zero, zero), theta[..., THETA2], 'theta2')
    X = u * c2 + v * s2 - g.d4
    # θ19 (type T).
    t19, c19, s19 = _type_t(k.m2d20 * X, k.p2d20 * Z, X * X + Z * Z + (k.d20sq - k.d14sq),
                            theta[..., THETA19], 'theta19')
    # θ21 (type P): atan2(−(X s19 + Z c19), X c19 − Z s19 − d20).
    t21 = _type_p(-(X * s19 + Z * c19), X * c19 - Z * s19 - g.d20, theta[..., THETA21], None, 'theta21')
    sig = t19 + t21
    cs, ss = _cos_sin(sig)
    c21, _ = _cos_sin(t21)
    # θ6 (type T), eq. 2.43.
    d7, d13, d18, d20 = g.d7, g.d13, g.d18, g.d20
    A7 = k.m2d7 * (d20 * c19 - d13 * cs)
    B7 = k.m2d7 * (d18 + d20 * s19 - d13 * ss)
    C7 = k.C7 + k.mk21 * c21 + k.k19 * s19 + k.mkss * ss
    t6, c6, s6 = _type_t(A7, B7, C7, theta[..., THETA6], 'theta6')
    # θ12 (type P, offset σ), eq. 2.44.
    t12 = _type_p(k.md18 - d20 * s19 + d7 * s6 + d13 * ss, d20 * c19 - d7 * c6 - d13 * cs,
                  theta[..., THETA12], sig, 'theta12')

    td = np.empty_like(theta)
    tdd = np.empty_like(theta)
    for i, jet in ((THETA2, t2), (THETA19, t19), (THETA21, t21), (THETA6, t6), (THETA12, t12)):
        td[..., i], tdd[..., i] = jet.d, jet.a
    # θ9 by the angle closure θ6 + θ9 + θ12 = θ19 + θ21.
    td[..., THETA9] = sig.d - t6.d - t12.d
    tdd[..., THETA9] = sig.a - t6.a - t12.a
    if not spherical:
        td[..., [THETA15, THETA16, THETA17]] = np.nan
        tdd[..., [THETA15, THETA16, THETA17]] = np.nan
        return LegRates(theta_dot=td, theta_ddot=tdd)

    # Spherical joint: E_s q̇_s = −R_12ᵀ Ω7, frame 17i fixed (spec §3.2 alternative), in the
    # axes of frame 12i: Ω7 = Ω_j + θ̇2 k2 + σ̇ j2, α7 = α_j + θ̈2 k2 + Ω_j × θ̇2 k2 + σ̈ j2 + Ω3 × σ̇ j2,
    # Ω3 = Ω_j + θ̇2 k2, with R_12ᵀ k2 = (−sσ, 0, cσ) and R_12ᵀ j2 = e2 as R_12 = R_c Rz(θ2) Ry(σ)
    # (k2 = z of c_j, j2 = y of 2i); the cross products are written out per component.
    wj = mtv(ik.R_12, Om)  # R_12ᵀ Ω_j
    aj = mtv(ik.R_12, Al)  # R_12ᵀ α_j
    w0, w1, w2 = wj[..., 0], wj[..., 1], wj[..., 2]
    sd = sig.d
    h0, h2 = -t2.d * ss.v, t2.d * cs.v  # θ̇2 R_12ᵀ k2 (its y component is 0)
    W = (-(w0 + h0), -(w1 + sd), -(w2 + h2))  # −R_12ᵀ Ω7
    Wa = (-(aj[..., 0] - t2.a * ss.v + w1 * h2 - (w2 + h2) * sd),  # −R_12ᵀ α7
          -(aj[..., 1] + sig.a + w2 * h0 - w0 * h2),
          -(aj[..., 2] + t2.a * cs.v - w1 * h0 + (w0 + h0) * sd))
    q15, q16 = theta[..., THETA15], theta[..., THETA16]
    c15, s15, c16, s16 = np.cos(q15), np.sin(q15), np.cos(q16), np.sin(q16)
    _singular(np.abs(c16) > _GIMBAL_0D, c16, 'theta16',
              'cos(theta16) (spherical-joint gimbal lock, |cos| < GIMBAL_MARGIN)')

    def solve_es(w0: F64, w1: F64, w2: F64) -> tuple[F64, F64, F64]:
        # E_s = [e1 | (0, c15, s15) | (s16, −s15 c16, c15 c16)], det E_s = cθ16.
        d16 = w1 * c15 + w2 * s15
        d17 = (w2 * c15 - w1 * s15) / c16
        return w0 - d17 * s16, d16, d17

    d15, d16, d17 = solve_es(*W)
    # Ė_s q̇_s = θ̇16 θ̇15 (e1 × col2) + θ̇17 (rot × col3), rot = θ̇15 e1 + θ̇16 col2,
    # e1 × col2 = (0, −s15, c15), col3 = (s16, −s15 c16, c15 c16); written out per component.
    r0, r1, r2 = d15, d16 * c15, d16 * s15
    k0, k1, k2_ = s16, -s15 * c16, c15 * c16
    e = d16 * d15
    E0 = d17 * (r1 * k2_ - r2 * k1)
    E1 = -e * s15 + d17 * (r2 * k0 - r0 * k2_)
    E2 = e * c15 + d17 * (r0 * k1 - r1 * k0)
    a15, a16, a17 = solve_es(Wa[0] - E0, Wa[1] - E1, Wa[2] - E2)
    td[..., THETA15], td[..., THETA16], td[..., THETA17] = d15, d16, d17
    tdd[..., THETA15], tdd[..., THETA16], tdd[..., THETA17] = a15, a16, a17
    return LegRates(theta_dot=td, theta_ddot=tdd)

"""Closed-form inverse kinematics of the 8 legs (spec octopod §2, thesis §2.2, eqs. 2.19–2.47).

Order of solution (thesis): θ2, θ19, θ21, θ16, θ15, θ17, θ6, θ12, θ9 = :data:`IK_ORDER`; every
``A cθ + B sθ + C = 0`` is solved with atan2 (spec §2.0, Q3). Root choices are parameters
(:class:`OctopodParams` ``theta2_root``, ``theta19_root``, ``theta6_mode``, ``theta16_policy``, Q2).

# code      thesis        meaning                                              unit  shape
# feet      d0 = d_x0i..  world foot-tip positions (origin of 17i)              m     (N, 8, 3)
# p         a·(d0 − x_c)  foot in the module frame c_j                          m     (N, 8, 3)
# u, v      c_2i, c_3i    p_x − d_x, p_y − d_y                                  m     (N, 8)
# Z         c_1i          p_z − d_z − d3 + d18 (foot height over joint 19)      m     (N, 8)
# X         —             in-plane reach from joint 19 along x_2i               m     (N, 8)
# sigma     θ19 + θ21     foot-link pitch in the leg plane                      rad   (N, 8)
# M         Cm·Ry(−θ21)   Rx(θ15) Ry(θ16) Rz(θ17) = (R_12i^0)ᵀ                  —     (N, 8, 3, 3)
# theta     θ_ki          joint angles, last axis in IK_ORDER                   rad   (N, 8, 9)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import BranchJumpError, ShapeError, UnreachableError
from closed_chain_sim.core.validate import as_array, check_finite, check_shape

from .frames import ModuleState
from .params import (
    IK_ORDER,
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
TWO_PI = 2.0 * np.pi
_LEG_MODULE = np.array(LEG_MODULE)
_EYE3 = np.eye(3)
# 0-d array operands: a Python float operand costs a scalar conversion per numpy call
_ONE, _MONE, _LIM = np.array(1.0), np.array(-1.0), np.array(1.0 + 1e-12)
_PI, _TWO_PI, _ZERO = np.array(np.pi), np.array(TWO_PI), np.array(0.0)

__all__ = ['IK_ORDER', 'LegIK', 'check_module_state', 'leg_ik', 'reach_margin', 'wrap']

_BOUNDS = {
    'theta2': 'the foot lies inside the circle of radius |d5 - d22| about the hip axis (lateral offset)',
    'theta19': 'the distance from joint 19 to the foot is outside [|d20 - d14|, d20 + d14]',
    'theta6': 'the five-bar cannot be assembled: |J6 - J12| is outside [|d7 - d10|, d7 + d10]',
}
_EQ = {'theta2': 'eq. 2.21', 'theta19': 'eq. 2.26', 'theta6': 'eq. 2.43'}


class LegIK(NamedTuple):
    """Result of :func:`leg_ik` (one sample: no leading axis; batch: leading axis N).

    Attributes:
        theta: (..., 8, 9) joint angles in :data:`IK_ORDER` [rad]; wrapped to (−π, π] for
            independent samples, unwrapped along axis 0 with ``trajectory=True`` or ``previous``.
        p: (..., 8, 3) foot position in the module frame c_j [m].
        X: (..., 8) in-plane reach from the joint-19 axis along x_2i [m].
        Z: (..., 8) foot height over the joint-19 axis along z_2i [m].
        R_c: (..., 8, 3, 3) rotation of the leg's module ``R_cj^0``.
        R_12: (..., 8, 3, 3) world rotation of the foot link (body 7i, frame 12i),
            ``R_cj^0 Rz(θ2) Ry(θ19 + θ21)``; ``R_17^12 = R_12ᵀ`` (spec §2.4, Q14).
        margin: (..., 8, 3) ``1 − |C|/√(A² + B²)`` of the θ2, θ19, θ6 equations (0 = workspace
            boundary / the two roots meet).
        c16_sign: (..., 8) sign of cθ16 used (+1 under the thesis policy).
    """

    theta: F64
    p: F64
    X: F64
    Z: F64
    R_c: F64
    R_12: F64
    margin: F64
    c16_sign: F64


def wrap(a: ArrayLike) -> F64:
    """Wrap angles to (−π, π]."""
    return _PI - np.mod(_PI - np.asarray(a, dtype=np.float64), _TWO_PI)


_SMALL = 64
"""Up to this many entries (one sample) a Python list beats a numpy reduction."""


def all_true(mask: NDArray[np.bool_]) -> bool:
    """``mask.all()``, via a list for one sample (a numpy reduction costs more than 64 bools)."""
    return all(mask.ravel().tolist()) if mask.size <= _SMALL else bool(mask.all())


def mtv(R: F64, x: F64) -> F64:
    """Rᵀ x for (..., 3, 3), (..., 3): einsum for batches, matmul for one sample (the same sums)."""
    if R.ndim > 3:
        return np.einsum('...ji,...j->...i', R, x)
    return (x[..., None, :] @ R)[..., 0, :]


def check_finite_fast(arr: F64, name: str) -> None:
    """:func:`check_finite` with a one-sum fast path (the sum of finite values is finite or
    overflows to ±inf; only then, or for NaN/inf, are the entries scanned for the message)."""
    total = sum(arr.ravel().tolist()) if arr.size <= _SMALL else arr.sum()
    if not math.isfinite(total):
        check_finite(arr, name)


class _Consts(NamedTuple):
    """Per-leg constants of the IK and rate equations, computed once per ``params.geom``."""

    off: F64  # (8, 3) (d_x, d_y, d_z): p − off = (u, v, Z + d3 − d18)
    C1: F64  # d22 − d5, eq. 2.20
    m2d20: F64  # −2 d20 (A of eq. 2.26)
    p2d20: F64  # 2 d20 (B of eq. 2.26)
    d20sq: F64  # d20²
    d14sq: F64  # d14²
    m2d7: F64  # −2 d7 (A7, B7 of eq. 2.43)
    C7: F64  # d7² + d13² + d18² + d20² − d10² (C7 without the angle terms)
    k21: F64  # 2 d13 d20
    k19: F64  # 2 d18 d20
    kss: F64  # 2 d13 d18
    mk21: F64  # −2 d13 d20
    mkss: F64  # −2 d13 d18
    md18: F64  # −d18


_CONSTS: dict[int, tuple[object, _Consts]] = {}


def leg_constants(params: OctopodParams) -> _Consts:
    """The :class:`_Consts` of ``params`` (cached by identity of the read-only ``params.geom``)."""
    g = params.geom
    hit = _CONSTS.get(id(g))
    if hit is not None and hit[0] is g:
        return hit[1]
    d7, d10, d13, d14, d18, d20 = g.d7, g.d10, g.d13, g.d14, g.d18, g.d20
    out = _Consts(
        off=np.stack([g.d_x, g.d_y, g.d_z], axis=-1), C1=g.d22 - g.d5,
        m2d20=-2.0 * d20, p2d20=2.0 * d20, d20sq=d20**2, d14sq=d14**2, m2d7=-2.0 * d7,
        C7=d7**2 + d13**2 + d18**2 + d20**2 - d10**2,
        k21=2.0 * d13 * d20, k19=2.0 * d18 * d20, kss=2.0 * d13 * d18,
        mk21=-2.0 * d13 * d20, mkss=-2.0 * d13 * d18, md18=-d18)
    for arr in out:
        arr.setflags(write=False)
    if len(_CONSTS) > 16:  # a handful of descriptions per process; never grows without bound
        _CONSTS.clear()
    _CONSTS[id(g)] = (g, out)
    return out


def check_module_state(modules: ModuleState, lead: tuple[int, ...] | None = None) -> tuple[F64, F64]:
    """Validate a ModuleState (shapes (..., 2, 3) / (..., 2, 3, 3), finite, R orthonormal).

    Returns:
        (x_c, R) as float arrays.

    Raises:
        ShapeError: wrong shape, leading shape different from ``lead``, NaN/inf, or R not a rotation.
    """
    x_c = as_array(modules.x_c, 'module_states.x_c')
    R = as_array(modules.R, 'module_states.R')
    check_shape(x_c, (2, 3), 'module_states.x_c')
    check_shape(R, (2, 3, 3), 'module_states.R')
    if lead is not None and (x_c.shape[:-2] != lead or R.shape[:-3] != lead):
        msg = (f'module_states: leading shape {x_c.shape[:-2]} / {R.shape[:-3]} does not match the '
               f'feet leading shape {lead}; hint: one sample has no leading axis, N samples have (N, ...)')
        raise ShapeError(msg)
    check_finite_fast(x_c, 'module_states.x_c')
    check_finite_fast(R, 'module_states.R')
    err = np.abs(np.matmul(R.swapaxes(-1, -2), R) - _EYE3)
    if not all_true(err <= 1e-9):
        index = tuple(int(i) for i in np.argwhere(err > 1e-9)[0][:-2])
        msg = f'module_states.R: not a rotation matrix at index {index} (|RᵀR − I| > 1e-9)'
        raise ShapeError(msg)
    return x_c, R


def _ratio(A: F64, B: F64, C: F64) -> F64:
    """−C / √(A² + B²) of ``A cθ + B sθ + C = 0`` (NaN/inf where A = B = 0)."""
    h = np.hypot(A, B)
    if all_true(h > _ZERO):  # the usual case, without the cost of an errstate context
        return -C / h
    with np.errstate(divide='ignore', invalid='ignore'):
        return -C / h


def _unreachable(ratio: F64, angle: str) -> UnreachableError:
    """The UnreachableError of the first index where |ratio| > 1 (or NaN), naming the leg."""
    bad = ~(np.abs(ratio) <= 1.0 + 1e-12)
    index = tuple(int(i) for i in np.argwhere(bad)[0])
    leg = index[-1] + 1
    sample = f' sample {index[:-1]}' if len(index) > 1 else ''
    where = f'leg {leg} {angle} ({_EQ[angle]}){sample}'
    return UnreachableError(where, index=index, ratio=float(ratio[index]), detail=_BOUNDS[angle])


def _solve(A: F64, B: F64, C: F64, sign: int, angle: str) -> tuple[F64, F64, F64, F64]:
    """Root ``sign`` of A cθ + B sθ + C = 0 with its parts; UnreachableError names the leg.

    Returns:
        (θ, δ, ±acos, margin): θ = δ + (±acos) is the chosen root, δ − (±acos) the other one,
        δ = atan2(B, A), margin = 1 − |C|/√(A² + B²).
    """
    ratio = _ratio(A, B, C)
    a = np.abs(ratio)
    if not all_true(a <= _LIM):  # NaN fails the test too
        raise _unreachable(ratio, angle)
    delta = np.arctan2(B, A)
    acos = np.arccos(np.minimum(np.maximum(ratio, _MONE), _ONE))  # = np.clip(ratio, -1, 1)
    if sign < 0:
        acos = -acos
    return delta + acos, delta, acos, _ONE - a


def _check_jump(chosen: F64, other: F64, prev: F64 | None, angle: str, mode: str, offset: int) -> None:
    """BranchJumpError if a sample lies closer to the other root than to its predecessor."""
    if prev is None:
        d_same = np.abs(wrap(np.diff(chosen, axis=0)))
        d_other = np.abs(wrap(other[1:] - chosen[:-1]))
    else:
        d_same = np.abs(wrap(chosen - prev))
        d_other = np.abs(wrap(other - prev))
    jump = d_other < d_same
    if np.any(jump):
        k, leg = (int(i) for i in np.argwhere(jump)[0][[0, -1]])
        k += offset
        msg = (f'leg {leg + 1} {angle}: sample {k} lies closer to the other root than to sample '
               f'{k - 1} ({d_other[np.argwhere(jump)[0][0], leg]:.3g} < '
               f'{d_same[np.argwhere(jump)[0][0], leg]:.3g} rad); the trajectory would jump '
               f'from {mode} to the other branch (through or past a singular configuration)')
        raise BranchJumpError(msg)


def leg_ik(
    params: OctopodParams,
    module_states: ModuleState,
    feet: ArrayLike,
    *,
    trajectory: bool = False,
    previous: ArrayLike | None = None,
) -> LegIK:
    """Joint angles of all 8 legs from the module poses and world foot positions (spec §2).

    θ2 (2.21), θ19 (2.26), θ21 (2.28), θ16/θ15/θ17 (2.29–2.38, unique θ17 of §2.4), θ6 (2.43),
    θ12 (2.44), θ9 (2.47); all with atan2 [C]. Leg i uses module ``LEG_MODULE[i]`` (legs 1–4 on
    module 1). Roots: ``params.theta2_root``, ``theta19_root``, ``theta6_mode`` (Q2) [A].

    Args:
        params: robot description.
        module_states: module poses, x_c (..., 2, 3) and R (..., 2, 3, 3), world axes.
        feet: (..., 8, 3) world foot-tip positions (same leading shape: () or (N,)).
        trajectory: the leading axis is time: unwrap the angles along it, apply the θ16
            continuity policy, and raise BranchJumpError instead of switching roots silently.
        previous: (8, 9) angles of the sample before the first one (streaming use): the result is
            unwrapped next to it and checked for branch jumps against it; a batch given with
            ``previous`` is treated as a trajectory continuing from it.

    Returns:
        LegIK with ``theta`` (..., 8, 9) in IK_ORDER and the intermediate quantities.

    Raises:
        ShapeError: wrong shapes, NaN/inf, or a module R that is not a rotation.
        UnreachableError: no real root; names the 1-based leg, the angle and the violated bound,
            e.g. ``'leg 3 theta19 (eq. 2.26): no real solution ... (the distance from joint 19 ...)'``.
        BranchJumpError: along a trajectory a sample is closer to the other root of θ2, θ19 or θ6.
    """
    feet = as_array(feet, 'feet')
    check_shape(feet, (8, 3), 'feet')
    lead = feet.shape[:-2]
    x_c, R = check_module_state(module_states, lead)
    check_finite_fast(feet, 'feet')
    if trajectory and len(lead) != 1:
        msg = f'feet: trajectory=True needs a leading time axis (N, 8, 3), got {feet.shape}'
        raise ShapeError(msg)
    prev = None
    if previous is not None:
        prev = as_array(previous, 'previous')
        if prev.shape != (8, 9):
            msg = f'previous: expected (8, 9), got {prev.shape}'
            raise ShapeError(msg)
        check_finite(prev, 'previous')
    theta, p, X, Z, R_c, R_12, margin, parts = _ik(params, leg_constants(params), x_c, R, feet)
    sign16 = np.ones(theta.shape[:-1])

    if trajectory or prev is not None:
        (q2, d2, a2), (q19, d19, a19), (q6, d6, a6) = parts
        q2o, q19o, q6o = d2 - a2, d19 - a19, d6 - a6  # the other roots
        if lead == ():  # one sample next to `previous`: give it a time axis of length 1
            theta, q2, q2o, q19, q19o, q6, q6o, sign16 = (
                a[None] for a in (theta, q2, q2o, q19, q19o, q6, q6o, sign16))
        theta, sign16 = _continuity(params, theta, sign16, prev,
                                    ((q2, q2o, 'theta2', THETA2), (q19, q19o, 'theta19', THETA19),
                                     (q6, q6o, 'theta6', THETA6)))
        if lead == ():
            theta, sign16 = theta[0], sign16[0]
    return LegIK(theta=theta, p=p, X=X, Z=Z, R_c=R_c, R_12=R_12, margin=margin, c16_sign=sign16)


def _ik(params: OctopodParams, k: _Consts, x_c: F64, R: F64, feet: F64) -> tuple[
        F64, F64, F64, F64, F64, F64, F64, tuple[tuple[F64, F64, F64], ...]]:
    """The position solution of :func:`leg_ik` on validated inputs (no continuity handling).

    Returns:
        theta (wrapped), p, X, Z, R_c, R_12, margin and, for θ2, θ19, θ6, the (root, δ, ±acos)
        parts of :func:`_solve` (the other root is δ − (±acos)).
    """
    g = params.geom
    R_c = R.take(_LEG_MODULE, axis=-3)
    delta = feet - x_c.take(_LEG_MODULE, axis=-2)
    p = mtv(R_c, delta)  # (R_cj^0)ᵀ (d0 − x_c), spec §2.0
    uvz = p - k.off  # p_x − d_x, p_y − d_y, p_z − d_z
    u, v = uvz[..., 0], uvz[..., 1]
    Z = uvz[..., 2] - g.d3 + g.d18
    margin = np.empty((*p.shape[:-1], 3))

    # θ2, eqs. 2.20–2.21: A1 = v, B1 = −u, C1 = d22 − d5 (typo of 2.20.b fixed).
    q2, d2, a2, margin[..., 0] = _solve(v, -u, k.C1, params.theta2_root, 'theta2')
    c2, s2 = np.cos(q2), np.sin(q2)
    X = u * c2 + v * s2 - g.d4
    # θ19, eqs. 2.22–2.26.
    q19, d19, a19, margin[..., 1] = _solve(k.m2d20 * X, k.p2d20 * Z, X * X + Z * Z + k.d20sq - k.d14sq,
                                           params.theta19_root, 'theta19')
    c19, s19 = np.cos(q19), np.sin(q19)
    # θ21, eqs. 2.24–2.28.
    q21 = np.arctan2(-(X * s19 + Z * c19), X * c19 - Z * s19 - g.d20)
    sig = q19 + q21
    cs, ss = np.cos(sig), np.sin(sig)

    # Spherical joint, eqs. 2.29–2.38: M = Ry(−σ) Rz(−θ2) R_cᵀ = R_12ᵀ, R_12 = R_c Rz(θ2) Ry(σ).
    Rc0, Rc1, Rc2 = R_c[..., :, 0], R_c[..., :, 1], R_c[..., :, 2]
    c2e, s2e, cse, sse = c2[..., None], s2[..., None], cs[..., None], ss[..., None]
    x2 = Rc0 * c2e + Rc1 * s2e  # x axis of R_2 = R_c Rz(θ2)
    R_12 = np.empty_like(R_c)
    R_12[..., :, 0] = x2 * cse - Rc2 * sse
    R_12[..., :, 1] = Rc1 * c2e - Rc0 * s2e
    R_12[..., :, 2] = x2 * sse + Rc2 * cse
    s16 = np.minimum(np.maximum(R_12[..., 2, 0], _MONE), _ONE)  # clip of (Mᵀ)_31 = M_13
    c16 = np.sqrt(_ONE - s16 * s16)  # "se elige la raíz positiva" [T]

    theta = np.empty((*p.shape[:-1], 9))
    theta[..., THETA16] = np.arctan2(s16, c16)
    theta[..., THETA15] = np.arctan2(-R_12[..., 2, 1], R_12[..., 2, 2])  # division-free A5/B5 [D]
    theta[..., THETA17] = np.arctan2(-R_12[..., 1, 0], R_12[..., 0, 0])  # unique θ17 [D]

    # θ6, eqs. 2.39–2.43 (five-bar assembly mode = params.theta6_mode).
    d7, d13, d18, d20 = g.d7, g.d13, g.d18, g.d20
    P = d20 * c19 - d13 * cs  # J12 − J6 = (P, −Q) in the leg plane (spec §1.4 joint points)
    Q = d18 + d20 * s19 - d13 * ss
    C7 = k.C7 - k.k21 * np.cos(q21) + k.k19 * s19 - k.kss * ss
    q6, d6, a6, margin[..., 2] = _solve(k.m2d7 * P, k.m2d7 * Q, C7, params.theta6_mode, 'theta6')
    c6, s6 = np.cos(q6), np.sin(q6)
    # θ12, eq. 2.44; θ9, eqs. 2.45–2.47.
    theta[..., THETA12] = np.arctan2(-d18 - d20 * s19 + d7 * s6 + d13 * ss, d20 * c19 - d7 * c6 - d13 * cs) + sig
    q19_6, sig_6 = q19 - q6, sig - q6
    theta[..., THETA9] = np.arctan2(d18 * c6 + d20 * np.sin(q19_6) - d13 * np.sin(sig_6),
                                    -d7 + d20 * np.cos(q19_6) - d13 * np.cos(sig_6) + d18 * s6)
    theta[..., THETA2] = q2
    theta[..., THETA19] = q19
    theta[..., THETA21] = q21
    theta[..., THETA6] = q6
    theta = wrap(theta)
    return theta, p, X, Z, R_c, R_12, margin, ((q2, d2, a2), (q19, d19, a19), (q6, d6, a6))


def _flip_spherical(t: F64) -> F64:
    """The other (θ15, θ16, θ17) solution: (θ15 + π, π − θ16, θ17 + π)."""
    out = t.copy()
    out[..., THETA15] = wrap(t[..., THETA15] + np.pi)
    out[..., THETA16] = wrap(np.pi - t[..., THETA16])
    out[..., THETA17] = wrap(t[..., THETA17] + np.pi)
    return out


_SPH = [THETA15, THETA16, THETA17]


def _continuity(
    params: OctopodParams,
    theta: F64,
    sign16: F64,
    prev: F64 | None,
    roots: tuple[tuple[F64, F64, str, int], ...],
) -> tuple[F64, F64]:
    """Branch checks, θ16 policy and unwrapping along axis 0 of (N, 8, 9) angles."""
    names = {1: '"+"', -1: '"-"'}
    modes = {'theta2': params.theta2_root, 'theta19': params.theta19_root, 'theta6': params.theta6_mode}
    for chosen, other, angle, k in roots:
        c = np.atleast_2d(chosen)
        o = np.atleast_2d(other)
        ref = None if prev is None else prev[:, k]
        if prev is not None:
            _check_jump(c[:1], o[:1], ref, angle, f'root {names[modes[angle]]}', 0)
        if c.shape[0] > 1:
            _check_jump(c, o, None, angle, f'root {names[modes[angle]]}', 1)
    if params.theta16_policy == 'continuous':
        # Toggle the cθ16 sign whenever the flipped triple continues the previous sample better.
        flipped = _flip_spherical(theta)
        d_same = np.abs(wrap(np.diff(theta[..., _SPH], axis=0))).sum(axis=-1)
        d_flip = np.abs(wrap(flipped[1:, :, _SPH] - theta[:-1, :, _SPH])).sum(axis=-1)
        toggles = np.concatenate([np.zeros((1, theta.shape[1]), dtype=int),
                                  (d_flip < d_same).astype(int)], axis=0)
        if prev is not None:
            d0 = np.abs(wrap(theta[0, :, _SPH].T - prev[:, _SPH])).sum(axis=-1)
            d0f = np.abs(wrap(flipped[0, :, _SPH].T - prev[:, _SPH])).sum(axis=-1)
            toggles[0] = d0f < d0
        odd = (np.cumsum(toggles, axis=0) % 2).astype(bool)
        theta = np.where(odd[..., None], flipped, theta)
        sign16 = np.where(odd, -1.0, 1.0)
    if prev is not None:
        theta[0] = prev + wrap(theta[0] - prev)
    return np.unwrap(theta, axis=0), sign16


def reach_margin(params: OctopodParams, module_states: ModuleState, feet: ArrayLike) -> F64:
    """Workspace margins ``1 − |C|/√(A² + B²)`` of the θ2, θ19, θ6 equations, without raising.

    For planners and tests: a foot is reachable (in the configured branches) iff all three margins
    are ≥ 0 (up to 1e-12). An unreachable θ2 makes the later margins NaN, an unreachable θ19 the
    θ6 margin NaN.

    Args:
        params, module_states, feet: as :func:`leg_ik`.

    Returns:
        (..., 8, 3) margins (negative or NaN = unreachable).

    Raises:
        ShapeError: wrong shapes or NaN input.
    """
    feet = as_array(feet, 'feet')
    check_shape(feet, (8, 3), 'feet')
    x_c, R = check_module_state(module_states, feet.shape[:-2])
    check_finite_fast(feet, 'feet')
    g = params.geom
    k = leg_constants(params)
    R_c = R.take(_LEG_MODULE, axis=-3)
    p = np.einsum('...ji,...j->...i', R_c, feet - x_c.take(_LEG_MODULE, axis=-2))
    uvz = p - k.off
    u, v = uvz[..., 0], uvz[..., 1]
    Z = uvz[..., 2] - g.d3 + g.d18

    def root(A: F64, B: F64, C: F64, sign: int) -> tuple[F64, F64]:
        ratio = _ratio(A, B, C)
        delta = np.where(np.abs(ratio) <= 1.0 + 1e-12, np.arctan2(B, A), np.nan)
        return delta + sign * np.arccos(np.clip(ratio, -1.0, 1.0)), 1.0 - np.abs(ratio)

    with np.errstate(invalid='ignore'):
        q2, m2 = root(v, -u, k.C1, params.theta2_root)
        X = u * np.cos(q2) + v * np.sin(q2) - g.d4
        q19, m19 = root(k.m2d20 * X, k.p2d20 * Z, X * X + Z * Z + k.d20sq - k.d14sq, params.theta19_root)
        c19, s19 = np.cos(q19), np.sin(q19)
        q21 = np.arctan2(-(X * s19 + Z * c19), X * c19 - Z * s19 - g.d20)
        cs, ss = np.cos(q19 + q21), np.sin(q19 + q21)
        d13, d18, d20 = g.d13, g.d18, g.d20
        A7 = k.m2d7 * (d20 * c19 - d13 * cs)
        B7 = k.m2d7 * (d18 + d20 * s19 - d13 * ss)
        C7 = k.C7 - k.k21 * np.cos(q21) + k.k19 * s19 - k.kss * ss
        m6 = 1.0 - np.abs(_ratio(A7, B7, C7))
    m19 = np.where(np.isnan(q2), np.nan, m19)
    m6 = np.where(np.isnan(q19) | np.isnan(q2), np.nan, m6)
    return np.stack([m2, m19, m6], axis=-1)

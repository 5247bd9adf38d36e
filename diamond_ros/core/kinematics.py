"""Diamond robot kinematics: inverse positions, velocities, accelerations, forward, singularities.

García Gálvez 2008, §3.3 ((T3.1)–(T3.49)) and Appendix A, with the printed typos corrected [C]
(docs/decisions/diamond-ik-corrected-coefficients.md); forward kinematics and singularities are derived [D]
(docs/decisions/diamond-assembly-branch.md, docs/decisions/diamond-singularity-margin.md).
Batch convention: time (or sample) axes lead, ``q (..., 2) → theta (..., 4)``; one
sample is the same call with ``q (2,)``.

# code     thesis          meaning                                             unit    shape
# q        q = [x, y]      tool point (R_t), base frame                         m       (..., 2)
# qd, qdd  q̇, q̈            tool-point velocity, acceleration                    m/s(²)  (..., 2)
# theta    θ2, θ3, θ4, θ5  absolute bar angles from +x, CCW                      rad     (..., 4)
# omega    ω_k = θ̇_k       bar angular velocities                               rad/s   (..., 4)
# alpha    α_k = θ̈_k       bar angular accelerations                            rad/s²  (..., 4)
# uL, uR, v                P3 − O2 = (uL, v), P5 − O4 = (uR, v)  (T3.4)         m       (...)
# A1..C4   A_k, B_k, C_k   coefficients of A cos θ + B sin θ + C = 0 (T3.6–T3.23) m²     (...)
# J23      J23             [∂R(θ2)/∂θ2 r2, ∂R(θ3)/∂θ3 r3]  (TA.1)               m       (..., 2, 2)
# J45      J45             [∂R(θ4)/∂θ4 r4, ∂R(θ5)/∂θ5 r5]  (TA.10)              m       (..., 2, 2)
# N3, N5   N3, N5          J23⁻¹, J45⁻¹  (T4.35–4.36, T4.46–4.47)               1/m     (..., 2, 2)
# J24      J24             [b2ᵀ; b4ᵀ] = ∂(θ2, θ4)/∂(x, y)  (T4.142)             1/m     (..., 2, 2)
# dL, dR   —               |P3 − O2|, |P5 − O4| (reach: |x2−x3| ≤ dL ≤ x2+x3)   m       (...)
# Delta_L  Δ_L             sin(θ3 − θ2), type I left (docs/decisions/diamond-singularity-margin.md)      1       (...)
# Delta_R  Δ_R             sin(θ5 − θ4), type I right                           1       (...)
# Delta_P  —               sin(θ5 − θ3), type II (distal bars parallel)         1       (...)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.errors import BranchJumpError, ShapeError, SingularityError, UnreachableError
from closed_chain_sim.core.trig import RATIO_TOL, first_unreachable, solve_trig, trig_ratio, wrap
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite, checked_array

from .params import DiamondParams

__all__ = [
    'DiamondIK',
    'JointTrajectory',
    'check_configuration',
    'forward_kinematics',
    'ik_acceleration',
    'ik_acceleration_thesis',
    'ik_position',
    'ik_velocity',
    'ik_velocity_thesis',
    'inverse_kinematics',
    'joint_points',
    'reach_slack',
    'singularity_margins',
    'unwrap_along_time',
    'wrap_angle',
]

DEFAULT_MAX_JUMP = 0.5  # [rad] largest accepted joint change between consecutive time samples


class DiamondIK(NamedTuple):
    """Inverse-kinematic state at tool point(s) q (thesis §3.3): the per-sample "Data"."""

    theta: F64  # (..., 4) θ2, θ3, θ4, θ5 [rad]
    J23: F64    # (..., 2, 2) (TA.1) [m]
    J45: F64    # (..., 2, 2) (TA.10) [m]
    N3: F64     # (..., 2, 2) J23⁻¹, (T4.35–4.36) [1/m]
    N5: F64     # (..., 2, 2) J45⁻¹, (T4.46–4.47) [1/m]
    J24: F64    # (..., 2, 2) q̇ → (θ̇2, θ̇4), (T4.142) [1/m]


class JointTrajectory(NamedTuple):
    """Joint angles, rates and accelerations along a tool-point path."""

    theta: F64  # (..., 4) [rad] (unwrapped along axis 0 for time series)
    omega: F64  # (..., 4) [rad/s]
    alpha: F64  # (..., 4) [rad/s²]


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------
def _vec(arr: object, name: str, tail: tuple[int, ...] = (2,)) -> F64:
    return checked_array(arr, tail, name)


wrap_angle = wrap
"""Wrap angles to (−π, π] (:func:`closed_chain_sim.core.trig.wrap`; docs/decisions/diamond-angle-unwrapping.md)."""


def _e(theta: F64) -> F64:
    """e(θ) = [cos θ, sin θ], shape (..., 2)."""
    return np.stack((np.cos(theta), np.sin(theta)), axis=-1)


def _coefficients(p: DiamondParams, q: F64) -> tuple[F64, ...]:
    """(uL, uR, v) and the corrected coefficients (T3.7), (T3.12), (T3.18), (T3.23) [C]."""
    x, y = q[..., 0], q[..., 1]
    uL = x + p.x1 - p.x6
    uR = x - p.x1 + p.x6
    v = y + p.y6 + p.yp
    A1, B1, C1 = -2.0 * p.x2 * uL, -2.0 * p.x2 * v, p.x2**2 - p.x3**2 + uL**2 + v**2
    A2, B2, C2 = -2.0 * p.x3 * uL, -2.0 * p.x3 * v, p.x3**2 - p.x2**2 + uL**2 + v**2
    A3, B3, C3 = -2.0 * p.x4 * uR, -2.0 * p.x4 * v, p.x4**2 - p.x5**2 + uR**2 + v**2
    A4, B4, C4 = -2.0 * p.x5 * uR, -2.0 * p.x5 * v, p.x5**2 - p.x4**2 + uR**2 + v**2
    return uL, uR, v, A1, B1, C1, A2, B2, C2, A3, B3, C3, A4, B4, C4


def reach_slack(p: DiamondParams, q: F64) -> tuple[F64, F64]:
    """Distance of q inside the reachable annuli, per loop (the reach condition of (T3.8), (T3.19)) [m].

    ``slack_L = min(dL − |x2 − x3|, x2 + x3 − dL)``, likewise for the right loop; positive inside,
    zero on the workspace boundary (type I singularity), negative outside. Continuous everywhere,
    so usable as an integration event.
    """
    q = _vec(q, 'q')
    uL, uR, v = q[..., 0] + p.x1 - p.x6, q[..., 0] - p.x1 + p.x6, q[..., 1] + p.y6 + p.yp
    dL, dR = np.hypot(uL, v), np.hypot(uR, v)
    (loL, hiL), (loR, hiR) = p.reach_left, p.reach_right
    return np.minimum(dL - loL, hiL - dL), np.minimum(dR - loR, hiR - dR)


def _check_reach(q: F64, d: F64, A: F64, B: F64, C: F64, bounds: tuple[float, float], where: str,
                 dname: str) -> None:
    """UnreachableError naming the point, the distance and its bound where A cθ + B sθ + C = 0 has no root."""
    ratio = trig_ratio(A, B, C)
    index = first_unreachable(ratio)
    if index is not None:
        x, y = (float(c) for c in q[index])
        detail = (f'point (x, y) = ({x:.6g}, {y:.6g}) m: {dname} = {float(d[index]):.6g} m '
                  f'outside [{bounds[0]:.6g}, {bounds[1]:.6g}] m')
        raise UnreachableError(where, index=index, ratio=float(ratio[index]), detail=detail)


def _jacobians(p: DiamondParams, theta: F64) -> tuple[F64, F64, F64, F64, F64]:
    """J23, J45 (TA.1, TA.10), their closed-form inverses N3, N5 (T4.35–4.36, T4.46–4.47) and J24.

    ``N3 = [[x3 c3, x3 s3], [−x2 c2, −x2 s2]] / (x2 x3 Δ_L)``, likewise N5 (det J45 = x4 x5 Δ_R).
    """
    s = np.sin(theta)
    c = np.cos(theta)
    lead = theta.shape[:-1]
    ln = np.array([p.x2, p.x3, p.x4, p.x5])
    ls, lc = ln * s, ln * c  # (..., 4): x_k s_k, x_k c_k
    J23 = np.empty((*lead, 2, 2))
    J45 = np.empty((*lead, 2, 2))
    J23[..., 0, :] = -ls[..., 0:2]
    J23[..., 1, :] = lc[..., 0:2]
    J45[..., 0, :] = -ls[..., 2:4]
    J45[..., 1, :] = lc[..., 2:4]
    with np.errstate(divide='ignore', invalid='ignore'):
        rL = 1.0 / (lc[..., 0] * ls[..., 1] - ls[..., 0] * lc[..., 1])  # 1/det J23 = 1/(x2 x3 Δ_L)
        rR = 1.0 / (lc[..., 2] * ls[..., 3] - ls[..., 2] * lc[..., 3])  # 1/det J45
        N3 = np.empty((*lead, 2, 2))
        N5 = np.empty((*lead, 2, 2))
        N3[..., 0, 0], N3[..., 0, 1] = lc[..., 1] * rL, ls[..., 1] * rL
        N3[..., 1, 0], N3[..., 1, 1] = -lc[..., 0] * rL, -ls[..., 0] * rL
        N5[..., 0, 0], N5[..., 0, 1] = lc[..., 3] * rR, ls[..., 3] * rR
        N5[..., 1, 0], N5[..., 1, 1] = -lc[..., 2] * rR, -ls[..., 2] * rR
    J24 = np.empty((*lead, 2, 2))
    J24[..., 0, :] = N3[..., 0, :]
    J24[..., 1, :] = N5[..., 0, :]
    return J23, J45, N3, N5, J24


# ---------------------------------------------------------------------------------------------
# inverse kinematics
# ---------------------------------------------------------------------------------------------
def ik_position(p: DiamondParams, q: F64, *, time_axis: bool = False,
                max_jump: float = DEFAULT_MAX_JUMP) -> DiamondIK:
    """Joint angles and Jacobians at tool point(s) q (thesis (T3.6)–(T3.24) [C]).

    θ_k = atan2(B, A) + sign_k · arccos(−C / √(A² + B²)) with the corrected B1, B2, C2 [C] and the
    branch signs ``p.branch`` (default (+, −, −, +), the diamond mode [A], docs/decisions/diamond-assembly-branch.md).

    Args:
        p: robot description.
        q: tool point(s) [m], shape (..., 2).
        time_axis: if True, axis 0 of q is time: the angles are unwrapped along it
            (:func:`unwrap_along_time`); otherwise every angle is wrapped to (−π, π].
        max_jump: with ``time_axis``, the largest accepted change between samples [rad].

    Returns:
        DiamondIK with leading shape ``q.shape[:-1]``.

    Raises:
        ShapeError: q not (..., 2), or not finite.
        UnreachableError: d_L or d_R outside [|x2 − x3|, x2 + x3] (message names the point, the
            distance and the bound, and the equation, e.g. 'T3.8 theta2').
        BranchJumpError: with ``time_axis``, consecutive samples jump by more than ``max_jump``.
    """
    q = _vec(q, 'q')
    if q.ndim == 1:
        fast = _ik_scalar(p, float(q[0]), float(q[1]))
        if fast is not None:
            return fast
    uL, uR, v, A1, B1, C1, A2, B2, C2, A3, B3, C3, A4, B4, C4 = _coefficients(p, q)
    _check_reach(q, np.hypot(uL, v), A1, B1, C1, p.reach_left, 'T3.8 theta2', 'd_L')
    _check_reach(q, np.hypot(uR, v), A3, B3, C3, p.reach_right, 'T3.19 theta4', 'd_R')
    # one vectorised call for the four angles; the last index of an error names the angle
    theta = solve_trig(np.stack((A1, A2, A3, A4), -1), np.stack((B1, B2, B3, B4), -1),
                       np.stack((C1, C2, C3, C4), -1), np.array(p.branch, dtype=np.float64),
                       where='T3.8/T3.13/T3.19/T3.24 theta2..theta5 (last index)')
    theta = wrap_angle(theta)
    if time_axis and theta.ndim >= 2:
        theta = unwrap_along_time(theta, max_jump=max_jump)
    return DiamondIK(theta, *_jacobians(p, theta))


class _IKFloats(NamedTuple):
    """One sample of :class:`DiamondIK` as Python floats (matrices row-major)."""

    theta: tuple[float, float, float, float]
    N3: tuple[float, float, float, float]
    N5: tuple[float, float, float, float]
    J23: tuple[float, float, float, float]
    J45: tuple[float, float, float, float]


def _ik_floats(p: DiamondParams, x: float, y: float) -> _IKFloats | None:
    """θ2..θ5 and the Jacobians of one tool point (x, y) on Python floats (``math``).

    The formulas of :func:`ik_position` and :func:`_jacobians` for one sample (the same
    operations, so the same bits); None when the point is not strictly reachable, so the
    vectorised path raises its usual error. Also the plant integrator's right-hand side
    (:func:`diamond_ros.core.dynamics.forward_dynamics_floats`).
    """
    uL, uR, v = x + p.x1 - p.x6, x - p.x1 + p.x6, y + p.y6 + p.yp
    eqs = ((p.x2, p.x3, uL), (p.x3, p.x2, uL), (p.x4, p.x5, uR), (p.x5, p.x4, uR))
    th = []
    for (a, b, u), sign in zip(eqs, p.branch, strict=True):
        A, B, C = -2.0 * a * u, -2.0 * a * v, a * a - b * b + u * u + v * v
        h = math.hypot(A, B)
        if not h > 0.0:
            return None
        ratio = -C / h
        if not abs(ratio) <= 1.0 + RATIO_TOL:
            return None
        t = math.atan2(B, A) + sign * math.acos(min(1.0, max(-1.0, ratio)))
        th.append(math.pi - (math.pi - t) % (2.0 * math.pi))  # trig.wrap of one float: (−π, π]
    t2, t3, t4, t5 = th
    l2s, l2c, l3s, l3c = p.x2 * math.sin(t2), p.x2 * math.cos(t2), p.x3 * math.sin(t3), p.x3 * math.cos(t3)
    l4s, l4c, l5s, l5c = p.x4 * math.sin(t4), p.x4 * math.cos(t4), p.x5 * math.sin(t5), p.x5 * math.cos(t5)
    detL, detR = l2c * l3s - l2s * l3c, l4c * l5s - l4s * l5c  # x2 x3 Δ_L, x4 x5 Δ_R
    rL = 1.0 / detL if detL != 0.0 else math.inf
    rR = 1.0 / detR if detR != 0.0 else math.inf
    return _IKFloats((t2, t3, t4, t5), (l3c * rL, l3s * rL, -l2c * rL, -l2s * rL),
                     (l5c * rR, l5s * rR, -l4c * rR, -l4s * rR), (-l2s, -l3s, l2c, l3c), (-l4s, -l5s, l4c, l5c))


def _ik_scalar(p: DiamondParams, x: float, y: float) -> DiamondIK | None:
    """Single-sample :func:`ik_position` with ``math`` (≈ 10× less overhead than numpy on (2,)).

    Same formulas (:func:`_ik_floats`); None when the point is not strictly reachable.
    """
    f = _ik_floats(p, x, y)
    if f is None:
        return None
    N3, N5 = np.array(f.N3).reshape(2, 2), np.array(f.N5).reshape(2, 2)
    return DiamondIK(np.array(f.theta), np.array(f.J23).reshape(2, 2), np.array(f.J45).reshape(2, 2), N3, N5,
                     np.array([N3[0], N5[0]]))


def ik_velocity(p: DiamondParams, ik: DiamondIK, qd: F64) -> F64:
    """Bar angular velocities, ``[ω2, ω3] = N3 q̇``, ``[ω4, ω5] = N5 q̇`` ((T3.25)–(T3.36), (TA.7), (TA.12)).

    Args:
        p: robot description (unused; kept for a uniform signature).
        ik: result of :func:`ik_position`.
        qd: tool-point velocity [m/s], (..., 2), broadcastable to the leading shape of ``ik``.

    Returns:
        omega (..., 4) [rad/s].

    Raises:
        ShapeError: qd not (..., 2) or not finite.
    """
    del p  # the Jacobians of ``ik`` carry the geometry
    qd = _vec(qd, 'qd')[..., None]
    return np.concatenate(((ik.N3 @ qd)[..., 0], (ik.N5 @ qd)[..., 0]), axis=-1)


def ik_acceleration(p: DiamondParams, ik: DiamondIK, omega: F64, qdd: F64) -> F64:
    """Bar angular accelerations by the compact matrix form of (T3.37)–(T3.49) [D].

    ``[α2, α3] = J23⁻¹ (q̈ + x2 e(θ2) ω2² + x3 e(θ3) ω3²)``,
    ``[α4, α5] = J45⁻¹ (q̈ + x4 e(θ4) ω4² + x5 e(θ5) ω5²)`` (time derivative of J23 θ̇23 = q̇).

    Args:
        p: robot description.
        ik: result of :func:`ik_position`.
        omega: result of :func:`ik_velocity` [rad/s], (..., 4).
        qdd: tool-point acceleration [m/s²], (..., 2).

    Returns:
        alpha (..., 4) [rad/s²].

    Raises:
        ShapeError: omega not (..., 4) or qdd not (..., 2), or not finite.
    """
    omega = _vec(omega, 'omega', (4,))
    qdd = _vec(qdd, 'qdd')
    lw2 = np.array([p.x2, p.x3, p.x4, p.x5]) * omega**2  # x_k ω_k²
    cw, sw = lw2 * np.cos(ik.theta), lw2 * np.sin(ik.theta)  # components of x_k e(θ_k) ω_k²
    rL = qdd + np.stack((cw[..., 0] + cw[..., 1], sw[..., 0] + sw[..., 1]), -1)
    rR = qdd + np.stack((cw[..., 2] + cw[..., 3], sw[..., 2] + sw[..., 3]), -1)
    return np.concatenate(((ik.N3 @ rL[..., None])[..., 0], (ik.N5 @ rR[..., None])[..., 0]), axis=-1)


def inverse_kinematics(p: DiamondParams, q: F64, qd: F64, qdd: F64, *, time_axis: bool | None = None,
                       max_jump: float = DEFAULT_MAX_JUMP) -> JointTrajectory:
    """θ, ω, α along a tool-point path (thesis §5.2.1, steps 4–5).

    Args:
        p: robot description.
        q, qd, qdd: tool point [m], [m/s], [m/s²], each (N, 2) (a time series) or (2,).
        time_axis: unwrap θ along axis 0; default: True when q has a leading axis.
        max_jump: see :func:`unwrap_along_time` [rad].

    Raises:
        ShapeError, UnreachableError, BranchJumpError: as :func:`ik_position`.
    """
    q = _vec(q, 'q')
    if time_axis is None:
        time_axis = q.ndim >= 2
    ik = ik_position(p, q, time_axis=time_axis, max_jump=max_jump)
    omega = ik_velocity(p, ik, qd)
    return JointTrajectory(ik.theta, omega, ik_acceleration(p, ik, omega, qdd))


def unwrap_along_time(theta: F64, *, max_jump: float = DEFAULT_MAX_JUMP) -> F64:
    """``np.unwrap`` over axis 0 (time), then reject branch jumps (docs/decisions/diamond-angle-unwrapping.md: θ2, θ5
    cross ±180°).

    Args:
        theta: angles [rad], (N, ...) with time leading.
        max_jump: largest accepted |θ[k+1] − θ[k]| after unwrapping [rad].

    Raises:
        BranchJumpError: a larger jump (names the sample, the joint and the jump), i.e. a switch
            of assembly mode or a time grid too coarse for the motion.
    """
    theta = np.unwrap(np.asarray(theta, dtype=np.float64), axis=0)
    if theta.shape[0] >= 2:
        jump = np.abs(np.diff(theta, axis=0))
        bad = jump > max_jump
        if np.any(bad):
            index = tuple(int(i) for i in np.argwhere(bad)[0])
            msg = (f'joint angle jumps by {float(jump[index]):.6g} rad > max_jump = {max_jump:.6g} rad '
                   f'between samples {index[0]} and {index[0] + 1} (index {index}): branch switch or '
                   f'time grid too coarse')
            raise BranchJumpError(msg)
    return theta


# ---------------------------------------------------------------------------------------------
# literal thesis formulas (corrected), for regression tests
# ---------------------------------------------------------------------------------------------
def _thesis_V(p: DiamondParams, q: F64, theta: F64) -> tuple[tuple[F64, F64, F64], ...]:
    """V_k1, V_k2, V_k3 of (T3.27), (T3.30), (T3.33), (T3.36) [C: V51 sign]."""
    x, y = q[..., 0], q[..., 1]
    _, _, _, A1, B1, _, A2, B2, _, A3, B3, _, A4, B4, _ = _coefficients(p, q)
    c2, c3, c4, c5 = (np.cos(theta[..., k]) for k in range(4))
    s2, s3, s4, s5 = (np.sin(theta[..., k]) for k in range(4))
    V2 = (-2.0 * (p.x1 - p.x6 - p.x2 * c2 + x), -2.0 * (p.y6 + p.yp - p.x2 * s2 + y), B1 * c2 - A1 * s2)
    V3 = (-2.0 * (p.x1 - p.x6 - p.x3 * c3 + x), 2.0 * p.x3 * s3 - 2.0 * (p.y6 + p.yp + y), B2 * c3 - A2 * s3)
    V4 = (2.0 * (p.x1 - p.x6 + p.x4 * c4 - x), -2.0 * (p.y6 + p.yp - p.x4 * s4 + y), B3 * c4 - A3 * s4)
    V5 = (2.0 * (p.x1 - p.x6 + p.x5 * c5 - x), 2.0 * p.x5 * s5 - 2.0 * (p.y6 + p.yp + y), B4 * c5 - A4 * s5)
    return V2, V3, V4, V5


def ik_velocity_thesis(p: DiamondParams, q: F64, ik: DiamondIK, qd: F64) -> F64:
    """ω_k = (V_k1 ẋ + V_k2 ẏ) / V_k3, (T3.26), (T3.29), (T3.32), (T3.35), V51 corrected [C].

    Kept for regression against :func:`ik_velocity`; shapes as there.
    """
    q, qd = _vec(q, 'q'), _vec(qd, 'qd')
    xd, yd = qd[..., 0], qd[..., 1]
    return np.stack([(Va * xd + Vb * yd) / Vc for Va, Vb, Vc in _thesis_V(p, q, ik.theta)], axis=-1)


def ik_acceleration_thesis(p: DiamondParams, q: F64, ik: DiamondIK, qd: F64, qdd: F64) -> F64:
    """α_k = (H_k1 ẍ + H_k2 ÿ + H_k3 ẋ² + H_k4 ẏ² + H_k5 ẋẏ) / V_k3, (T3.38)–(T3.49) [C].

    Generic H terms of (T3.37)–(T3.49) with the corrections H24 (+4 V23 x2), H33/H35 (θ3), (T3.47) s5
    and (T3.48) H51…H55. Kept for regression against :func:`ik_acceleration`.
    """
    q, qd, qdd = _vec(q, 'q'), _vec(qd, 'qd'), _vec(qdd, 'qdd')
    xd, yd, xdd, ydd = qd[..., 0], qd[..., 1], qdd[..., 0], qdd[..., 1]
    _, _, _, A1, B1, _, A2, B2, _, A3, B3, _, A4, B4, _ = _coefficients(p, q)
    coeffs = ((p.x2, A1, B1), (p.x3, A2, B2), (p.x4, A3, B3), (p.x5, A4, B4))
    out = []
    for k, ((Va, Vb, Vc), (ell, A, B)) in enumerate(zip(_thesis_V(p, q, ik.theta), coeffs, strict=True)):
        c, s = np.cos(ik.theta[..., k]), np.sin(ik.theta[..., k])
        Vc2 = Vc**2
        H1, H2 = Va, Vb
        H3 = (-2.0 * Vc2 + Va**2 * A * c + Va * (-4.0 * Vc * ell + Va * B) * s) / Vc2
        H4 = -2.0 + Vb * (4.0 * Vc * ell + Vb * A) * c / Vc2 + Vb**2 * B * s / Vc2
        H5 = (2.0 * Va * (2.0 * Vc * ell + Vb * A) * c + 2.0 * Vb * (-2.0 * Vc * ell + Va * B) * s) / Vc2
        out.append((H1 * xdd + H2 * ydd + H3 * xd**2 + H4 * yd**2 + H5 * xd * yd) / Vc)
    return np.stack(out, axis=-1)


# ---------------------------------------------------------------------------------------------
# forward kinematics, singularities, drawing
# ---------------------------------------------------------------------------------------------
def forward_kinematics(p: DiamondParams, theta2: F64, theta4: F64, *, assembly: int = -1) -> F64:
    """Tool point from the actuated angles by circle intersection [D] (docs/decisions/diamond-assembly-branch.md).

    P3 lies on the circle (E_L, x3) and on (E_R − (2 x6, 0), x5). Of the two intersections the one
    with sign((c2 − c1) × (P3 − c1)) = ``assembly`` is taken; this cross product equals
    x3 x5 sin(θ5 − θ3), negative throughout the diamond mode (``assembly = −1``, default).

    Args:
        p: robot description.
        theta2, theta4: actuated angles [rad], broadcastable arrays (e.g. (N,)) or floats.
        assembly: −1 (diamond mode) or +1 (the other closure of the distal bars).

    Returns:
        q (..., 2) [m].

    Raises:
        ShapeError: non-finite input or ``assembly`` not ±1.
        UnreachableError: the circles do not intersect (names the sample and the distance).
    """
    if assembly not in (-1, 1):
        msg = f'assembly: expected -1 or +1, got {assembly!r}'
        raise ShapeError(msg)
    t2, t4 = np.broadcast_arrays(as_array(theta2, 'theta2'), as_array(theta4, 'theta4'))
    check_finite(t2, 'theta2')
    check_finite(t4, 'theta4')
    c1 = np.stack((-p.x1 + p.x2 * np.cos(t2), p.x2 * np.sin(t2)), -1)
    c2 = np.stack((p.x1 + p.x4 * np.cos(t4) - 2.0 * p.x6, p.x4 * np.sin(t4)), -1)
    dvec = c2 - c1
    d = np.hypot(dvec[..., 0], dvec[..., 1])
    r1, r2 = p.x3, p.x5
    bad = ~((d <= r1 + r2) & (d >= abs(r1 - r2)) & (d > 0.0))
    if np.any(bad):
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        detail = (f'theta2, theta4 = ({float(t2[index]):.6g}, {float(t4[index]):.6g}) rad: elbow distance '
                  f'{float(d[index]):.6g} m outside [{abs(r1 - r2):.6g}, {r1 + r2:.6g}] m')
        ratio = float(d[index] / (r1 + r2)) if d[index] > r1 + r2 else float(abs(r1 - r2) / max(d[index], 1e-300))
        raise UnreachableError('forward kinematics (circle intersection)', index=index, ratio=ratio, detail=detail)
    a = (r1**2 - r2**2 + d**2) / (2.0 * d)
    h = np.sqrt(np.maximum(r1**2 - a**2, 0.0))
    ex = dvec / d[..., None]
    eperp = np.stack((-ex[..., 1], ex[..., 0]), -1)  # CCW normal: ex × eperp = +1
    P3 = c1 + a[..., None] * ex + (assembly * h)[..., None] * eperp
    return np.stack((P3[..., 0] + p.x6, P3[..., 1] - p.y6 - p.yp), -1)


def singularity_margins(p: DiamondParams, ik: DiamondIK) -> tuple[F64, F64]:
    """Singularity margins [D] (docs/decisions/diamond-singularity-margin.md).

    Returns:
        (type1, type2): ``min(|sin(θ3 − θ2)|, |sin(θ5 − θ4)|)`` (inverse / workspace-boundary
        singularity, a loop stretched or folded) and ``|sin(θ5 − θ3)|`` (direct singularity,
        distal bars parallel, det J24 = 0); each of the leading shape of ``ik``.
    """
    del p  # the margins depend on the angles only; p keeps the signature of the other functions
    th = ik.theta
    type1 = np.minimum(np.abs(np.sin(th[..., 1] - th[..., 0])), np.abs(np.sin(th[..., 3] - th[..., 2])))
    type2 = np.abs(np.sin(th[..., 3] - th[..., 1]))
    return type1, type2


def check_configuration(p: DiamondParams, ik: DiamondIK, where: str = 'diamond') -> tuple[F64, F64]:
    """Raise if any sample is within ``p.singular_margin`` of a singularity
    (docs/decisions/diamond-singularity-margin.md).

    Returns:
        (type1, type2) margins, as :func:`singularity_margins`.

    Raises:
        SingularityError: the first offending sample, its margins and the bound are named.
    """
    type1, type2 = singularity_margins(p, ik)
    for kind, m in (('type I (loop stretched/folded)', type1), ('type II (distal bars parallel)', type2)):
        bad = ~(m >= p.singular_margin)
        if np.any(bad):
            index = tuple(int(i) for i in np.argwhere(bad)[0])
            deg = np.degrees(ik.theta[index])
            msg = (f'{where}: {kind} singularity at sample {index}: |sin| = {float(m[index]):.6g} '
                   f'< singular_margin = {p.singular_margin:.6g} (theta = '
                   f'{np.array2string(deg, precision=3)} deg)')
            raise SingularityError(msg)
    return type1, type2


def joint_points(p: DiamondParams, ik: DiamondIK, *, x0: float = 0.03, x8: float = 0.02,
                 beta0: float = np.radians(141.68)) -> dict[str, F64]:
    """World positions of every joint, for drawing (thesis §3.3, (T3.1)–(T3.3)).

    x0 and x8 are cosmetic: the thesis does not give them (docs/decisions/diamond-drawing-offsets.md).

    Keys: 'O2', 'O4' base pivots; 'E_L', 'E_R' elbows; 'P3', 'P5' end-effector joints; 'P6'
    end-effector centre; 'tool'; auxiliary structure 'O9' (= O2 + R0), 'E9' (= E_L + R0),
    'E7' (= E_L + R'_8), 'P7' (= P3 + R'_8), with R0 = x0 e(β0), R'_8 = (0, −x8).
    Each value has shape (..., 2) [m].
    """
    th = ik.theta
    lead = th.shape[:-1]
    e = _e(th)
    O2 = np.broadcast_to(np.array([-p.x1, 0.0]), (*lead, 2))
    O4 = np.broadcast_to(np.array([p.x1, 0.0]), (*lead, 2))
    E_L = O2 + p.x2 * e[..., 0, :]
    E_R = O4 + p.x4 * e[..., 2, :]
    P3 = E_L + p.x3 * e[..., 1, :]
    P5 = E_R + p.x5 * e[..., 3, :]
    P6 = P3 + np.array([p.x6, -p.y6])
    R0 = x0 * np.array([np.cos(beta0), np.sin(beta0)])
    R8 = np.array([0.0, -x8])
    return {'O2': O2, 'O4': O4, 'E_L': E_L, 'E_R': E_R, 'P3': P3, 'P5': P5, 'P6': P6,
            'tool': P6 + np.array([0.0, -p.yp]), 'O9': O2 + R0, 'E9': E_L + R0, 'E7': E_L + R8,
            'P7': P3 + R8}

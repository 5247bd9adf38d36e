"""Diamond robot inverse kinematics: positions, velocities, accelerations (García Gálvez 2008, §3.3).

Equations (T3.1)–(T3.49) and Appendix A, with the printed typos corrected [C]
(docs/decisions/diamond-ik-corrected-coefficients.md). One implementation for a batch and for one
sample: time (or sample) axes lead, ``q (..., 2) → theta (..., 4)``; one sample is the same call
with ``q (2,)``.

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
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.errors import BranchJumpError, UnreachableError
from closed_chain_sim.core.trig import first_unreachable, solve_trig, trig_ratio, wrap
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import checked_array

from .fast import IKFloats, ik_floats
from .params import DiamondParams

__all__ = [
    'DEFAULT_MAX_JUMP',
    'DiamondIK',
    'JointTrajectory',
    'coefficients',
    'ik_acceleration',
    'ik_position',
    'ik_velocity',
    'inverse_kinematics',
    'jacobians',
    'reach_slack',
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


wrap_angle = wrap
"""Wrap angles to (−π, π] (:func:`closed_chain_sim.core.trig.wrap`; docs/decisions/diamond-angle-unwrapping.md)."""


def _vec(arr: object, name: str, tail: tuple[int, ...] = (2,)) -> F64:
    return checked_array(arr, tail, name)


def e(theta: F64) -> F64:
    """e(θ) = [cos θ, sin θ], shape (..., 2) (the spec's notation, R(θ) r = x e(θ))."""
    return np.stack((np.cos(theta), np.sin(theta)), axis=-1)


def e_perp(theta: F64) -> F64:
    """e⊥(θ) = de/dθ = [−sin θ, cos θ], shape (..., 2) (∂R(θ)/∂θ r = x e⊥(θ))."""
    return np.stack((-np.sin(theta), np.cos(theta)), axis=-1)


def coefficients(p: DiamondParams, q: F64) -> tuple[F64, ...]:
    """(uL, uR, v) and the corrected coefficients (T3.7), (T3.12), (T3.18), (T3.23) [C].

    ``A_k cos θ + B_k sin θ + C_k = 0`` for θ2, θ3, θ4, θ5 in turn; each (...) of q's leading shape.
    """
    x, y = q[..., 0], q[..., 1]
    uL = x + p.x1 - p.x6  # (T3.4): P3 − O2 = (uL, v)
    uR = x - p.x1 + p.x6  # (T3.15): P5 − O4 = (uR, v)
    v = y + p.y6 + p.yp
    A1, B1, C1 = -2.0 * p.x2 * uL, -2.0 * p.x2 * v, p.x2**2 - p.x3**2 + uL**2 + v**2  # (T3.7) [C: B1]
    A2, B2, C2 = -2.0 * p.x3 * uL, -2.0 * p.x3 * v, p.x3**2 - p.x2**2 + uL**2 + v**2  # (T3.12) [C: B2, C2]
    A3, B3, C3 = -2.0 * p.x4 * uR, -2.0 * p.x4 * v, p.x4**2 - p.x5**2 + uR**2 + v**2  # (T3.18)
    A4, B4, C4 = -2.0 * p.x5 * uR, -2.0 * p.x5 * v, p.x5**2 - p.x4**2 + uR**2 + v**2  # (T3.23)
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


def _inverse_2x2(A: F64) -> F64:
    """A⁻¹ = [[a11, −a01], [−a10, a00]] / det A for stacked 2×2 matrices (inf/NaN where det A = 0)."""
    det = A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]
    adj = np.stack((np.stack((A[..., 1, 1], -A[..., 0, 1]), -1), np.stack((-A[..., 1, 0], A[..., 0, 0]), -1)), -2)
    with np.errstate(divide='ignore', invalid='ignore'):
        inv: F64 = adj / det[..., None, None]
    return inv


def jacobians(p: DiamondParams, theta: F64) -> tuple[F64, F64, F64, F64, F64]:
    """J23, J45 (TA.1, TA.10), their inverses N3, N5 (T4.35–4.36, T4.46–4.47) and J24 (T4.142).

    ``J23 = [x2 e⊥(θ2), x3 e⊥(θ3)]`` (columns), ``det J23 = x2 x3 sin(θ3 − θ2)``; N3 = J23⁻¹ is
    unbounded at the type I singularity Δ_L = 0 (likewise J45, N5). ``J24 = [b2ᵀ; b4ᵀ]`` stacks the
    first rows of N3 and N5: ω2 = b2ᵀ q̇, ω4 = b4ᵀ q̇ (T4.29), (T4.40).
    """
    ep = e_perp(theta)  # (..., 4, 2)
    J23 = np.stack((p.x2 * ep[..., 0, :], p.x3 * ep[..., 1, :]), axis=-1)
    J45 = np.stack((p.x4 * ep[..., 2, :], p.x5 * ep[..., 3, :]), axis=-1)
    N3, N5 = _inverse_2x2(J23), _inverse_2x2(J45)
    J24 = np.stack((N3[..., 0, :], N5[..., 0, :]), axis=-2)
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
    if q.ndim == 1:  # one sample: the float form of diamond_ros.core.fast (tested equal; None: raise below)
        one = ik_floats(p, float(q[0]), float(q[1]))
        if one is not None:
            return _ik_of_floats(one)
    uL, uR, v, A1, B1, C1, A2, B2, C2, A3, B3, C3, A4, B4, C4 = coefficients(p, q)
    _check_reach(q, np.hypot(uL, v), A1, B1, C1, p.reach_left, 'T3.8 theta2', 'd_L')
    _check_reach(q, np.hypot(uR, v), A3, B3, C3, p.reach_right, 'T3.19 theta4', 'd_R')
    # (T3.8), (T3.13), (T3.19), (T3.24) in one call; the last index of an error names the angle
    theta = solve_trig(np.stack((A1, A2, A3, A4), -1), np.stack((B1, B2, B3, B4), -1),
                       np.stack((C1, C2, C3, C4), -1), np.array(p.branch, dtype=np.float64),
                       where='T3.8/T3.13/T3.19/T3.24 theta2..theta5 (last index)')
    theta = wrap_angle(theta)
    if time_axis and theta.ndim >= 2:
        theta = unwrap_along_time(theta, max_jump=max_jump)
    return DiamondIK(theta, *jacobians(p, theta))


def _ik_of_floats(f: IKFloats) -> DiamondIK:
    N3, N5 = np.array(f.N3).reshape(2, 2), np.array(f.N5).reshape(2, 2)
    return DiamondIK(np.array(f.theta), np.array(f.J23).reshape(2, 2), np.array(f.J45).reshape(2, 2), N3, N5,
                     np.array((f.N3[:2], f.N5[:2])))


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
    cw, sw = lw2 * np.cos(ik.theta), lw2 * np.sin(ik.theta)  # x_k e(θ_k) ω_k² by components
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
    """``np.unwrap`` over axis 0 (time), then reject branch jumps (θ2, θ5 cross ±180°).

    Why: docs/decisions/diamond-angle-unwrapping.md.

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

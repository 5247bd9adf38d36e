"""Closed-form inverse kinematics of the 8 legs (Silva Rico 2009, §2.2, eqs. 2.19–2.47).

Order of solution (thesis): θ2, θ19, θ21, θ16, θ15, θ17, θ6, θ12, θ9 = :data:`IK_ORDER`. Every
``A cθ + B sθ + C = 0`` is solved with atan2 (the thesis' Appendix A, with atan2 for tan⁻¹(B/A)).
Root choices are description flags (``theta2_root``, ``theta19_root``, ``theta6_mode``,
``theta16_policy``; docs/decisions/octopod-kinematics-roots.md–4.14).

# code      thesis        meaning                                              unit  shape
# feet      d0 = d_x0i..  world foot-tip positions (origin of 17i)              m     (N, 8, 3)
# p         a·(d0 − x_c)  foot in the module frame c_j (§2.2)                   m     (N, 8, 3)
# u, v      c_2i, c_3i    p_x − d_x, p_y − d_y                                  m     (N, 8)
# Z         c_1i          p_z − d_z − d3 + d18 (foot height over joint 19)      m     (N, 8)
# X         —             in-plane reach from joint 19 along x_2i               m     (N, 8)
# sigma     θ19 + θ21     foot-link pitch in the leg plane                      rad   (N, 8)
# M         Cm·Ry(−θ21)   Rx(θ15) Ry(θ16) Rz(θ17) = (R_12i^0)ᵀ                  —     (N, 8, 3, 3)
# theta     θ_ki          joint angles, last axis in IK_ORDER                   rad   (N, 8, 9)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import BranchJumpError, ShapeError
from closed_chain_sim.core.spatial import rotate_back
from closed_chain_sim.core.trig import RATIO_TOL, TrigRoots, trig_ratio, trig_roots, wrap
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite, checked_array

from ..model import OctopodModel, as_model
from ..params import (
    IK_ORDER,
    THETA15,
    THETA16,
    THETA17,
    OctopodParams,
)
from .frames import ModuleState, check_module_state, compose_y, compose_z

__all__ = ['IK_ORDER', 'LegIK', 'leg_ik', 'reach_margin', 'wrap']

_BOUNDS = {
    'theta2': 'the foot lies inside the circle of radius |d5 - d22| about the hip axis (lateral offset)',
    'theta19': 'the distance from joint 19 to the foot is outside [|d20 - d14|, d20 + d14]',
    'theta6': 'the five-bar cannot be assembled: |J6 - J12| is outside [|d7 - d10|, d7 + d10]',
}
_EQ = {'theta2': 'eq. 2.21', 'theta19': 'eq. 2.26', 'theta6': 'eq. 2.43'}
_SPHERICAL = [THETA15, THETA16, THETA17]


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
            ``R_cj^0 Rz(θ2) Ry(θ19 + θ21)``; ``R_17^12 = R_12ᵀ`` (docs/decisions/octopod-dynamics-body-equations.md).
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


class _Position(NamedTuple):
    """The position solution of one or N samples before any continuity handling."""

    theta: F64  # (..., 8, 9) wrapped
    p: F64
    X: F64
    Z: F64
    R_c: F64
    R_12: F64
    roots: dict[str, tuple[F64, F64]]  # θ2, θ19, θ6: (chosen root, other root), not wrapped
    margin: F64  # (..., 8, 3)


def _where(angle: str, index: tuple[int, ...]) -> str:
    """``'leg 3 theta19 (eq. 2.26) sample (12,)'``: the 1-based leg is the last index."""
    sample = f' sample {index[:-1]}' if len(index) > 1 else ''
    return f'leg {index[-1] + 1} {angle} ({_EQ[angle]}){sample}'


def _roots(A: F64, B: F64, C: F64, angle: str, *, strict: bool) -> TrigRoots:
    """Both roots of ``A cθ + B sθ + C = 0``; with ``strict`` an unreachable sample raises
    (naming the leg, the equation and the violated bound), else its roots are NaN."""
    if strict:
        return trig_roots(A, B, C, where=lambda index: _where(angle, index), detail=_BOUNDS[angle])
    ratio = trig_ratio(A, B, C)
    real = np.abs(ratio) <= 1.0 + RATIO_TOL
    return TrigRoots(delta=np.where(real, np.arctan2(B, A), np.nan),
                     gamma=np.arccos(np.clip(ratio, -1.0, 1.0)), ratio=ratio)


def _position(model: OctopodModel, modules: ModuleState, feet: F64, *, strict: bool = True) -> _Position:
    """Eqs. 2.19–2.47 for validated inputs (all legs, any leading shape)."""
    params, g = model.params, model.geom
    R_c = modules.R[..., model.leg_module, :, :]
    p = rotate_back(R_c, feet - modules.x_c[..., model.leg_module, :])  # (R_cj^0)ᵀ (d0 − x_c), §2.2
    u = p[..., 0] - g.d_x  # c_2i
    v = p[..., 1] - g.d_y  # c_3i
    Z = p[..., 2] - g.d_z - g.d3 + g.d18  # c_1i

    # θ2, eqs. 2.20–2.21: A1 cθ2 + B1 sθ2 + C1 = 0, A1 = v, B1 = −u, C1 = d22 − d5 (2.20.b corrected).
    r2 = _roots(v, -u, model.C1, 'theta2', strict=strict)
    q2 = r2.root(params.theta2_root)
    X = u * np.cos(q2) + v * np.sin(q2) - g.d4

    # θ19, eqs. 2.22–2.26 (θ21 eliminated from 2.22–2.23).
    A2 = -2.0 * g.d20 * X
    B2 = 2.0 * g.d20 * Z
    C2 = X * X + Z * Z + g.d20**2 - g.d14**2
    r19 = _roots(A2, B2, C2, 'theta19', strict=strict)
    q19 = r19.root(params.theta19_root)
    c19, s19 = np.cos(q19), np.sin(q19)

    # θ21, eqs. 2.24–2.28: A3 = d14 cθ21, B3 = d14 sθ21.
    A3 = X * c19 - Z * s19 - g.d20
    B3 = -(X * s19 + Z * c19)
    q21 = np.arctan2(B3, A3)
    sigma = q19 + q21
    cs, ss = np.cos(sigma), np.sin(sigma)

    # Spherical joint, eqs. 2.29–2.38: frame 17i is parallel to the world frame, so
    # Rx(θ15) Ry(θ16) Rz(θ17) = M = R_12ᵀ with R_12 = R_c Rz(θ2) Ry(σ).
    R_12 = compose_y(compose_z(R_c, q2), sigma)
    s16 = np.clip(R_12[..., 2, 0], -1.0, 1.0)  # M13 = A4
    c16 = np.sqrt(1.0 - s16 * s16)  # B4: "se elige la raíz positiva"
    q16 = np.arctan2(s16, c16)
    q15 = np.arctan2(-R_12[..., 2, 1], R_12[..., 2, 2])  # atan2(−M23, M33): the A5/B5 the thesis omits
    q17 = np.arctan2(-R_12[..., 1, 0], R_12[..., 0, 0])  # atan2(−M12, M11): the one root valid for all legs

    # θ6, eqs. 2.39–2.43: |J12 − J9| = d10 (five-bar assembly mode = params.theta6_mode).
    d7, d13, d18, d20 = g.d7, g.d13, g.d18, g.d20
    A7 = -2.0 * d7 * (d20 * c19 - d13 * cs)
    B7 = -2.0 * d7 * (d18 + d20 * s19 - d13 * ss)
    C7 = model.C7_0 - 2.0 * d13 * d20 * np.cos(q21) + 2.0 * d18 * d20 * s19 - 2.0 * d13 * d18 * ss
    r6 = _roots(A7, B7, C7, 'theta6', strict=strict)
    q6 = r6.root(params.theta6_mode)
    c6, s6 = np.cos(q6), np.sin(q6)

    # θ12, eq. 2.44: A8 = (J12 − J9)_x, B8 = (J12 − J9)_z in the leg plane.
    A8 = d20 * c19 - d7 * c6 - d13 * cs
    B8 = -d18 - d20 * s19 + d7 * s6 + d13 * ss
    q12 = np.arctan2(B8, A8) + sigma
    # θ9, eqs. 2.45–2.47: A9 = d10 cθ9, B9 = d10 sθ9.
    A9 = -d7 + d20 * np.cos(q19 - q6) - d13 * np.cos(sigma - q6) + d18 * s6
    B9 = d18 * c6 + d20 * np.sin(q19 - q6) - d13 * np.sin(sigma - q6)
    q9 = np.arctan2(B9, A9)

    theta = wrap(np.stack([q2, q19, q21, q16, q15, q17, q6, q12, q9], axis=-1))  # IK_ORDER
    roots = {'theta2': (q2, r2.root(-params.theta2_root)), 'theta19': (q19, r19.root(-params.theta19_root)),
             'theta6': (q6, r6.root(-params.theta6_mode))}
    margin = np.stack([r2.margin, r19.margin, r6.margin], axis=-1)
    return _Position(theta=theta, p=p, X=X, Z=Z, R_c=R_c, R_12=R_12, roots=roots, margin=margin)


def leg_ik(
    model: OctopodModel | OctopodParams,
    module_states: ModuleState,
    feet: ArrayLike,
    *,
    trajectory: bool = False,
    previous: ArrayLike | None = None,
) -> LegIK:
    """Joint angles of all 8 legs from the module poses and world foot positions (thesis §2.2).

    θ2 (2.21), θ19 (2.26), θ21 (2.28), θ16/θ15/θ17 (2.29–2.38), θ6 (2.43), θ12 (2.44), θ9 (2.47).
    Leg i uses module ``LEG_MODULE[i]`` (legs 1–4 on module 1). Roots: ``theta2_root``,
    ``theta19_root``, ``theta6_mode`` of the description (docs/decisions/octopod-kinematics-roots.md).

    Args:
        model: the robot model (:func:`~octopod_ros.core.model.build_model`) or its description.
        module_states: module poses, x_c (..., 2, 3) and R (..., 2, 3, 3), world axes.
        feet: (..., 8, 3) world foot-tip positions (same leading shape: () or (N,)).
        trajectory: the leading axis is time: unwrap the angles along it, apply the θ16
            continuity policy, and raise BranchJumpError instead of switching roots silently.
        previous: (8, 9) angles of the sample before the first one (streaming use): the result is
            unwrapped next to it and checked for branch jumps against it; a batch given with
            ``previous`` is a stream continuing from it, each sample handled as the one-sample call
            given the result before it (bit for bit: the batch equals the calls one by one).

    Returns:
        LegIK with ``theta`` (..., 8, 9) in IK_ORDER and the intermediate quantities.

    Raises:
        ShapeError: wrong shapes, NaN/inf, or a module R that is not a rotation.
        UnreachableError: no real root; names the 1-based leg, the angle and the violated bound,
            e.g. ``'leg 3 theta19 (eq. 2.26): no real solution ... (the distance from joint 19 ...)'``.
        BranchJumpError: along a trajectory a sample is closer to the other root of θ2, θ19 or θ6.
    """
    model = as_model(model)
    feet = checked_array(feet, (8, 3), 'feet')
    lead = feet.shape[:-2]
    modules = check_module_state(module_states, lead)
    if trajectory and len(lead) != 1:
        msg = f'feet: trajectory=True needs a leading time axis (N, 8, 3), got {feet.shape}'
        raise ShapeError(msg)
    prev = None if previous is None else _previous(previous)
    sol = _position(model, modules, feet)
    theta, sign16 = sol.theta, np.ones(sol.theta.shape[:-1])
    if trajectory or prev is not None:
        theta, sign16 = _continuity(model.params, sol, prev)
    return LegIK(theta=theta, p=sol.p, X=sol.X, Z=sol.Z, R_c=sol.R_c, R_12=sol.R_12, margin=sol.margin,
                 c16_sign=sign16)


# ---------------------------------------------------------------------------- continuity
def _previous(previous: ArrayLike) -> F64:
    """The ``previous`` angles as a finite (8, 9) array."""
    prev = as_array(previous, 'previous')
    if prev.shape != (8, 9):
        msg = f'previous: expected (8, 9), got {prev.shape}'
        raise ShapeError(msg)
    check_finite(prev, 'previous')
    return prev


def _check_jump(chosen: F64, other: F64, prev: F64 | None, angle: str, mode: str, offset: int) -> None:
    """BranchJumpError if a sample lies closer to the other root than to its predecessor.

    ``chosen``, ``other``: (N, 8) roots; ``prev``: (8,) the sample before ``chosen[0]``, or None to
    compare consecutive samples of ``chosen``; ``offset``: index of ``chosen[0]`` in the messages.
    """
    if prev is None:
        d_same = np.abs(wrap(np.diff(chosen, axis=0)))
        d_other = np.abs(wrap(other[1:] - chosen[:-1]))
    else:
        d_same = np.abs(wrap(chosen - prev))
        d_other = np.abs(wrap(other - prev))
    jump = d_other < d_same
    if np.any(jump):
        row, leg = (int(i) for i in np.argwhere(jump)[0][[0, -1]])
        k = row + offset
        msg = (f'leg {leg + 1} {angle}: sample {k} lies closer to the other root than to sample '
               f'{k - 1} ({d_other[row, leg]:.3g} < {d_same[row, leg]:.3g} rad); the trajectory would jump '
               f'from {mode} to the other branch (through or past a singular configuration)')
        raise BranchJumpError(msg)


def _flip_spherical(theta: F64) -> F64:
    """The other (θ15, θ16, θ17) solution: (θ15 + π, π − θ16, θ17 + π)."""
    out = theta.copy()
    out[..., THETA15] = wrap(theta[..., THETA15] + np.pi)
    out[..., THETA16] = wrap(np.pi - theta[..., THETA16])
    out[..., THETA17] = wrap(theta[..., THETA17] + np.pi)
    return out


def _continuity(params: OctopodParams, sol: _Position, prev: F64 | None, offset: int = 0) -> tuple[F64, F64]:
    """Branch checks, θ16 policy and unwrapping along the time axis
    (docs/decisions/octopod-kinematics-spherical-angles.md–4.14).

    ``offset``: index of the first sample in the error messages.

    Returns:
        (θ, sign of cθ16), the leading shape of ``sol.theta``.
    """
    if prev is not None and sol.theta.ndim == 3 and sol.theta.shape[0] > 1:
        return _stream(params, sol, prev)
    one_sample = sol.theta.ndim == 2
    theta = sol.theta[None] if one_sample else sol.theta  # (N, 8, 9)
    modes = {'theta2': params.theta2_root, 'theta19': params.theta19_root, 'theta6': params.theta6_mode}
    for angle, (chosen, other) in sol.roots.items():
        c, o = np.atleast_2d(chosen), np.atleast_2d(other)
        mode = 'root "+"' if modes[angle] > 0 else 'root "-"'
        if prev is not None:
            _check_jump(c[:1], o[:1], prev[:, IK_ORDER.index(angle)], angle, mode, offset)
        if c.shape[0] > 1:
            _check_jump(c, o, None, angle, mode, 1)
    sign16 = np.ones(theta.shape[:-1])
    if params.theta16_policy == 'continuous':
        # Toggle the sign of cθ16 whenever the flipped triple continues the previous sample better.
        flipped = _flip_spherical(theta)
        d_same = np.abs(wrap(np.diff(theta[..., _SPHERICAL], axis=0))).sum(axis=-1)
        d_flip = np.abs(wrap(flipped[1:, :, _SPHERICAL] - theta[:-1, :, _SPHERICAL])).sum(axis=-1)
        toggles = np.concatenate([np.zeros((1, theta.shape[1]), dtype=int), (d_flip < d_same).astype(int)])
        if prev is not None:
            d0 = np.abs(wrap(theta[0, :, _SPHERICAL].T - prev[:, _SPHERICAL])).sum(axis=-1)
            d0f = np.abs(wrap(flipped[0, :, _SPHERICAL].T - prev[:, _SPHERICAL])).sum(axis=-1)
            toggles[0] = d0f < d0
        odd = (np.cumsum(toggles, axis=0) % 2).astype(bool)
        theta = np.where(odd[..., None], flipped, theta)
        sign16 = np.where(odd, -1.0, 1.0)
    if prev is not None:
        theta[0] = prev + wrap(theta[0] - prev)
    theta = np.unwrap(theta, axis=0)
    return (theta[0], sign16[0]) if one_sample else (theta, sign16)


def _stream(params: OctopodParams, sol: _Position, prev: F64) -> tuple[F64, F64]:
    """A batch that continues from ``prev`` (a stream of ticks): sample after sample, each exactly as
    the one-sample call given the result before it, so that a stream gives the same bits however it
    is cut into batches (the IK node solves the ticks queued in the clock window at once;
    docs/decisions/speed-batching-nodes.md). The position solution is per sample already."""
    theta = np.empty_like(sol.theta)
    sign16 = np.empty(sol.theta.shape[:-1])
    for k in range(sol.theta.shape[0]):
        one = sol._replace(theta=sol.theta[k].copy(), roots={a: (c[k], o[k]) for a, (c, o) in sol.roots.items()})
        theta[k], sign16[k] = _continuity(params, one, prev, offset=k)
        prev = theta[k]
    return theta, sign16


# ---------------------------------------------------------------------------- margins
def reach_margin(model: OctopodModel | OctopodParams, module_states: ModuleState, feet: ArrayLike) -> F64:
    """Workspace margins ``1 − |C|/√(A² + B²)`` of the θ2, θ19, θ6 equations, without raising.

    For planners and tests: a foot is reachable (in the configured branches) iff all three margins
    are ≥ 0 (up to 1e-12). An unreachable θ2 makes the later margins NaN, an unreachable θ19 the
    θ6 margin NaN.

    Args:
        model, module_states, feet: as :func:`leg_ik`.

    Returns:
        (..., 8, 3) margins (negative or NaN = unreachable).

    Raises:
        ShapeError: wrong shapes or NaN input.
    """
    model = as_model(model)
    feet = checked_array(feet, (8, 3), 'feet')
    modules = check_module_state(module_states, feet.shape[:-2])
    with np.errstate(invalid='ignore'):
        return _position(model, modules, feet, strict=False).margin

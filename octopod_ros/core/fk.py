"""Forward kinematics of the lower chain, the upper chain and the five-bar (spec octopod §2.10, §1.4).

Joint points in the leg plane (spec §1.4 [D]), coordinates (x, z) along (x_2i, z_2i) with the
origin at 5i (joint-6 axis); the lateral coordinate y along y_2i is measured from the hip:

# point  (x, z)                                   y (frame 2i)
# J6     (0, 0)                                   d5
# J19    (0, −d18)                                d5
# J9     J6 + d7 (cθ6, −sθ6)                      d5 + d8
# J21    J19 + d20 (cθ19, −sθ19)                  d5
# J12    J21 − d13 (cσ, −sσ),  σ = θ19 + θ21      d5 − d22
# foot   J21 + d14 (cσ, −sσ)                      d5 − d22

All functions take all 8 legs at once with an optional leading time axis.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import UnreachableError
from closed_chain_sim.core.validate import as_array, check_finite, check_shape

from .frames import ModuleState
from .ik import check_module_state, wrap
from .params import LEG_MODULE, THETA2, THETA6, THETA9, THETA12, THETA19, THETA21, OctopodParams

F64 = NDArray[np.float64]
_LEG_MODULE = np.array(LEG_MODULE)

JOINT_POINTS: tuple[str, ...] = ('hip', 'j6', 'j19', 'j9', 'j12', 'j21', 'foot')
"""Order of the point axis of :func:`joint_points`: origin 2i (hip axis, joint θ2), joint 6 (5i/6i),
joint 19 (19i), joint 9 (9i), joint 12 (12i), joint 21 (21i), foot tip (17i, spherical joint)."""
HIP, J6, J19, J9, J12, J21, FOOT = range(7)


class FiveBarFK(NamedTuple):
    """Result of :func:`fk_fivebar` (shapes (..., 8)).

    Attributes:
        theta21, theta9, theta12: passive five-bar angles [rad], wrapped to (−π, π].
        side: sign of (J9 − J21) × (J12 − J21) in the (x, z) leg plane, the circle-intersection branch.
    """

    theta21: F64
    theta9: F64
    theta12: F64
    side: F64


def _theta(theta: ArrayLike) -> F64:
    theta = as_array(theta, 'theta')
    check_shape(theta, (8, 9), 'theta')
    check_finite(theta, 'theta')
    return theta


def _R2(R_c: F64, q2: F64) -> F64:
    c2, s2 = np.cos(q2)[..., None], np.sin(q2)[..., None]
    out = np.empty_like(R_c)
    out[..., :, 0] = R_c[..., :, 0] * c2 + R_c[..., :, 1] * s2
    out[..., :, 1] = -R_c[..., :, 0] * s2 + R_c[..., :, 1] * c2
    out[..., :, 2] = R_c[..., :, 2]
    return out


def plane_points(params: OctopodParams, theta: ArrayLike) -> F64:
    """(..., 8, 7, 3) joint points of :data:`JOINT_POINTS` in frame 2i (hip frame, spec §1.4).

    Uses θ6, θ19, θ21 (and θ9 only through J9 = J6 + d7(cθ6, −sθ6)); the hip point is the origin.
    """
    theta = _theta(theta)
    g = params.geom
    q6, q19 = theta[..., THETA6], theta[..., THETA19]
    sig = q19 + theta[..., THETA21]
    out = np.zeros((*theta.shape[:-1], 7, 3))
    x0, z0, y0 = g.d4, g.d3, g.d5
    out[..., J6, 0], out[..., J6, 1], out[..., J6, 2] = x0, y0, z0
    out[..., J19, 0], out[..., J19, 1], out[..., J19, 2] = x0, y0, z0 - g.d18
    out[..., J9, 0] = x0 + g.d7 * np.cos(q6)
    out[..., J9, 1] = y0 + g.d8
    out[..., J9, 2] = z0 - g.d7 * np.sin(q6)
    j21x = x0 + g.d20 * np.cos(q19)
    j21z = z0 - g.d18 - g.d20 * np.sin(q19)
    out[..., J21, 0], out[..., J21, 1], out[..., J21, 2] = j21x, y0, j21z
    cs, ss = np.cos(sig), np.sin(sig)
    out[..., J12, 0] = j21x - g.d13 * cs
    out[..., J12, 1] = y0 - g.d22
    out[..., J12, 2] = j21z + g.d13 * ss
    out[..., FOOT, 0] = j21x + g.d14 * cs
    out[..., FOOT, 1] = y0 - g.d22
    out[..., FOOT, 2] = j21z - g.d14 * ss
    return out


def joint_points(params: OctopodParams, module_states: ModuleState, theta: ArrayLike) -> F64:
    """(..., 8, 7, 3) world positions of the joint points :data:`JOINT_POINTS` (spec §4.2–4.4).

    ``r = x_cj + R_cj (r_h + Rz(θ2) r_plane)``; the points of the lower chain and of joint 9 follow
    from θ2, θ6, θ19, θ21.
    """
    theta = _theta(theta)
    x_c, R = check_module_state(module_states, theta.shape[:-2])
    R_c = R[..., _LEG_MODULE, :, :]
    R_2 = _R2(R_c, theta[..., THETA2])
    hip = x_c[..., _LEG_MODULE, :] + np.einsum(
        '...ij,...j->...i', R_c, np.broadcast_to(params.geom.r_h, R_c.shape[:-1]))
    local = plane_points(params, theta)
    return hip[..., None, :] + np.einsum('...ij,...kj->...ki', R_2, local)


def fk_foot(params: OctopodParams, module_states: ModuleState, theta: ArrayLike) -> F64:
    """(..., 8, 3) world foot positions by the lower chain θ2, θ19, θ21 (loop 1, spec §2.10)."""
    return joint_points(params, module_states, theta)[..., FOOT, :]


def fk_foot_upper(params: OctopodParams, module_states: ModuleState, theta: ArrayLike) -> F64:
    """(..., 8, 3) world foot by the upper chain θ2, θ6, θ9, θ12 (spec §2.10).

    ``T_{0,cj} T_{cj,2i} T_{2i,5i} Tz5(θ6) T_{6i,9i} T_{9i,12i} Tz1(d13 + d14)``.
    """
    theta = _theta(theta)
    x_c, R = check_module_state(module_states, theta.shape[:-2])
    g = params.geom
    q6 = theta[..., THETA6]
    a = q6 + theta[..., THETA9]
    b = a + theta[..., THETA12]
    x = g.d4 + g.d7 * np.cos(q6) + g.d10 * np.cos(a) + (g.d13 + g.d14) * np.cos(b)
    z = g.d3 - g.d7 * np.sin(q6) - g.d10 * np.sin(a) - (g.d13 + g.d14) * np.sin(b)
    y = g.d5 + g.d8 - g.d11 + 0.0 * x
    R_c = R[..., _LEG_MODULE, :, :]
    R_2 = _R2(R_c, theta[..., THETA2])
    hip = x_c[..., _LEG_MODULE, :] + np.einsum('...ij,...j->...i', R_c, np.broadcast_to(g.r_h, R_c.shape[:-1]))
    return hip + np.einsum('...ij,...j->...i', R_2, np.stack([x, y, z], axis=-1))


def foot_link_R(module_states: ModuleState, theta: ArrayLike) -> F64:
    """(..., 8, 3, 3) world rotation of body 7i ``R_12i^0 = R_cj^0 Rz(θ2) Ry(θ19 + θ21)`` (spec §1.4)."""
    theta = _theta(theta)
    _, R = check_module_state(module_states, theta.shape[:-2])
    R_2 = _R2(R[..., _LEG_MODULE, :, :], theta[..., THETA2])
    sig = theta[..., THETA19] + theta[..., THETA21]
    cs, ss = np.cos(sig)[..., None], np.sin(sig)[..., None]
    out = np.empty_like(R_2)
    out[..., :, 0] = R_2[..., :, 0] * cs - R_2[..., :, 2] * ss
    out[..., :, 1] = R_2[..., :, 1]
    out[..., :, 2] = R_2[..., :, 0] * ss + R_2[..., :, 2] * cs
    return out


def fivebar_side(params: OctopodParams, theta: ArrayLike) -> F64:
    """(..., 8) intersection branch ``sign((J9 − J21) × (J12 − J21))_y`` in the (x, z) plane of a solution."""
    pts = plane_points(params, theta)
    a = pts[..., J9, :] - pts[..., J21, :]
    b = pts[..., J12, :] - pts[..., J21, :]
    return np.sign(a[..., 0] * b[..., 2] - a[..., 2] * b[..., 0])


def fk_fivebar(params: OctopodParams, theta6: ArrayLike, theta19: ArrayLike, side: ArrayLike) -> FiveBarFK:
    """Passive five-bar angles from the actuated θ6, θ19 (spec §2.10).

    J12 is the intersection of the circles (J9, d10) and (J21, d13) on side ``side`` of the line
    J21 → J9 (see :func:`fivebar_side`); then θ19 + θ21 = atan2(−(J21 − J12)_z, (J21 − J12)_x) and
    θ6 + θ9 = atan2(−(J12 − J9)_z, (J12 − J9)_x); θ12 by the angle closure.

    Args:
        params: robot description.
        theta6, theta19: (..., 8) actuated angles [rad].
        side: ±1, broadcastable to (..., 8).

    Raises:
        ShapeError: wrong shapes or NaN.
        UnreachableError: the circles do not intersect (names the leg).
    """
    q6 = as_array(theta6, 'theta6')
    q19 = as_array(theta19, 'theta19')
    check_shape(q6, (8,), 'theta6')
    check_shape(q19, (8,), 'theta19')
    check_finite(q6, 'theta6')
    check_finite(q19, 'theta19')
    side = np.broadcast_to(as_array(side, 'side'), q6.shape)
    g = params.geom
    j9x, j9z = g.d7 * np.cos(q6), -g.d7 * np.sin(q6)
    j21x, j21z = g.d20 * np.cos(q19), -g.d18 - g.d20 * np.sin(q19)
    ex, ez = j9x - j21x, j9z - j21z
    dist = np.hypot(ex, ez)
    # Distance a along J21→J9 of the chord from J21 (law of cosines); h its half-length.
    a = (g.d13**2 - g.d10**2 + dist**2) / (2.0 * dist)
    h2 = g.d13**2 - a * a
    if np.any(~(h2 >= -1e-15)):
        index = tuple(int(i) for i in np.argwhere(~(h2 >= -1e-15))[0])
        ratio = float(np.abs(a[index]) / g.d13[index[-1]])
        where = f'leg {index[-1] + 1} theta12 (five-bar FK, spec §2.10)'
        raise UnreachableError(where, index=index, ratio=ratio,
                               detail='circles (J9, d10) and (J21, d13) do not intersect')
    h = np.sqrt(np.maximum(h2, 0.0))
    ux, uz = ex / dist, ez / dist
    # (J9 − J21) × (J12 − J21) along y in (x, z): e_x b_z − e_z b_x, with b = a u + s h n, n = (−uz, ux)·
    j12x = j21x + a * ux - side * h * uz
    j12z = j21z + a * uz + side * h * ux
    sig = np.arctan2(-(j21z - j12z), j21x - j12x)
    q21 = sig - q19
    a69 = np.arctan2(-(j12z - j9z), j12x - j9x)
    q9 = a69 - q6
    q12 = sig - a69
    return FiveBarFK(theta21=wrap(q21), theta9=wrap(q9), theta12=wrap(q12), side=np.sign(side) + 0.0 * q6)

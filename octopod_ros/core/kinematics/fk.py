"""Forward kinematics of the lower chain, the upper chain and the five-bar (Silva Rico 2009, §2.2).

The thesis solves the inverse problem only; these forward maps (docs/decisions/octopod-kinematics-branch-continuity.md)
close its loops for tests and drawing. Joint points in the leg plane (from the link transforms of
§2.2, eqs. 2.9–2.18), coordinates (x, z) along (x_2i, z_2i) with the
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
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import UnreachableError
from closed_chain_sim.core.spatial import rotate
from closed_chain_sim.core.trig import wrap
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, checked_array

from ..model import OctopodModel, as_model
from ..params import LEG_MODULE, THETA2, THETA6, THETA9, THETA12, THETA19, THETA21, OctopodParams
from .frames import ModuleState, check_module_state, compose_y, compose_z

__all__ = [
    'FOOT', 'HIP', 'J6', 'J9', 'J12', 'J19', 'J21', 'JOINT_POINTS', 'FiveBarFK', 'fivebar_side', 'fk_fivebar',
    'fk_foot', 'fk_foot_upper', 'foot_link_R', 'joint_points', 'plane_points',
]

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
    return checked_array(theta, (8, 9), 'theta')


def _hip_frames(model: OctopodModel, module_states: ModuleState, theta: F64) -> tuple[F64, F64]:
    """Hip frames ``R_2i = R_cj Rz(θ2)`` (..., 8, 3, 3) and world hip points (..., 8, 3) of every leg."""
    modules = check_module_state(module_states, theta.shape[:-2])
    R_c = modules.R[..., model.leg_module, :, :]
    hip = modules.x_c[..., model.leg_module, :] + rotate(R_c, model.geom.r_h)
    return compose_z(R_c, theta[..., THETA2]), hip


def plane_points(model: OctopodModel | OctopodParams, theta: ArrayLike) -> F64:
    """(..., 8, 7, 3) joint points of :data:`JOINT_POINTS` in frame 2i (hip frame, module docstring).

    Uses θ6, θ19, θ21 (and θ9 only through J9 = J6 + d7(cθ6, −sθ6)); the hip point is the origin.
    """
    theta = _theta(theta)
    g = as_model(model).geom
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


def joint_points(model: OctopodModel | OctopodParams, module_states: ModuleState, theta: ArrayLike) -> F64:
    """(..., 8, 7, 3) world positions of the joint points :data:`JOINT_POINTS` (thesis §3.2).

    ``r = x_cj + R_cj r_h + R_2i r_plane``; the points of the lower chain and of joint 9 follow
    from θ2, θ6, θ19, θ21.
    """
    model = as_model(model)
    theta = _theta(theta)
    R_2, hip = _hip_frames(model, module_states, theta)
    local = plane_points(model, theta)
    return hip[..., None, :] + rotate(R_2[..., None, :, :], local)


def fk_foot(model: OctopodModel | OctopodParams, module_states: ModuleState, theta: ArrayLike) -> F64:
    """(..., 8, 3) world foot positions by the lower chain θ2, θ19, θ21 (loop 1, eq. 2.19)."""
    return joint_points(model, module_states, theta)[..., FOOT, :]


def fk_foot_upper(model: OctopodModel | OctopodParams, module_states: ModuleState, theta: ArrayLike) -> F64:
    """(..., 8, 3) world foot by the upper chain θ2, θ6, θ9, θ12 (loop 2, eqs. 2.39–2.41).

    ``T_{0,cj} T_{cj,2i} T_{2i,5i} Tz5(θ6) T_{6i,9i} T_{9i,12i} Tz1(d13 + d14)``.
    """
    model = as_model(model)
    theta = _theta(theta)
    g = model.geom
    q6 = theta[..., THETA6]
    a = q6 + theta[..., THETA9]
    b = a + theta[..., THETA12]
    x = g.d4 + g.d7 * np.cos(q6) + g.d10 * np.cos(a) + (g.d13 + g.d14) * np.cos(b)
    z = g.d3 - g.d7 * np.sin(q6) - g.d10 * np.sin(a) - (g.d13 + g.d14) * np.sin(b)
    y = np.broadcast_to(g.d5 + g.d8 - g.d11, x.shape)
    R_2, hip = _hip_frames(model, module_states, theta)
    return hip + rotate(R_2, np.stack([x, y, z], axis=-1))


def foot_link_R(module_states: ModuleState, theta: ArrayLike) -> F64:
    """(..., 8, 3, 3) world rotation of body 7i ``R_12i^0 = R_cj^0 Rz(θ2) Ry(θ19 + θ21)`` (thesis §2.2)."""
    theta = _theta(theta)
    R = check_module_state(module_states, theta.shape[:-2]).R
    R_2 = compose_z(R[..., list(LEG_MODULE), :, :], theta[..., THETA2])
    return compose_y(R_2, theta[..., THETA19] + theta[..., THETA21])


def fivebar_side(model: OctopodModel | OctopodParams, theta: ArrayLike) -> F64:
    """(..., 8) intersection branch ``sign((J9 − J21) × (J12 − J21))_y`` in the (x, z) plane of a solution."""
    pts = plane_points(model, theta)
    a = pts[..., J9, :] - pts[..., J21, :]
    b = pts[..., J12, :] - pts[..., J21, :]
    return np.sign(a[..., 0] * b[..., 2] - a[..., 2] * b[..., 0])


def fk_fivebar(model: OctopodModel | OctopodParams, theta6: ArrayLike, theta19: ArrayLike,
               side: ArrayLike) -> FiveBarFK:
    """Passive five-bar angles from the actuated θ6, θ19 (circle intersection,
    docs/decisions/octopod-kinematics-branch-continuity.md).

    J12 is the intersection of the circles (J9, d10) and (J21, d13) on side ``side`` of the line
    J21 → J9 (see :func:`fivebar_side`); then θ19 + θ21 = atan2(−(J21 − J12)_z, (J21 − J12)_x) and
    θ6 + θ9 = atan2(−(J12 − J9)_z, (J12 − J9)_x); θ12 by the angle closure.

    Args:
        model: the robot model or its description.
        theta6, theta19: (..., 8) actuated angles [rad].
        side: ±1, broadcastable to (..., 8).

    Raises:
        ShapeError: wrong shapes or NaN.
        UnreachableError: the circles do not intersect (names the leg).
    """
    q6 = checked_array(theta6, (8,), 'theta6')
    q19 = checked_array(theta19, (8,), 'theta19')
    side = np.broadcast_to(as_array(side, 'side'), q6.shape)
    g = as_model(model).geom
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
        where = f'leg {index[-1] + 1} theta12 (five-bar FK)'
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
    return FiveBarFK(theta21=wrap(q21), theta9=wrap(q9), theta12=wrap(q12), side=np.sign(side))

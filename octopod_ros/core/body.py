"""Rotations, angular velocities/accelerations and CG accelerations of all bodies (spec octopod §4.4).

Everything is in WORLD axes (z up); the Newton–Euler assembly rotates to body frames with
``R_kᵀ`` (thesis eqs. 3.3–3.60). Leg bodies on the body axis (size 5) in the order
:data:`BODY_NAMES` = b3 (hip, frame 2i), b4 (upper arm, 6i), b5 (lower arm, 19i), b6 (coupler, 9i),
b7 (foot link, 12i).

# code       thesis        meaning                                          unit     shape
# R          R_k^0         body → world rotation of leg bodies 3i..7i       —        (..., 8, 5, 3, 3)
# omega      Ω_k           angular velocity                                 rad/s    (..., 8, 5, 3)
# alpha      α_k           angular acceleration                             rad/s²   (..., 8, 5, 3)
# r_G        —             CG position                                      m        (..., 8, 5, 3)
# v_G        —             CG velocity                                      m/s      (..., 8, 5, 3)
# a_G        a_Gk          CG acceleration                                  m/s²     (..., 8, 5, 3)
# points     —             joint points, fk.JOINT_POINTS order              m        (..., 8, 7, 3)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ShapeError
from closed_chain_sim.core.spatial import cross as _cross
from closed_chain_sim.core.validate import as_array, check_shape

from .frames import ModuleAccel, ModuleState, ModuleTwist
from .ik import LegIK, check_finite_fast, check_module_state
from .params import (
    BODY_NAMES,
    LEG_MODULE,
    THETA2,
    THETA6,
    THETA9,
    THETA12,
    THETA19,
    THETA21,
    OctopodParams,
)

F64 = NDArray[np.float64]
_LEG_MODULE = np.array(LEG_MODULE)

__all__ = ['BODY_NAMES', 'BodyKinematics', 'body_kinematics']


class BodyKinematics(NamedTuple):
    """Kinematics of bodies 1, 2 and 3i–7i, all vectors and matrices in WORLD axes.

    Leg bodies (axis -3 / -2 of size 5 = BODY_NAMES b3..b7, frames 2i, 6i, 19i, 9i, 12i):
        R: (..., 8, 5, 3, 3) body → world rotations R_2i, R_6i, R_19i, R_9i, R_12i (spec §4.2).
        omega: (..., 8, 5, 3) angular velocities Ω3..Ω7.
        alpha: (..., 8, 5, 3) angular accelerations α3..α7.
        r_G: (..., 8, 5, 3) world CG positions (CG from ``params.geom.c`` in the body frames).
        v_G: (..., 8, 5, 3) CG velocities.
        a_G: (..., 8, 5, 3) CG accelerations a_G3..a_G7.
    Joint points (fk.JOINT_POINTS: hip, j6, j19, j9, j12, j21, foot), the point of each joint wrench:
        points: (..., 8, 7, 3) world positions; origin of frames 2i, 6i, 19i, 9i, 12i, 21i, 17i.
        v_points: (..., 8, 7, 3) world velocities of those points (the foot's equals foot_vel).
        a_points: (..., 8, 7, 3) world accelerations of those points (the foot's equals foot_acc).
    Modules (axis -2 / -3 of size 2 = module 1, module 2; frames c1, c2):
        R_m: (..., 2, 3, 3), omega_m, alpha_m, r_Gm (= x_c), v_Gm, a_Gm: (..., 2, 3).
        r_s: (..., 2, 3) world position of the inter-module spherical joint computed from module 1
            and from module 2 (equal when the module poses are consistent), spec Q4.
    """

    R: F64
    omega: F64
    alpha: F64
    r_G: F64
    v_G: F64
    a_G: F64
    points: F64
    v_points: F64
    a_points: F64
    R_m: F64
    omega_m: F64
    alpha_m: F64
    r_Gm: F64
    v_Gm: F64
    a_Gm: F64
    r_s: F64


def body_kinematics(
    params: OctopodParams,
    module_states: ModuleState,
    ik: LegIK,
    module_twists: ModuleTwist,
    theta_dot: ArrayLike,
    module_accs: ModuleAccel,
    theta_ddot: ArrayLike,
) -> BodyKinematics:
    """Body kinematics of §4.4 for all samples (world axes).

    Ω3 = Ω_j + θ̇2 k2, Ω4 = Ω3 + θ̇6 j2, Ω5 = Ω3 + θ̇19 j2, Ω6 = Ω4 + θ̇9 j2, Ω7 = Ω6 + θ̇12 j2;
    α likewise with the ``Ω × (θ̇ axis)`` terms; a_G by ``acc(α, Ω, r) = α × r + Ω × (Ω × r)``
    along the chain hip → J6 → J9 → J12 (and hip → J19), spec §4.4.

    Args:
        params: robot description.
        module_states: module poses (..., 2, 3) / (..., 2, 3, 3).
        ik: position solution of the same samples.
        module_twists, module_accs: module velocities and accelerations, world axes.
        theta_dot, theta_ddot: (..., 8, 9) from :mod:`rates`.

    Raises:
        ShapeError: mismatched shapes or NaN.
    """
    lead = ik.theta.shape[:-2]
    x_c, R = check_module_state(module_states, lead)
    v_c = _arr(module_twists.v_c, (2, 3), lead, 'module_twists.v_c')
    om = _arr(module_twists.omega, (2, 3), lead, 'module_twists.omega')
    a_c = _arr(module_accs.a_c, (2, 3), lead, 'module_accs.a_c')
    al = _arr(module_accs.alpha, (2, 3), lead, 'module_accs.alpha')
    qd = _arr(theta_dot, (8, 9), lead, 'theta_dot')
    qdd = _arr(theta_ddot, (8, 9), lead, 'theta_ddot')
    g = params.geom
    q = ik.theta
    lm = _LEG_MODULE
    R_c = R.take(lm, axis=-3)
    c2, s2 = np.cos(q[..., THETA2]), np.sin(q[..., THETA2])
    R_2 = np.empty_like(R_c)  # R_c Rz(θ2)
    R_2[..., :, 0] = R_c[..., :, 0] * c2[..., None] + R_c[..., :, 1] * s2[..., None]
    R_2[..., :, 1] = R_c[..., :, 1] * c2[..., None] - R_c[..., :, 0] * s2[..., None]
    R_2[..., :, 2] = R_c[..., :, 2]
    a6 = q[..., THETA6]
    a9 = a6 + q[..., THETA9]
    # R_2 Ry(a) for a = θ6, θ19, θ6 + θ9, θ19 + θ21 (= θ6 + θ9 + θ12 by the closure), spec §4.2.
    angles = np.stack([a6, q[..., THETA19], a9, q[..., THETA19] + q[..., THETA21]], axis=-1)
    ca, sa = np.cos(angles)[..., None], np.sin(angles)[..., None]
    Rb = np.empty((*lead, 8, 5, 3, 3))
    Rb[..., 0, :, :] = R_2
    R2e = R_2[..., None, :, :]
    Rb[..., 1:, :, 0] = R2e[..., :, 0] * ca - R2e[..., :, 2] * sa
    Rb[..., 1:, :, 1] = np.broadcast_to(R2e[..., :, 1], (*lead, 8, 4, 3))
    Rb[..., 1:, :, 2] = R2e[..., :, 0] * sa + R2e[..., :, 2] * ca
    R_6, R_19, R_9, R_12 = Rb[..., 1, :, :], Rb[..., 2, :, :], Rb[..., 3, :, :], Rb[..., 4, :, :]

    # Angular velocities and accelerations (world), spec §4.4.
    Om, Al = om.take(lm, axis=-2), al.take(lm, axis=-2)
    k2 = R_c[..., :, 2]
    j2 = R_2[..., :, 1]

    def rate(k: int) -> tuple[F64, F64]:
        return qd[..., k, None], qdd[..., k, None]

    d2, dd2 = rate(THETA2)
    O3 = Om + d2 * k2
    A3 = Al + dd2 * k2 + _cross(Om, d2 * k2)

    def child(O: F64, A: F64, k: int) -> tuple[F64, F64]:
        d, dd = rate(k)
        return O + d * j2, A + dd * j2 + _cross(O, d * j2)

    O4, A4 = child(O3, A3, THETA6)
    O5, A5 = child(O3, A3, THETA19)
    O6, A6 = child(O4, A4, THETA9)
    O7, A7 = child(O6, A6, THETA12)
    omega = np.stack([O3, O4, O5, O6, O7], axis=-2)
    alpha = np.stack([A3, A4, A5, A6, A7], axis=-2)

    # Joint points, their velocities and accelerations along the chain, spec §4.4.
    zero = np.zeros(8)
    r3 = _mv(R_c, np.broadcast_to(g.r_h, R_c.shape[:-1]))
    r4 = _mv(R_2, np.broadcast_to(g.r_5, R_c.shape[:-1]))
    r5 = _mv(R_2, np.broadcast_to(g.r_19, R_c.shape[:-1]))
    r6 = _mv(R_6, np.broadcast_to(np.stack([g.d7, g.d8, zero], -1), R_c.shape[:-1]))
    r7 = _mv(R_9, np.broadcast_to(np.stack([g.d10, -g.d11, zero], -1), R_c.shape[:-1]))
    r21 = _mv(R_19, np.broadcast_to(np.stack([g.d20, zero, zero], -1), R_c.shape[:-1]))
    rf = _mv(R_12, np.broadcast_to(np.stack([g.d14, -g.d22, zero], -1), R_c.shape[:-1]))
    x_l, v_l, a_l = x_c.take(lm, axis=-2), v_c.take(lm, axis=-2), a_c.take(lm, axis=-2)
    p_h, v_h, a_h = x_l + r3, v_l + _cross(Om, r3), a_l + _acc(Al, Om, r3)
    p6, v6, ac6 = p_h + r4, v_h + _cross(O3, r4), a_h + _acc(A3, O3, r4)
    p19, v19, ac19 = p_h + r5, v_h + _cross(O3, r5), a_h + _acc(A3, O3, r5)
    p9, v9, ac9 = p6 + r6, v6 + _cross(O4, r6), ac6 + _acc(A4, O4, r6)
    p12, v12, ac12 = p9 + r7, v9 + _cross(O6, r7), ac9 + _acc(A6, O6, r7)
    p21, v21, ac21 = p19 + r21, v19 + _cross(O5, r21), ac19 + _acc(A5, O5, r21)
    pf, vf, acf = p21 + rf, v21 + _cross(O7, rf), ac21 + _acc(A7, O7, rf)
    points = np.stack([p_h, p6, p19, p9, p12, p21, pf], axis=-2)
    v_points = np.stack([v_h, v6, v19, v9, v12, v21, vf], axis=-2)
    a_points = np.stack([a_h, ac6, ac19, ac9, ac12, ac21, acf], axis=-2)

    # CGs: body k's CG = its frame origin + R_k c_k.
    origin = points[..., [0, 1, 2, 3, 4], :]
    v_origin = v_points[..., [0, 1, 2, 3, 4], :]
    a_origin = a_points[..., [0, 1, 2, 3, 4], :]
    rc = np.einsum('...ij,...j->...i', Rb, np.broadcast_to(g.c, Rb.shape[:-1]))
    r_G = origin + rc
    v_G = v_origin + _cross(omega, rc)
    a_G = a_origin + _acc(alpha, omega, rc)
    r_s = x_c + _mv(R, np.broadcast_to(params.r_s, x_c.shape))
    return BodyKinematics(
        R=Rb, omega=omega, alpha=alpha, r_G=r_G, v_G=v_G, a_G=a_G,
        points=points, v_points=v_points, a_points=a_points,
        R_m=R, omega_m=om, alpha_m=al, r_Gm=x_c, v_Gm=v_c, a_Gm=a_c, r_s=r_s,
    )


def _arr(value: ArrayLike, tail: tuple[int, ...], lead: tuple[int, ...], name: str) -> F64:
    arr = as_array(value, name)
    check_shape(arr, tail, name)
    if arr.shape[: arr.ndim - len(tail)] != lead:
        msg = f'{name}: expected leading shape {lead} (that of ik.theta), got {arr.shape}'
        raise ShapeError(msg)
    check_finite_fast(arr, name)
    return arr


def _mv(R: F64, x: F64) -> F64:
    return (R * x[..., None, :]).sum(axis=-1)




def _acc(alpha: F64, omega: F64, r: F64) -> F64:
    """acc(α, Ω, r) = α × r + Ω × (Ω × r) (spec §4.4)."""
    return _cross(alpha, r) + _cross(omega, _cross(omega, r))

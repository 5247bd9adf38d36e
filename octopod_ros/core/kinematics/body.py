"""Rotations, angular velocities/accelerations and CG accelerations of all bodies (Silva Rico 2009, §3.2).

Everything is in WORLD axes (z up); the Newton–Euler assembly rotates to body frames with
``R_kᵀ`` (thesis eqs. 3.3–3.60, as the thesis does). Leg bodies on the body axis (size 5) in the order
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
from numpy.typing import ArrayLike

from closed_chain_sim.core.spatial import cross, rotate
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import checked_array

from ..model import OctopodModel, as_model
from ..params import BODY_NAMES, THETA2, THETA6, THETA9, THETA12, THETA19, THETA21, OctopodParams
from .frames import ModuleAccel, ModuleState, ModuleTwist, check_module_state, compose_y, compose_z
from .ik import LegIK

__all__ = ['BODY_NAMES', 'BodyKinematics', 'body_kinematics', 'body_kinematics_from_joints']


class BodyKinematics(NamedTuple):
    """Kinematics of bodies 1, 2 and 3i–7i, all vectors and matrices in WORLD axes.

    Leg bodies (axis -3 / -2 of size 5 = BODY_NAMES b3..b7, frames 2i, 6i, 19i, 9i, 12i):
        R: (..., 8, 5, 3, 3) body → world rotations R_2i, R_6i, R_19i, R_9i, R_12i (thesis §3.2).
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
            and from module 2 (equal when the module poses are consistent;
            docs/decisions/octopod-kinematics-bodies-world-axes.md).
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
    model: OctopodModel | OctopodParams,
    module_states: ModuleState,
    ik: LegIK,
    module_twists: ModuleTwist,
    theta_dot: ArrayLike,
    module_accs: ModuleAccel,
    theta_ddot: ArrayLike,
) -> BodyKinematics:
    """Body kinematics of the IK solution ``ik``: :func:`body_kinematics_from_joints` of ``ik.theta``."""
    return body_kinematics_from_joints(model, module_states, ik.theta, module_twists, theta_dot, module_accs,
                                       theta_ddot)


def body_kinematics_from_joints(
    model: OctopodModel | OctopodParams,
    module_states: ModuleState,
    theta: ArrayLike,
    module_twists: ModuleTwist,
    theta_dot: ArrayLike,
    module_accs: ModuleAccel,
    theta_ddot: ArrayLike,
) -> BodyKinematics:
    """Body kinematics (thesis §3.2, eqs. 3.18–3.60) from module motion and joint angles, world axes.

    Ω3 = Ω_j + θ̇2 k2, Ω4 = Ω3 + θ̇6 j2, Ω5 = Ω3 + θ̇19 j2, Ω6 = Ω4 + θ̇9 j2, Ω7 = Ω6 + θ̇12 j2
    (k2 the hip axis = z of c_j, j2 the five-bar axis = y of 2i); α likewise with the
    ``Ω × (θ̇ axis)`` terms; accelerations by ``acc(α, Ω, r) = α × r + Ω × (Ω × r)`` along the chain
    hip → J6 → J9 → J12 and hip → J19 → J21 → foot.

    Args:
        model: the robot model or its description.
        module_states: module poses (..., 2, 3) / (..., 2, 3, 3).
        theta: (..., 8, 9) joint angles in IK order (e.g. ``LegIK.theta`` or a joint-state message).
        module_twists, module_accs: module velocities and accelerations, world axes.
        theta_dot, theta_ddot: (..., 8, 9) joint rates and accelerations (:mod:`.rates`).

    Raises:
        ShapeError: mismatched shapes or NaN.
    """
    model = as_model(model)
    q = checked_array(theta, (8, 9), 'theta')
    lead = q.shape[:-2]

    def arg(value: ArrayLike, tail: tuple[int, ...], name: str) -> F64:
        return checked_array(value, tail, name, lead=lead, lead_of='ik.theta')

    modules = check_module_state(module_states, lead)
    x_c, R = modules.x_c, modules.R
    v_c = arg(module_twists.v_c, (2, 3), 'module_twists.v_c')
    om = arg(module_twists.omega, (2, 3), 'module_twists.omega')
    a_c = arg(module_accs.a_c, (2, 3), 'module_accs.a_c')
    al = arg(module_accs.alpha, (2, 3), 'module_accs.alpha')
    qd = arg(theta_dot, (8, 9), 'theta_dot')
    qdd = arg(theta_ddot, (8, 9), 'theta_ddot')
    g, legs = model.geom, model.leg_module

    # Rotations (thesis §3.2): R_2i = R_cj Rz(θ2); R_6i, R_19i, R_9i, R_12i = R_2i Ry(a) for
    # a = θ6, θ19, θ6 + θ9, θ19 + θ21 (= θ6 + θ9 + θ12 by the angle closure).
    R_c = R[..., legs, :, :]
    R_2 = compose_z(R_c, q[..., THETA2])
    a6 = q[..., THETA6]
    pitch = np.stack([a6, q[..., THETA19], a6 + q[..., THETA9], q[..., THETA19] + q[..., THETA21]], axis=-1)
    Rb = np.concatenate([R_2[..., None, :, :], compose_y(R_2[..., None, :, :], pitch)], axis=-3)
    R_6, R_19, R_9, R_12 = Rb[..., 1, :, :], Rb[..., 2, :, :], Rb[..., 3, :, :], Rb[..., 4, :, :]

    # Angular velocities and accelerations (world axes).
    Om, Al = om[..., legs, :], al[..., legs, :]
    k2 = R_c[..., :, 2]
    j2 = R_2[..., :, 1]

    def rate(k: int) -> tuple[F64, F64]:
        return qd[..., k, None], qdd[..., k, None]

    d2, dd2 = rate(THETA2)
    O3 = Om + d2 * k2
    A3 = Al + dd2 * k2 + cross(Om, d2 * k2)

    def child(O: F64, A: F64, k: int) -> tuple[F64, F64]:
        """Body turning about j2 with joint k relative to a body with Ω = O, α = A."""
        d, dd = rate(k)
        return O + d * j2, A + dd * j2 + cross(O, d * j2)

    O4, A4 = child(O3, A3, THETA6)
    O5, A5 = child(O3, A3, THETA19)
    O6, A6 = child(O4, A4, THETA9)
    O7, A7 = child(O6, A6, THETA12)
    omega = np.stack([O3, O4, O5, O6, O7], axis=-2)
    alpha = np.stack([A3, A4, A5, A6, A7], axis=-2)

    # Joint points with their velocities and accelerations along the chain.
    r3 = rotate(R_c, g.r_h)  # module CG → hip
    r4 = rotate(R_2, g.r_5)  # hip → J6
    r5 = rotate(R_2, g.r_19)  # hip → J19
    r6 = rotate(R_6, model.r_69)  # J6 → J9
    r7 = rotate(R_9, model.r_912)  # J9 → J12
    r21 = rotate(R_19, model.r_1921)  # J19 → J21
    rf = rotate(R_12, model.r_21f)  # J21 → foot
    x_l, v_l, a_l = x_c[..., legs, :], v_c[..., legs, :], a_c[..., legs, :]
    p_h, v_h, a_h = x_l + r3, v_l + cross(Om, r3), a_l + _acc(Al, Om, r3)
    p6, v6, ac6 = p_h + r4, v_h + cross(O3, r4), a_h + _acc(A3, O3, r4)
    p19, v19, ac19 = p_h + r5, v_h + cross(O3, r5), a_h + _acc(A3, O3, r5)
    p9, v9, ac9 = p6 + r6, v6 + cross(O4, r6), ac6 + _acc(A4, O4, r6)
    p12, v12, ac12 = p9 + r7, v9 + cross(O6, r7), ac9 + _acc(A6, O6, r7)
    p21, v21, ac21 = p19 + r21, v19 + cross(O5, r21), ac19 + _acc(A5, O5, r21)
    pf, vf, acf = p21 + rf, v21 + cross(O7, rf), ac21 + _acc(A7, O7, rf)
    points = np.stack([p_h, p6, p19, p9, p12, p21, pf], axis=-2)
    v_points = np.stack([v_h, v6, v19, v9, v12, v21, vf], axis=-2)
    a_points = np.stack([a_h, ac6, ac19, ac9, ac12, ac21, acf], axis=-2)

    # CGs: body k's CG = its frame origin (hip, J6, J19, J9, J12) + R_k c_k.
    origins = [0, 1, 2, 3, 4]
    rc = np.einsum('...ij,...j->...i', Rb, g.c)
    r_G = points[..., origins, :] + rc
    v_G = v_points[..., origins, :] + cross(omega, rc)
    a_G = a_points[..., origins, :] + _acc(alpha, omega, rc)
    r_s = x_c + rotate(R, model.r_s)
    return BodyKinematics(
        R=Rb, omega=omega, alpha=alpha, r_G=r_G, v_G=v_G, a_G=a_G,
        points=points, v_points=v_points, a_points=a_points,
        R_m=R, omega_m=om, alpha_m=al, r_Gm=x_c, v_Gm=v_c, a_Gm=a_c, r_s=r_s,
    )


def _acc(alpha: F64, omega: F64, r: F64) -> F64:
    """acc(α, Ω, r) = α × r + Ω × (Ω × r): acceleration of a point at r on a body (thesis §3.2)."""
    return cross(alpha, r) + cross(omega, cross(omega, r))

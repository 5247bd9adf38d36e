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

from .frames import ModuleAccel, ModuleState, ModuleTwist
from .ik import LegIK
from .params import BODY_NAMES, OctopodParams

F64 = NDArray[np.float64]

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
        a_points: (..., 8, 7, 3) world accelerations of those points (the foot's = foot_acc).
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
    raise NotImplementedError

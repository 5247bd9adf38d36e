"""The measured feet: where the measured joint angles and rates put the foot tips (upper chain only).

The balance controller closes its configuration at the feet the measured joint angles give
(docs/octopod-balance.md, step 1). Only the upper chain reaches the foot (Silva Rico 2009, §2.2,
Fig. 2.5: hip → joint 19 → joint 21 → foot tip, frames 2i, 19i, 12i), so only its points are
computed here — the same formulas as
:func:`~octopod_ros.core.kinematics.body.body_kinematics_from_joints` (§3.2), without the other
bodies, their CGs and accelerations the controller does not read from the measurement::

    R_2i = R_cj Rz(θ2),  R_19i = R_2i Ry(θ19),  R_12i = R_2i Ry(θ19 + θ21)
    foot = x_cj + R_cj r_h + R_2i r_19 + R_19i r_1921 + R_12i r_21f
    Ω3 = Ω_j + θ̇2 k2,  Ω5 = Ω3 + θ̇19 j2,  Ω7 = Ω3 + (θ̇6 + θ̇9 + θ̇12) j2
    v_foot = v_cj + Ω_j × (R_cj r_h) + Ω3 × (R_2i r_19) + Ω5 × (R_19i r_1921) + Ω7 × (R_12i r_21f)

with k2 the hip axis (z of c_j) and j2 the five-bar axis (y of 2i); Ω7, the foot link's rate,
comes along the lower chain as in the body kinematics (so both give the same velocity for any
measured rates, also those that close the five-bar only approximately). The four arm vectors of a
leg are rotated in one product. Tested equal to the body kinematics to 1e-12
(test/octopod_ros/core/control/test_fast_paths.py); docs/decisions/octopod-control-balance-cost.md.

# code     meaning                                               unit   shape
# feet     world foot tips                                       m      (..., 8, 3)
# feet_v   their world velocities                                m/s    (..., 8, 3)
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.spatial import cross
from closed_chain_sim.core.types import F64

from ..kinematics.frames import ModuleState, ModuleTwist, compose_y, compose_z
from ..model import OctopodModel
from ..params import THETA2, THETA6, THETA9, THETA12, THETA19, THETA21

__all__ = ['measured_feet']

_PITCH_JOINTS = np.array([THETA19, THETA21])
_PITCH = np.array([[1.0, 1.0], [0.0, 1.0]])  # (θ19, θ21) → θ19, θ19 + θ21: the pitch of 19i and 12i in 2i
_RATE_JOINTS = np.array([THETA19, THETA6, THETA9, THETA12])
_RATE = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 1.0], [0.0, 1.0]])  # → θ̇19, θ̇6 + θ̇9 + θ̇12: 5i, 7i relative to 3i


def measured_feet(model: OctopodModel, ms: ModuleState, tw: ModuleTwist, theta: F64, theta_dot: F64
                  ) -> tuple[F64, F64]:
    """World positions and velocities (..., 8, 3) of the foot tips (module docstring).

    Args:
        model: the robot model.
        ms, tw: module poses and twists (..., 2, ·), world axes (checked by the caller).
        theta, theta_dot: (..., 8, 9) joint angles and rates in IK order.
    """
    legs, g = model.leg_module, model.geom
    R_c = ms.R[..., legs, :, :]
    R_2 = compose_z(R_c, theta[..., THETA2])
    R_19_12 = compose_y(R_2[..., None, :, :], theta[..., _PITCH_JOINTS] @ _PITCH)  # R_19i, R_12i
    # module CG → hip, hip → joint 19, joint 19 → joint 21, joint 21 → foot tip, in one product
    frames = np.concatenate([R_c[..., None, :, :], R_2[..., None, :, :], R_19_12], axis=-3)  # (..., 8, 4, 3, 3)
    arms = np.concatenate([g.r_h[:, None], g.r_19[:, None], model.r_1921[:, None], model.r_21f[:, None]], axis=-2)
    r = np.einsum('...ij,...j->...i', frames, arms)
    Om = tw.omega[..., legs, :]
    k2, j2 = R_c[..., :, 2], R_2[..., :, 1]
    O3 = Om + theta_dot[..., THETA2, None] * k2
    O57 = O3[..., None, :] + (theta_dot[..., _RATE_JOINTS] @ _RATE)[..., None] * j2[..., None, :]  # Ω5, Ω7
    rates = np.concatenate([Om[..., None, :], O3[..., None, :], O57], axis=-2)
    feet = ms.x_c[..., legs, :] + r.sum(axis=-2)
    feet_v = tw.v_c[..., legs, :] + cross(rates, r).sum(axis=-2)
    return feet, feet_v

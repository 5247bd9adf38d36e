"""Fast path: only the body kinematics the Newton–Euler assembly reads, for the controller's tick.

The readable form is :func:`~octopod_ros.core.kinematics.body.body_kinematics` (Silva Rico 2009,
§3.2, eqs. 3.18–3.60): rotations, angular rates and accelerations of bodies 3i..7i, and the CG
accelerations along the chains hip → J6 → J9 → J12 and hip → J19. The assembly
(:func:`~octopod_ros.core.dynamics.newton_euler.assemble_blocks`) reads of it ``R, omega, alpha,
a_G`` and the modules' ``R_m, omega_m, alpha_m, a_Gm``, nothing else; the controller needs them
once per tick at the measured configuration. This module computes those eight fields with the
same formulas, the ten accelerations ``acc(α, Ω, r) = α × r + Ω × (Ω × r)`` a leg needs (five
segments of the chain, five CG offsets) in one product and no positions, velocities or checks of inputs
(the controller's own, already checked) [D]. The other fields of the returned record are empty
arrays (shape (0,)): the record is for the assembly only.

Measured (bench/bench_balance_controller.py, docs/octopod-balance.md "Cost of a tick"): 0.46 →
~0.15 ms a tick. Tested equal to the readable form to 1e-12
(test/octopod_ros/core/control/test_fast_paths.py); docs/decisions/octopod-control-balance-cost.md.
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.spatial import cross
from closed_chain_sim.core.types import F64

from ..kinematics.body import BodyKinematics
from ..kinematics.frames import ModuleAccel, ModuleState, ModuleTwist, compose_y, compose_z
from ..model import OctopodModel
from ..params import THETA2, THETA6, THETA9, THETA12, THETA19, THETA21

__all__ = ['assembly_kinematics']

_EMPTY = np.empty(0)
_EMPTY.setflags(write=False)
# the body (of 3i..7i) whose frame carries the segments J6, J19, J9, J12 (the hip's is the module's),
# which is also the parent each of 4i, 5i, 6i, 7i turns relative to
_SEGMENT_FRAME = np.array([0, 0, 1, 3])
_CHILD_JOINTS = np.array([THETA6, THETA19, THETA9, THETA12])  # the joints of bodies 4i, 5i, 6i, 7i
_PITCH_JOINTS = np.array([THETA6, THETA9, THETA19, THETA21])  # (θ15..17 are not read: NaN where not solved)
_PITCH = np.array([[1, 0, 1, 0], [0, 0, 1, 0], [0, 1, 0, 1], [0, 0, 0, 1]], dtype=float)  # → pitch of 4i..7i
# path matrices of the tree: body 3i..7i = Σ of its own and its ancestors' terms (3i ← 4i ← 6i ← 7i, 3i ← 5i)
_TREE = np.array([[1, 0, 0, 0, 0], [1, 1, 0, 0, 0], [1, 0, 1, 0, 0], [1, 1, 0, 1, 0], [1, 1, 0, 1, 1]], dtype=float)
# origins hip, J6, J19, J9, J12 = the module CG's acceleration + the segments' on the way
_ORIGINS = np.array([[1, 1, 0, 0, 0, 0], [1, 1, 1, 0, 0, 0], [1, 1, 0, 1, 0, 0], [1, 1, 1, 0, 1, 0],
                     [1, 1, 1, 0, 1, 1]], dtype=float)


def assembly_kinematics(model: OctopodModel, ms: ModuleState, theta: F64, tw: ModuleTwist, theta_dot: F64,
                        acc: ModuleAccel, theta_ddot: F64) -> BodyKinematics:
    """The eight fields of the body kinematics the assembly reads, one or N samples (module docstring).

    Args:
        model: the robot model.
        ms, tw, acc: module poses, twists and accelerations, world axes (..., 2, ·).
        theta, theta_dot, theta_ddot: (..., 8, 9) joint angles, rates and accelerations in IK order
            (θ̇15..17, θ̈15..17 are not read).

    Returns:
        BodyKinematics with ``R, omega, alpha, a_G, R_m, omega_m, alpha_m, a_Gm`` set; the other
        fields are empty arrays.
    """
    g, legs = model.geom, model.leg_module
    R_c = ms.R[..., legs, :, :]
    R_2 = compose_z(R_c, theta[..., THETA2])
    pitch = theta[..., _PITCH_JOINTS] @ _PITCH  # θ6, θ19, θ6 + θ9, θ19 + θ21: 4i, 5i, 6i, 7i about j2
    Rb = np.concatenate([R_2[..., None, :, :], compose_y(R_2[..., None, :, :], pitch)], axis=-3)  # (..., 8, 5, 3, 3)
    # Ω and α of the bodies: Ω3 = Ω_j + θ̇2 k2, then each child turns about j2 with its joint
    # relative to its parent (Ω_child = Ω_parent + θ̇ j2, α_child = α_parent + θ̈ j2 + Ω_parent × θ̇ j2),
    # the sums along the tree in one product with its path matrix
    Om, Al = tw.omega[..., legs, :], acc.alpha[..., legs, :]
    k2, j2 = R_c[..., :, 2], R_2[..., :, 1]
    d2k, dd2k = theta_dot[..., THETA2, None] * k2, theta_ddot[..., THETA2, None] * k2
    dj = theta_dot[..., _CHILD_JOINTS, None] * j2[..., None, :]  # θ̇ j2 of 4i, 5i, 6i, 7i
    ddj = theta_ddot[..., _CHILD_JOINTS, None] * j2[..., None, :]
    omega = _TREE @ np.concatenate([(Om + d2k)[..., None, :], dj], axis=-2)  # (..., 8, 5, 3)
    inc = ddj + cross(omega[..., _SEGMENT_FRAME, :], dj)
    alpha = _TREE @ np.concatenate([(Al + dd2k + cross(Om, d2k))[..., None, :], inc], axis=-2)
    # the segments module CG → hip, hip → J6, hip → J19, J6 → J9, J9 → J12 and the bodies' CG offsets,
    # ten vectors a leg in one product, and their accelerations acc(α, Ω, r) at once
    frames = np.concatenate([R_c[..., None, :, :], Rb[..., _SEGMENT_FRAME, :, :], Rb], axis=-3)  # (..., 8, 10, 3, 3)
    arms = np.concatenate([g.r_h[:, None], g.r_5[:, None], g.r_19[:, None], model.r_69[:, None],
                           model.r_912[:, None], g.c], axis=-2)  # (8, 10, 3) in the frames
    r = np.einsum('...ij,...j->...i', frames, arms)
    Om10 = np.concatenate([Om[..., None, :], omega[..., _SEGMENT_FRAME, :], omega], axis=-2)
    Al10 = np.concatenate([Al[..., None, :], alpha[..., _SEGMENT_FRAME, :], alpha], axis=-2)
    a_r = cross(Al10, r) + cross(Om10, cross(Om10, r))
    # the accelerations of the frame origins hip, J6, J19, J9, J12 along the chains, then of the CGs
    origins = _ORIGINS @ np.concatenate([acc.a_c[..., legs, None, :], a_r[..., :5, :]], axis=-2)
    a_G = origins + a_r[..., 5:, :]
    e = _EMPTY
    return BodyKinematics(R=Rb, omega=omega, alpha=alpha, r_G=e, v_G=e, a_G=a_G, points=e, v_points=e, a_points=e,
                          R_m=ms.R, omega_m=tw.omega, alpha_m=acc.alpha, r_Gm=e, v_Gm=e, a_Gm=acc.a_c, r_s=e)

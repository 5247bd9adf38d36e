"""MuJoCo forward dynamics of the octopod with the five-bar loops solved exactly (feet free).

MuJoCo's own forward simulation treats the loop closures as soft constraints (solref/solimp), so
its q̈ is not exact. This module takes MuJoCo's mass matrix M(q) (``mj_fullM``), bias forces
c(q, q̇) (``qfrc_bias``: gravity, Coriolis and centrifugal terms), loop Jacobian J (``mj_jacSite``
of the two joint-21 sites) and its rate J̇ q̇ (``mj_jacDot``) and solves the rigid KKT system

    [ M  Jᵀ ] [ q̈ ]   [ Q − c ]
    [ J  0  ] [ λ  ] = [ −J̇ q̇ ],      Q = τ (the 24 drives) + Σ J_footᵀ F07 (``mj_applyFT``)

with one ``np.linalg.solve``. Each loop contributes the two rows of its closure along the leg-plane
axes x_2i, z_2i (the component along y_2i is identically zero: all five-bar axes are parallel).
With the project's torques τ and foot forces F07 of a plan sample as inputs, q̈ must equal the
planned accelerations: an independent check of the thesis' Newton–Euler system (309 × 342) and its
minimum-norm solution through a different engine (test/octopod_ros/core/plant/test_model_checks.py).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite, check_shape

from .model import PlantModel

__all__ = ['loop_forward_dynamics', 'loop_jacobian']


def loop_jacobian(pm: PlantModel, data: mujoco.MjData) -> tuple[F64, F64]:
    """Loop-closure Jacobian J (16, nv) and J̇ q̇ (16,) at ``data`` (kinematics computed).

    Rows 2i, 2i + 1: x_2i and z_2i components of the joint-21 site on b7 minus the one on b5.
    """
    m = pm.model
    J = np.empty((16, pm.nv))
    Jdq = np.empty(16)
    jp = np.empty((2, 3, pm.nv))
    jd = np.empty((2, 3, pm.nv))
    for i in range(8):
        for k, site in enumerate(pm.loop_site[i]):
            mujoco.mj_jacSite(m, data, jp[k], None, int(site))
            mujoco.mj_jacDot(m, data, jd[k], None, data.site_xpos[site], int(m.site_bodyid[site]))
        plane = data.xmat[pm.hip_body[i]].reshape(3, 3)[:, [0, 2]].T  # rows x_2i, z_2i (world)
        J[2 * i:2 * i + 2] = plane @ (jp[0] - jp[1])
        Jdq[2 * i:2 * i + 2] = plane @ ((jd[0] - jd[1]) @ data.qvel)
    return J, Jdq


def _one(pm: PlantModel, data: mujoco.MjData, qpos: F64, qvel: F64, tau: F64, F07: F64) -> F64:
    m = pm.model
    data.qpos[:] = qpos
    data.qvel[:] = qvel
    mujoco.mj_forward(m, data)
    M = np.empty((pm.nv, pm.nv))
    mujoco.mj_fullM(m, data, M)
    Q = np.zeros(pm.nv)
    Q[pm.actuated_dof] = tau
    for i in range(8):
        site = pm.foot_site[i]
        mujoco.mj_applyFT(m, data, F07[i], np.zeros(3), data.site_xpos[site], int(m.site_bodyid[site]), Q)
    J, Jdq = loop_jacobian(pm, data)
    n = J.shape[0]
    kkt = np.block([[M, J.T], [J, np.zeros((n, n))]])
    rhs = np.concatenate([Q + data.qfrc_passive - data.qfrc_bias, -Jdq])
    return np.linalg.solve(kkt, rhs)[:pm.nv]


def loop_forward_dynamics(pm: PlantModel, qpos: ArrayLike, qvel: ArrayLike, tau: ArrayLike,
                          F07: ArrayLike) -> F64:
    """Generalised accelerations q̈ under drive torques and foot forces, loops rigid, no contact.

    Args:
        pm: the plant model (its drives' PD terms are not used: Q holds τ only).
        qpos, qvel: MuJoCo state (..., nq), (..., nv) (see :func:`~.model.tree_state`).
        tau: (..., 8, 3) drive torques τ1i, τ2i, τ3i of θ2, θ6, θ19 [N m].
        F07: (..., 8, 3) ground → foot forces at the foot tips, world axes [N] (zero: foot free).

    Returns:
        q̈ (..., nv) in MuJoCo's coordinates (free joint: CG acceleration, body-axes α; ball
        joint: child-axes relative α; hinges: joint accelerations).

    Raises:
        ShapeError: wrong shapes or NaN.
        numpy.linalg.LinAlgError: the loop Jacobian is rank-deficient (a five-bar singularity).
    """
    qpos, qvel = as_array(qpos, 'qpos'), as_array(qvel, 'qvel')
    tau, F07 = as_array(tau, 'tau'), as_array(F07, 'F07')
    check_shape(qpos, (pm.nq,), 'qpos')
    check_shape(qvel, (pm.nv,), 'qvel')
    check_shape(tau, (8, 3), 'tau')
    check_shape(F07, (8, 3), 'F07')
    for arr, name in ((qpos, 'qpos'), (qvel, 'qvel'), (tau, 'tau'), (F07, 'F07')):
        check_finite(arr, name)
    lead = qpos.shape[:-1]
    data = mujoco.MjData(pm.model)
    flat = [a.reshape(-1, *a.shape[len(lead):]) for a in (qpos, qvel, tau, F07)]
    out = np.stack([_one(pm, data, q, v, t.ravel(), f) for q, v, t, f in zip(*flat, strict=True)])
    return out.reshape(*lead, pm.nv)

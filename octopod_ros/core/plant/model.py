"""The compiled MuJoCo model of the octopod and the map between its coordinates and the project's.

:func:`build_plant_model` compiles :func:`~.mjcf.octopod_mjcf` and looks every index up by name
once (style §10: robot constants in a model object). :func:`tree_state` maps the project's
quantities (module CG poses, twists and accelerations in world axes, joint angles in IK order and
their derivatives) to MuJoCo's generalised coordinates, with a leading time axis or without:

# MuJoCo           project                                               note
# free qpos        x_c1, quat(R_c1) (w, x, y, z)                         body frame = c1
# free qvel        v_c1 (world), R_c1ᵀ Ω1 (body axes)                    MuJoCo free-joint convention
# free qacc        a_c1,         R_c1ᵀ α1
# ball qpos        quat(R_c1ᵀ R_c2)                                      relative rotation
# ball qvel        R_c2ᵀ (Ω2 − Ω1)                                       child-body axes
# ball qacc        R_c2ᵀ (α2 − α1 − Ω2 × (Ω2 − Ω1))
# hinge leg<i>_θk  theta[..., i, θk], k in TREE_JOINTS                   θ2, θ6, θ19, θ9, θ12
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import ShapeError
from closed_chain_sim.core.spatial import quaternions
from closed_chain_sim.core.types import F64, I64
from closed_chain_sim.core.validate import as_array, check_finite, check_shape
from octopod_ros.core import (
    THETA2,
    THETA6,
    THETA9,
    THETA12,
    THETA19,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    OctopodParams,
    Surface,
)

from .ground import Ground, GroundPlane, GroundSphere, plant_ground
from .heightfield import GroundHeightField
from .mjcf import TREE_JOINTS, octopod_mjcf
from .settings import DriveGains, PlantSettings

__all__ = ['TREE_INDEX', 'PlantModel', 'build_plant_model', 'quat_wxyz', 'tree_state']

TREE_INDEX: tuple[int, ...] = (THETA2, THETA6, THETA19, THETA9, THETA12)
"""IK-order indices of :data:`~.mjcf.TREE_JOINTS`: ``theta[..., TREE_INDEX]`` → (…, 8, 5)."""


@dataclass(frozen=True, eq=False)
class PlantModel:
    """A compiled plant model and the indices of its joints, sites, geoms and actuators.

    Attributes:
        params, ground, settings, gains: what the model was built from.
        mjcf: the MJCF text (write it to a file to open the model in MuJoCo's viewer).
        model: the ``mujoco.MjModel``.
        free_qpos, free_dof: first qpos / dof index of module 1's free joint.
        ball_qpos, ball_dof: the same for module 2's ball joint.
        hinge_qpos, hinge_dof: (8, 5) indices of the leg hinges in :data:`TREE_JOINTS` order.
        actuated_dof: (24,) dof indices of the drives, leg-major, (θ2, θ6, θ19) inside a leg.
        actuator: (24,) actuator ids in the same order.
        foot_site, foot_geom, foot_body: (8,) foot-tip sites, contact spheres, bodies b7.
        hip_body: (8,) bodies b3 (frame 2i: x_2i, z_2i span the leg plane).
        loop_site: (8, 2) joint-21 sites on b7 and on b5.
        module_body: (2,) bodies module1, module2; module2_cg: site at module 2's CG.
        ground_geom: the ground's geom id (a plane, a sphere or a height field).
    """

    params: OctopodParams
    ground: Ground
    settings: PlantSettings
    gains: DriveGains
    mjcf: str
    model: mujoco.MjModel
    free_qpos: int
    free_dof: int
    ball_qpos: int
    ball_dof: int
    hinge_qpos: I64
    hinge_dof: I64
    actuated_dof: I64
    actuator: I64
    foot_site: I64
    foot_geom: I64
    foot_body: I64
    hip_body: I64
    loop_site: I64
    module_body: I64
    module2_cg: int
    ground_geom: int

    @property
    def nq(self) -> int:
        """Number of generalised positions (51)."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Number of degrees of freedom of the tree (49)."""
        return int(self.model.nv)


def build_plant_model(params: OctopodParams, surface: Surface | str | Ground,
                      settings: PlantSettings | None = None, gains: DriveGains | None = None) -> PlantModel:
    """Compile the plant model of ``params`` on the walking surface ``surface``.

    Args:
        params: robot description (the one the IK and the dynamics use).
        surface: a ground (:func:`~.ground.plant_ground`, :func:`~.ground.plan_ground`: a plane,
            a sphere or a height field), or a plane's walking surface or expression.
        settings: engine and contact settings (default :class:`PlantSettings`).
        gains: drive gains (default :class:`DriveGains`).

    Raises:
        ParameterError: a surface given as an expression that is not a plane with an upward normal
            (curved surfaces need the walk: :func:`~.ground.plan_ground`), or a bad setting.
    """
    s = PlantSettings() if settings is None else settings
    ground = (surface if isinstance(surface, (GroundPlane, GroundSphere, GroundHeightField))
              else plant_ground(surface, foot_radius=s.foot_radius))
    g = DriveGains() if gains is None else gains
    text = octopod_mjcf(params, ground, s, g)
    m = mujoco.MjModel.from_xml_string(text)

    def oid(kind: mujoco.mjtObj, name: str) -> int:
        return int(mujoco.mj_name2id(m, kind, name))

    J, S, G, B = mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_GEOM, mujoco.mjtObj.mjOBJ_BODY
    legs = [f'leg{i}' for i in range(1, 9)]
    hinge = [[oid(J, f'{leg}_{k}') for k in TREE_JOINTS] for leg in legs]
    hinge_dof = np.array([[m.jnt_dofadr[j] for j in row] for row in hinge], dtype=np.int64)
    return PlantModel(
        params=params, ground=ground, settings=s, gains=g, mjcf=text, model=m,
        free_qpos=int(m.jnt_qposadr[oid(J, 'module1')]), free_dof=int(m.jnt_dofadr[oid(J, 'module1')]),
        ball_qpos=int(m.jnt_qposadr[oid(J, 'module2')]), ball_dof=int(m.jnt_dofadr[oid(J, 'module2')]),
        hinge_qpos=np.array([[m.jnt_qposadr[j] for j in row] for row in hinge], dtype=np.int64),
        hinge_dof=hinge_dof, actuated_dof=hinge_dof[:, :3].ravel(),
        actuator=np.array([oid(mujoco.mjtObj.mjOBJ_ACTUATOR, f'{leg}_{k}') for leg in legs
                           for k in TREE_JOINTS[:3]], dtype=np.int64),
        foot_site=np.array([oid(S, f'{leg}_foot') for leg in legs], dtype=np.int64),
        foot_geom=np.array([oid(G, f'{leg}_foot') for leg in legs], dtype=np.int64),
        foot_body=np.array([oid(B, f'{leg}_b7') for leg in legs], dtype=np.int64),
        hip_body=np.array([oid(B, f'{leg}_b3') for leg in legs], dtype=np.int64),
        loop_site=np.array([[oid(S, f'{leg}_j21_on_b7'), oid(S, f'{leg}_j21_on_b5')] for leg in legs],
                           dtype=np.int64),
        module_body=np.array([oid(B, 'module1'), oid(B, 'module2')], dtype=np.int64),
        module2_cg=oid(S, 'module2_cg'), ground_geom=oid(G, 'ground'))


# ------------------------------------------------------------------------------ quaternions
def quat_wxyz(R: ArrayLike) -> F64:
    """Unit quaternions (w, x, y, z), MuJoCo's order, of rotation matrices (..., 3, 3) → (..., 4)."""
    return quaternions(R, scalar_first=True)


# ------------------------------------------------------------------------------ coordinates
def _mtv(R: F64, v: F64) -> F64:
    """Rᵀ v for (..., 3, 3), (..., 3)."""
    return (v[..., None, :] @ R)[..., 0, :]


def _theta(value: ArrayLike, name: str, lead: tuple[int, ...]) -> F64:
    arr = as_array(value, name)
    check_shape(arr, (8, 9), name)
    check_finite(arr, name)
    if arr.shape[:-2] != lead:
        msg = f'{name}: leading shape {arr.shape[:-2]} does not match the module states {lead}'
        raise ShapeError(msg)
    return arr


def tree_state(pm: PlantModel, modules: ModuleState, theta: ArrayLike, twist: ModuleTwist | None = None,
               theta_dot: ArrayLike | None = None, accel: ModuleAccel | None = None,
               theta_ddot: ArrayLike | None = None) -> tuple[F64, F64, F64]:
    """MuJoCo (qpos, qvel, qacc) of the project's state (table in the module docstring).

    Args:
        pm: the plant model.
        modules: module CG poses, x_c (..., 2, 3), R (..., 2, 3, 3), world axes.
        theta: (..., 8, 9) joint angles in IK order (θ21, θ15..θ17 are implied by the tree).
        twist, theta_dot: module twists and joint rates (None: at rest, qvel = 0).
        accel, theta_ddot: module accelerations and joint accelerations (None: qacc = 0); need
            ``twist`` for the ball joint's relative-rotation term.

    Returns:
        qpos (..., nq), qvel (..., nv), qacc (..., nv).

    Raises:
        ShapeError: wrong shapes or NaN.
    """
    x_c = as_array(modules.x_c, 'modules.x_c')
    R = as_array(modules.R, 'modules.R')
    check_shape(x_c, (2, 3), 'modules.x_c')
    check_shape(R, (2, 3, 3), 'modules.R')
    lead = x_c.shape[:-2]
    th = _theta(theta, 'theta', lead)
    cols = list(TREE_INDEX)
    qpos = np.zeros((*lead, pm.nq))
    qvel = np.zeros((*lead, pm.nv))
    qacc = np.zeros((*lead, pm.nv))
    R1, R2 = R[..., 0, :, :], R[..., 1, :, :]
    f, b = pm.free_qpos, pm.ball_qpos
    qpos[..., f:f + 3] = x_c[..., 0, :]
    qpos[..., f + 3:f + 7] = quat_wxyz(R1)
    qpos[..., b:b + 4] = quat_wxyz(np.swapaxes(R1, -1, -2) @ R2)
    qpos[..., pm.hinge_qpos] = th[..., cols]
    fd, bd = pm.free_dof, pm.ball_dof
    if twist is not None and theta_dot is not None:
        w1, w2 = twist.omega[..., 0, :], twist.omega[..., 1, :]
        qvel[..., fd:fd + 3] = twist.v_c[..., 0, :]
        qvel[..., fd + 3:fd + 6] = _mtv(R1, w1)
        qvel[..., bd:bd + 3] = _mtv(R2, w2 - w1)
        qvel[..., pm.hinge_dof] = _theta(theta_dot, 'theta_dot', lead)[..., cols]
        if accel is not None and theta_ddot is not None:
            a1, a2 = accel.alpha[..., 0, :], accel.alpha[..., 1, :]
            qacc[..., fd:fd + 3] = accel.a_c[..., 0, :]
            qacc[..., fd + 3:fd + 6] = _mtv(R1, a1)
            qacc[..., bd:bd + 3] = _mtv(R2, a2 - a1 - np.cross(w2, w2 - w1))
            qacc[..., pm.hinge_dof] = _theta(theta_ddot, 'theta_ddot', lead)[..., cols]
    return qpos, qvel, qacc

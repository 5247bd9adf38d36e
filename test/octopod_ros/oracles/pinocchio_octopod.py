"""Pinocchio oracle for the octopod inverse dynamics (test dependency, never imported by the library).

The robot is built as a kinematic **tree** (Pinocchio 4.1) and the closed chains are closed by
constraint wrenches, so nothing of ``octopod_ros.core.dynamics.newton_euler`` / ``min_norm`` is reused:

* module 1: free-flyer root (frame c1 at its CG); module 2: spherical joint at ``s1 = (−L_s, 0, 0)``
  in c1, its CG at ``−r_s2 = (−L_s, 0, 0)`` in the joint frame (axes of c2);
* per leg: revolute z ``θ2`` at ``r_h`` (body 3i), revolute y ``θ6`` at ``(d4, d5, d3)`` (body 4i),
  revolute y ``θ19`` at ``(d4, d5, d3 − d18)`` (body 5i), revolute y ``θ9`` at ``(d7, d8, 0)`` on
  4i (body 6i), revolute y ``θ12`` at ``(d10, −d11, 0)`` on 6i (body 7i), and a **massless** revolute
  y ``θ21`` at ``(d20, 0, 0)`` on 5i (frame 21i);
* loop closure: a 6-D weld wrench λ57 between the massless 21i body and body 7i at joint 21
  (``(d13, d22, 0)`` in 12i); the massless revolute makes ``My(λ57) = 0`` an equation of the tree;
* stance feet: a 3-D point force F07 (world axes) at the foot tip ``(d13 + d14, 0, 0)`` in 12i.

Equilibrium is Pinocchio's RNEA with external forces: for given (λ57, F07) ``pin.rnea(…, fext)``
returns in ``data.f[j]`` the wrench transmitted across every tree joint (parent on child subtree,
joint frame, at the joint point) — exactly the thesis' joint wrenches F_T13, F_T34, F_T35, F_46,
F_67 (and F_57 = λ57, F_12). Those wrenches are affine in z = (λ57, F07); the feasible set is
``E z = e``: the free-flyer wrench vanishes (6), the spherical joint carries no moment (3), and the
passive joints θ9, θ12, θ21 carry no axial moment (24). The oracle minimises the **same norm as the
thesis**, the Euclidean norm of the 342-vector of all joint wrenches, each in its own joint frame at
its own joint point (rotations between frame conventions do not change it), over that feasible set
(KKT system). It also returns the actuator torques ``τ = axis projections of data.f``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

F64 = NDArray[np.float64]
LEG_MODULE = (0, 0, 0, 0, 1, 1, 1, 1)


class OctopodTree(NamedTuple):
    """The Pinocchio model and the joint / frame ids the oracle needs (leg index 0..7)."""

    model: pin.Model
    ff: int  # free-flyer joint (module 1)
    sph: int  # spherical joint (module 2)
    hip: tuple[int, ...]  # θ2 joints
    j6: tuple[int, ...]
    j19: tuple[int, ...]
    j9: tuple[int, ...]
    j12: tuple[int, ...]
    j21: tuple[int, ...]  # massless revolute (frame 21i)
    foot_frame: tuple[int, ...]  # frame at the foot tip on body 7i
    j21_on_7: tuple[int, ...]  # frame at joint 21 on body 7i (axes 12i)


def _inertia(m: float, c: F64, I_cg: F64) -> pin.Inertia:
    return pin.Inertia(float(m), np.asarray(c, dtype=np.float64), np.asarray(I_cg, dtype=np.float64))


def build_tree(p) -> OctopodTree:
    """Build the tree model of ``p`` (OctopodParams); gravity (0, 0, −g)."""
    geo = p.geom
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -p.g, 0.0, 0.0, 0.0]))
    m_mod, I_mod = p.module_mass(), p.module_inertia()
    r_s = p.r_s
    ff = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), 'module1')
    model.appendBodyToJoint(ff, _inertia(m_mod[0], np.zeros(3), I_mod[0]), pin.SE3.Identity())
    sph = model.addJoint(ff, pin.JointModelSpherical(), pin.SE3(np.eye(3), r_s[0]), 'module2')
    model.appendBodyToJoint(sph, _inertia(m_mod[1], -r_s[1], I_mod[1]), pin.SE3.Identity())
    ids: dict[str, list[int]] = {k: [] for k in ('hip', 'j6', 'j19', 'j9', 'j12', 'j21', 'foot', 'j21_on_7')}
    for i in range(8):
        parent, offset = (ff, np.zeros(3)) if LEG_MODULE[i] == 0 else (sph, -r_s[1])
        hip = model.addJoint(parent, pin.JointModelRZ(), pin.SE3(np.eye(3), offset + geo.r_h[i]), f'l{i}_t2')
        j6 = model.addJoint(hip, pin.JointModelRY(), pin.SE3(np.eye(3), geo.r_5[i]), f'l{i}_t6')
        j19 = model.addJoint(hip, pin.JointModelRY(), pin.SE3(np.eye(3), geo.r_19[i]), f'l{i}_t19')
        j9 = model.addJoint(j6, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([geo.d7[i], geo.d8[i], 0.0])),
                            f'l{i}_t9')
        j12 = model.addJoint(j9, pin.JointModelRY(),
                             pin.SE3(np.eye(3), np.array([geo.d10[i], -geo.d11[i], 0.0])), f'l{i}_t12')
        j21 = model.addJoint(j19, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([geo.d20[i], 0.0, 0.0])),
                             f'l{i}_t21')
        for k, j in enumerate((hip, j6, j19, j9, j12)):
            model.appendBodyToJoint(j, _inertia(geo.m[i, k], geo.c[i, k], geo.I_cg[i, k]), pin.SE3.Identity())
        # j21 is massless (no body appended)
        foot = model.addFrame(pin.Frame(f'l{i}_foot', j12, 0, pin.SE3(np.eye(3), np.array(
            [geo.d13[i] + geo.d14[i], 0.0, 0.0])), pin.FrameType.OP_FRAME))
        at21 = model.addFrame(pin.Frame(f'l{i}_j21_on_7', j12, 0, pin.SE3(np.eye(3), np.array(
            [geo.d13[i], geo.d22[i], 0.0])), pin.FrameType.OP_FRAME))
        for key, val in zip(ids, (hip, j6, j19, j9, j12, j21, foot, at21), strict=True):
            ids[key].append(val)
    return OctopodTree(model=model, ff=ff, sph=sph, hip=tuple(ids['hip']), j6=tuple(ids['j6']),
                       j19=tuple(ids['j19']), j9=tuple(ids['j9']), j12=tuple(ids['j12']),
                       j21=tuple(ids['j21']), foot_frame=tuple(ids['foot']),
                       j21_on_7=tuple(ids['j21_on_7']))


def tree_state(tree: OctopodTree, x_c: F64, R_c: F64, v_c: F64, omega: F64, a_c: F64, alpha: F64,
               q_leg: F64, qd_leg: F64, qdd_leg: F64) -> tuple[F64, F64, F64]:
    """Pinocchio (q, v, a) of one sample.

    Args:
        x_c, v_c, a_c: (2, 3) module CG position, velocity, acceleration (world).
        R_c: (2, 3, 3) module rotations; omega, alpha: (2, 3) world angular velocity / acceleration.
        q_leg, qd_leg, qdd_leg: (8, 6) leg angles (θ2, θ6, θ19, θ9, θ12, θ21) and derivatives.
    """
    model = tree.model
    q = np.zeros(model.nq)
    v = np.zeros(model.nv)
    a = np.zeros(model.nv)
    R1, R2 = R_c
    # free flyer: local linear velocity Rᵀ ṗ and angular Rᵀ Ω; a = d/dt of both (local).
    w1 = R1.T @ omega[0]
    v1 = R1.T @ v_c[0]
    iq, iv = model.joints[tree.ff].idx_q, model.joints[tree.ff].idx_v
    q[iq:iq + 3] = x_c[0]
    q[iq + 3:iq + 7] = pin.Quaternion(R1).coeffs()
    v[iv:iv + 6] = np.r_[v1, w1]
    a[iv:iv + 6] = np.r_[R1.T @ a_c[0] - np.cross(w1, v1), R1.T @ alpha[0]]
    # spherical joint: relative rotation R1ᵀ R2, local relative angular velocity and its derivative.
    iq, iv = model.joints[tree.sph].idx_q, model.joints[tree.sph].idx_v
    q[iq:iq + 4] = pin.Quaternion(R1.T @ R2).coeffs()
    dw = omega[1] - omega[0]
    v[iv:iv + 3] = R2.T @ dw
    a[iv:iv + 3] = R2.T @ (alpha[1] - alpha[0] - np.cross(omega[1], dw))
    for i in range(8):
        for k, j in enumerate((tree.hip[i], tree.j6[i], tree.j19[i], tree.j9[i], tree.j12[i], tree.j21[i])):
            jq, jv = model.joints[j].idx_q, model.joints[j].idx_v
            q[jq], v[jv], a[jv] = q_leg[i, k], qd_leg[i, k], qdd_leg[i, k]
    return q, v, a


class OracleSolution(NamedTuple):
    """Minimum-norm equilibrium of the tree model (one sample), in the project's conventions."""

    x: F64  # (342,) joint wrenches in the thesis order (docs/decisions/octopod-dynamics-system-layout.md)
    tau: F64  # (8, 3) τ1, τ2, τ3
    F07: F64  # (8, 3) foot forces, world axes
    tau_passive: F64  # (33,) equilibrium residual: free-flyer, spherical moments, passive axes
    drift: F64  # (8, 6 + 3) constraint acceleration (loop weld, foot point) of the kinematic input
    momentum_rate: F64  # (6,) d/dt of the total linear momentum and angular momentum about the world origin
    feet: F64  # (8, 3) world foot-tip positions by Pinocchio's forward kinematics


def _wrenches(tree: OctopodTree, data: pin.Data, R_rel12: F64) -> F64:
    """Project-order 342-vector from data.f (after rnea with fext), λ57 and F07 placed by caller."""
    x = np.zeros(342)
    for i in range(8):
        base = 42 * i
        for slot, j in ((0, tree.hip[i]), (1, tree.j6[i]), (2, tree.j19[i]), (3, tree.j9[i]), (5, tree.j12[i])):
            x[base + 6 * slot:base + 6 * slot + 6] = data.f[j].vector
        x[base + 24:base + 30] = data.f[tree.j21[i]].vector  # massless: = λ57 on body 7
    f = data.f[tree.sph].vector
    x[336:339] = R_rel12 @ f[:3]  # axes of c2 → axes of c1
    x[339:342] = R_rel12 @ f[3:]
    return x


def solve_oracle(tree: OctopodTree, q: F64, v: F64, a: F64, stance: NDArray[np.bool_],
                 foot_acc: F64 | None = None) -> OracleSolution:
    """Minimum-norm joint wrenches of one sample by RNEA + constraint wrenches (see module doc).

    Args:
        tree: from :func:`build_tree`.
        q, v, a: from :func:`tree_state`.
        stance: (8,) bool, True = foot on the ground (carries a 3-D force).
        foot_acc: (8, 3) planned world foot accelerations (for the drift report); zeros if None.
    """
    model = tree.model
    data = model.createData()
    pin.forwardKinematics(model, data, q, v, a)
    pin.updateFramePlacements(model, data)
    R_rel12 = data.oMi[tree.ff].rotation.T @ data.oMi[tree.sph].rotation
    stance = np.asarray(stance, dtype=bool)
    feet = [i for i in range(8) if stance[i]]
    n_z = 48 + 3 * len(feet)

    def run(z: F64) -> F64:
        fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            fext.append(pin.Force.Zero())
        for i in range(8):
            lam = pin.Force(z[6 * i:6 * i + 6])  # wrench on body 7i at joint 21, axes 21i ∥ 12i
            M7 = model.frames[tree.j21_on_7[i]].placement  # in joint j12 frame
            fext[tree.j12[i]] = fext[tree.j12[i]] + M7.act(lam)
            fext[tree.j21[i]] = fext[tree.j21[i]] - lam  # reaction on the massless 21i body
        for k, i in enumerate(feet):
            Mf = data.oMf[tree.foot_frame[i]]
            f_w = z[48 + 3 * k:48 + 3 * k + 3]
            f_local = pin.Force(Mf.rotation.T @ f_w, np.zeros(3))  # at the foot, frame axes
            fext[tree.j12[i]] = fext[tree.j12[i]] + model.frames[tree.foot_frame[i]].placement.act(f_local)
        pin.rnea(model, data, q, v, a, fext)
        x = _wrenches(tree, data, R_rel12)
        for k, i in enumerate(feet):
            x[42 * i + 36:42 * i + 39] = z[48 + 3 * k:48 + 3 * k + 3]
        eq = [data.f[tree.ff].vector, data.f[tree.sph].vector[3:]]
        eq += [np.array([data.f[tree.j9[i]].vector[4], data.f[tree.j12[i]].vector[4],
                         data.f[tree.j21[i]].vector[4]]) for i in range(8)]
        return np.concatenate([x, np.concatenate(eq)])

    out0 = run(np.zeros(n_z))
    T = np.empty((out0.size, n_z))
    for k in range(n_z):
        e = np.zeros(n_z)
        e[k] = 1.0
        T[:, k] = run(e) - out0
    F, f0 = T[:342], out0[:342]
    Emat, e0 = T[342:], out0[342:]
    # KKT of min ‖f0 + F z‖² s.t. Emat z + e0 = 0 (E has full row rank 33 when the robot is not singular)
    kkt = np.block([[F.T @ F, Emat.T], [Emat, np.zeros((Emat.shape[0], Emat.shape[0]))]])
    sol = np.linalg.lstsq(kkt, np.r_[-F.T @ f0, -e0], rcond=None)[0]
    z = sol[:n_z]
    # one refinement step on the KKT system
    r = np.r_[-F.T @ f0, -e0] - kkt @ sol
    z = z + np.linalg.lstsq(kkt, r, rcond=None)[0][:n_z]
    full = run(z)
    x = full[:342]
    w = x[:336].reshape(8, 7, 6)
    tau = np.stack([w[:, 0, 5], w[:, 1, 4], w[:, 2, 4]], axis=-1)
    # kinematic-input drift: relative acceleration at the welds and foot accelerations
    drift = np.zeros((8, 9))
    foot_acc = np.zeros((8, 3)) if foot_acc is None else foot_acc
    for i in range(8):
        a7 = pin.getFrameAcceleration(model, data, tree.j21_on_7[i], pin.LOCAL)
        # massless 21i joint frame sits at the same point with the same axes (by closure)
        a21 = data.a[tree.j21[i]]
        M = data.oMi[tree.j21[i]].actInv(data.oMf[tree.j21_on_7[i]])
        drift[i, :6] = (a7 - M.actInv(a21)).vector
        drift[i, 6:] = (pin.getFrameClassicalAcceleration(model, data, tree.foot_frame[i],
                                                           pin.LOCAL_WORLD_ALIGNED).linear - foot_acc[i])
    pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
    c = data.com[0]
    dh = data.dhg.vector.copy()  # about the CoM, world axes
    # d/dt (H_O) = d/dt(H_G + c × m v_c) = dH_G + v_c × m v_c + c × dp = dH_G + c × dp
    dH_O = dh[3:] + np.cross(c, dh[:3])
    feet = np.array([data.oMf[tree.foot_frame[i]].translation for i in range(8)])
    return OracleSolution(x=x, tau=tau, F07=w[:, 6, :3].copy(), tau_passive=full[342:],
                          drift=drift, momentum_rate=np.r_[dh[:3], dH_O], feet=feet)

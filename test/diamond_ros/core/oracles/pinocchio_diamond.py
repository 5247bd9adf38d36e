"""Pinocchio oracle: open tree, RNEA, closure-Jacobian projection (environment.md "Oracles").

The diamond (9 bodies, 11 revolute joints, 3 independent loops) is built as a tree of 8 revolute
z joints (planar motion in the world x–y plane, gravity −y):

    universe ─ θ2 ─ bar 2 ─ (θ3−θ2) ─ bar 3 ─ (−θ3) ─ body 6 (end effector; payload as a point mass)
    universe ─ θ4 ─ bar 4 ─ (θ5−θ4) ─ bar 5                     loop A: tip of bar 5 ≡ P5 on body 6
    aux='loops':  universe ─ θ2 ─ bar 9 ─ (−θ2) ─ bar 8 ─ θ3 ─ bar 7
                  loop B: E_L on bar 8 ≡ tip of bar 2;  loop C: tip of bar 7 ≡ P3 + R'_8 on body 6
    aux='mimic':  universe ─ θ9 ─ bar 9;  bar 2 ─ θ8 ─ bar 8 (at E_L) ─ θ7 ─ bar 7 (at E_L + R'_8)
                  angular constraints ω9 = ω2, ω8 = 0, ω7 = ω3, ω6 = 0 (García Gálvez (2008) §2.1, (T4.50)–(T4.52))

'loops' closes the parallelograms with point constraints, which is the physical structure but
ill-conditioned where a parallelogram goes flat (T1, environment.md "conditioning trap");
'mimic' states the same velocity constraints as joint-rate equalities taken from Pinocchio's
own angular frame Jacobians, which are well-conditioned everywhere.  Both projections use
``τ_tree = rnea(q, v, a) − J_toolᵀ F_e``, solve ``J_passiveᵀ λ = τ_tree,passive`` and return
``τ = τ_tree,actuated − J_actuatedᵀ λ``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from . import F64, aux_vectors, body_inertias, chain_state

_AXIS_Z = 5  # row of ω_z in a 6×nv frame Jacobian (linear first)


def _inertia(m: float, c: tuple[float, float], izz: float) -> pin.Inertia:
    return pin.Inertia(m, np.array([c[0], c[1], 0.0]), np.diag([izz, izz, izz]))


def _se3(xy: Any) -> pin.SE3:
    return pin.SE3(np.eye(3), np.array([float(xy[0]), float(xy[1]), 0.0]))


class PinocchioDiamond:
    """The diamond as a Pinocchio tree; :meth:`inverse_dynamics` is the projection recipe."""

    def __init__(self, p: Any, aux: str = 'mimic') -> None:
        if aux not in ('mimic', 'loops'):
            msg = f"aux: expected 'mimic' or 'loops', got {aux!r}"
            raise ValueError(msg)
        self.p, self.aux = p, aux
        I = body_inertias(p)
        R0, R8p, RG8p = aux_vectors()
        model = pin.Model()
        model.gravity.linear = np.array([0.0, -p.g, 0.0])
        add = lambda parent, name, xy: model.addJoint(parent, pin.JointModelRZ(), _se3(xy), name)  # noqa: E731
        j2 = add(0, 'j2', (-p.x1, 0.0))
        model.appendBodyToJoint(j2, _inertia(p.m2, (p.x2g, 0.0), I[2]), pin.SE3.Identity())
        j3 = add(j2, 'j3', (p.x2, 0.0))
        model.appendBodyToJoint(j3, _inertia(p.m3, (p.x3g, 0.0), I[3]), pin.SE3.Identity())
        j6 = add(j3, 'j6', (p.x3, 0.0))  # body-6 frame at P3, world-aligned on the manifold
        model.appendBodyToJoint(j6, _inertia(p.m6, (p.x6, -p.y6), 0.0), pin.SE3.Identity())
        if p.payload_mass:
            model.appendBodyToJoint(j6, _inertia(p.payload_mass, (p.x6, -p.y6 - p.yp), 0.0), pin.SE3.Identity())
        j4 = add(0, 'j4', (p.x1, 0.0))
        model.appendBodyToJoint(j4, _inertia(p.m4, (p.x4g, 0.0), I[4]), pin.SE3.Identity())
        j5 = add(j4, 'j5', (p.x4, 0.0))
        model.appendBodyToJoint(j5, _inertia(p.m5, (p.x5g, 0.0), I[5]), pin.SE3.Identity())
        j9 = add(0, 'j9', (-p.x1 + R0[0], R0[1]))
        model.appendBodyToJoint(j9, _inertia(p.m9, (p.x2g, 0.0), I[9]), pin.SE3.Identity())
        if aux == 'loops':
            j8 = add(j9, 'j8', (p.x2, 0.0))  # bar-8 frame at E_L + R_0
            model.appendBodyToJoint(j8, _inertia(p.m8, tuple(RG8p - R0), 0.0), pin.SE3.Identity())
            j7 = add(j8, 'j7', tuple(R8p - R0))
        else:
            j8 = add(j2, 'j8', (p.x2, 0.0))  # bar-8 frame at E_L
            model.appendBodyToJoint(j8, _inertia(p.m8, tuple(RG8p), 0.0), pin.SE3.Identity())
            j7 = add(j8, 'j7', tuple(R8p))
        model.appendBodyToJoint(j7, _inertia(p.m7, (p.x3g, 0.0), I[7]), pin.SE3.Identity())
        frame = lambda name, joint, xy: model.addFrame(  # noqa: E731
            pin.Frame(name, joint, _se3(xy), pin.FrameType.OP_FRAME))
        self.f = {
            'tool': frame('tool', j6, (p.x6, -p.y6 - p.yp)),
            'p5_on_6': frame('p5_on_6', j6, (2.0 * p.x6, 0.0)),
            'tip5': frame('tip5', j5, (p.x5, 0.0)),
        }
        for name, j in (('b2', j2), ('b3', j3), ('b6', j6), ('b7', j7), ('b8', j8), ('b9', j9)):
            self.f[name] = frame(name, j, (0.0, 0.0))
        if aux == 'loops':
            self.f['el_on_8'] = frame('el_on_8', j8, tuple(-R0))
            self.f['tip2'] = frame('tip2', j2, (p.x2, 0.0))
            self.f['tip7'] = frame('tip7', j7, (p.x3, 0.0))
            self.f['c_on_6'] = frame('c_on_6', j6, tuple(R8p))
        self.model, self.data = model, model.createData()
        self.idx = {name: model.joints[model.getJointId(name)].idx_v for name in
                    ('j2', 'j3', 'j6', 'j4', 'j5', 'j9', 'j8', 'j7')}
        self.act = [self.idx['j2'], self.idx['j4']]
        self.pas = [i for i in range(model.nv) if i not in self.act]

    def tree_state(self, th: F64) -> F64:
        """Tree joint coordinates from θ2..θ5; the map is linear, so it also maps rates/accelerations."""
        t2, t3, t4, t5 = th
        out = np.zeros(self.model.nv)
        # bar 8 is world-aligned (relative −θ2 on bar 9 or bar 2), so bar 7's relative angle is θ3
        rel = {'j2': t2, 'j3': t3 - t2, 'j6': -t3, 'j4': t4, 'j5': t5 - t4, 'j9': t2, 'j8': -t2, 'j7': t3}
        for name, val in rel.items():
            out[self.idx[name]] = val
        return out

    def _jac(self, name: str) -> F64:
        return pin.getFrameJacobian(self.model, self.data, self.f[name], pin.LOCAL_WORLD_ALIGNED)

    def closure_jacobian(self) -> F64:
        """(6, nv) velocity-constraint Jacobian at the current data (kinematics already computed)."""
        rows = [(self._jac('p5_on_6') - self._jac('tip5'))[:2]]
        if self.aux == 'loops':
            rows += [(self._jac('el_on_8') - self._jac('tip2'))[:2], (self._jac('tip7') - self._jac('c_on_6'))[:2]]
        else:
            w = lambda name: self._jac(name)[_AXIS_Z]  # noqa: E731
            rows += [np.stack([w('b9') - w('b2'), w('b8'), w('b7') - w('b3'), w('b6')])]
        return np.concatenate(rows, axis=0)

    def inverse_dynamics(self, q: F64, qd: F64, qdd: F64, F_e: Any = None) -> F64:
        """τ (N, 2) along tool-point samples (N, 2) by the projection recipe (one loop per sample)."""
        p = self.p
        F = np.asarray(p.F_e if F_e is None else F_e, dtype=float)
        cs = chain_state(p, q, qd, qdd)
        n = cs.th.shape[0]
        F = np.broadcast_to(F, (n, 2))
        out = np.empty((n, 2))
        for k in range(n):
            qt = self.tree_state(cs.th[k])
            vt = self.tree_state(cs.om[k])
            at = self.tree_state(cs.al[k])
            tau_tree = pin.rnea(self.model, self.data, qt, vt, at).copy()
            pin.computeJointJacobians(self.model, self.data, qt)
            pin.updateFramePlacements(self.model, self.data)
            tau_tree -= self._jac('tool')[:2].T @ F[k]
            J = self.closure_jacobian()
            lam = np.linalg.solve(J[:, self.pas].T, tau_tree[self.pas])
            out[k] = tau_tree[self.act] - J[:, self.act].T @ lam
        return out

    def closure_residual(self, q: F64) -> float:
        """Max position mismatch of the closed loops for tool point(s) q [m] (model self-check)."""
        cs = chain_state(self.p, q, np.zeros_like(np.atleast_2d(q)), np.zeros_like(np.atleast_2d(q)))
        worst = 0.0
        pairs = [('p5_on_6', 'tip5')] + ([('el_on_8', 'tip2'), ('tip7', 'c_on_6')] if self.aux == 'loops' else [])
        for th in cs.th:
            pin.framesForwardKinematics(self.model, self.data, self.tree_state(th))
            for a, b in pairs:
                d = self.data.oMf[self.f[a]].translation - self.data.oMf[self.f[b]].translation
                worst = max(worst, float(np.max(np.abs(d))))
        return worst

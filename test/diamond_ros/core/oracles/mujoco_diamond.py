"""MuJoCo oracle: MJCF with site-to-site ``<connect>`` loops, ``mj_inverse`` without constraints,
projection with ``mj_jacSite`` (environment.md "Oracles").

Tree (hinges about world z, gravity −y; all three loops of the real mechanism are closed):

    world ─ bar 2 ─ bar 3 ─ body 6 (end effector, payload as a welded child body)
    world ─ bar 4 ─ bar 5                       connect: tip of bar 5 ≡ P5 on body 6
    world ─ bar 9 ─ bar 8 ─ bar 7               connect: E_L on bar 8 ≡ tip of bar 2
                                                connect: tip of bar 7 ≡ P3 + R'_8 on body 6

The equality constraints are only *declared* (they document the loops and are what a forward
simulation would use); the inverse-dynamics recipe disables them
(``mjDSBL_CONSTRAINT``), takes the open-tree ``qfrc_inverse`` and projects it with the site
Jacobians.  The parallelogram loops make J_passive singular where a parallelogram is flat (T1):
callers keep a margin (see ``oracles.flat_distance``).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from . import F64, aux_vectors, body_inertias, chain_state


def _v(*xs: float) -> str:
    return ' '.join(repr(float(x)) for x in xs)


def diamond_mjcf(p: Any) -> str:
    """The MJCF text of the diamond (Appendix-B values from ``p``)."""
    I = body_inertias(p)
    R0, R8p, RG8p = aux_vectors()
    tiny = 1e-9  # bodies 6 and 8 never rotate: their inertia has no effect, MuJoCo wants > 0

    def inertial(m: float, cx: float, cy: float, izz: float) -> str:
        izz = max(izz, tiny)  # isotropic: satisfies MuJoCo's triangle check; only I_zz acts (planar)
        return f'<inertial pos="{_v(cx, cy, 0)}" mass="{m!r}" diaginertia="{_v(izz, izz, izz)}"/>'

    payload = ''
    if p.payload_mass:
        payload = (f'<body name="payload" pos="{_v(p.x6, -p.y6 - p.yp, 0)}">'
                   f'{inertial(p.payload_mass, 0, 0, 0)}</body>')
    return f"""
<mujoco model="diamond">
  <compiler angle="radian"/>
  <option gravity="0 {-p.g!r} 0" timestep="0.0005"/>
  <worldbody>
    <body name="bar2" pos="{_v(-p.x1, 0, 0)}">
      <joint name="j2" type="hinge" axis="0 0 1"/>{inertial(p.m2, p.x2g, 0, I[2])}
      <site name="tip2" pos="{_v(p.x2, 0, 0)}"/>
      <body name="bar3" pos="{_v(p.x2, 0, 0)}">
        <joint name="j3" type="hinge" axis="0 0 1"/>{inertial(p.m3, p.x3g, 0, I[3])}
        <body name="ee" pos="{_v(p.x3, 0, 0)}">
          <joint name="j6" type="hinge" axis="0 0 1"/>{inertial(p.m6, p.x6, -p.y6, 0)}
          <site name="p5_on_6" pos="{_v(2 * p.x6, 0, 0)}"/>
          <site name="c_on_6" pos="{_v(R8p[0], R8p[1], 0)}"/>
          <site name="tool" pos="{_v(p.x6, -p.y6 - p.yp, 0)}"/>{payload}
        </body>
      </body>
    </body>
    <body name="bar4" pos="{_v(p.x1, 0, 0)}">
      <joint name="j4" type="hinge" axis="0 0 1"/>{inertial(p.m4, p.x4g, 0, I[4])}
      <body name="bar5" pos="{_v(p.x4, 0, 0)}">
        <joint name="j5" type="hinge" axis="0 0 1"/>{inertial(p.m5, p.x5g, 0, I[5])}
        <site name="tip5" pos="{_v(p.x5, 0, 0)}"/>
      </body>
    </body>
    <body name="bar9" pos="{_v(-p.x1 + R0[0], R0[1], 0)}">
      <joint name="j9" type="hinge" axis="0 0 1"/>{inertial(p.m9, p.x2g, 0, I[9])}
      <body name="bar8" pos="{_v(p.x2, 0, 0)}">
        <joint name="j8" type="hinge" axis="0 0 1"/>{inertial(p.m8, RG8p[0] - R0[0], RG8p[1] - R0[1], 0)}
        <site name="el_on_8" pos="{_v(-R0[0], -R0[1], 0)}"/>
        <body name="bar7" pos="{_v(R8p[0] - R0[0], R8p[1] - R0[1], 0)}">
          <joint name="j7" type="hinge" axis="0 0 1"/>{inertial(p.m7, p.x3g, 0, I[7])}
          <site name="tip7" pos="{_v(p.x3, 0, 0)}"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect site1="tip5" site2="p5_on_6"/>
    <connect site1="el_on_8" site2="tip2"/>
    <connect site1="tip7" site2="c_on_6"/>
  </equality>
</mujoco>
"""


_LOOPS = (('p5_on_6', 'tip5'), ('el_on_8', 'tip2'), ('tip7', 'c_on_6'))


class MujocoDiamond:
    """The diamond in MuJoCo; :meth:`inverse_dynamics` is the projection recipe."""

    def __init__(self, p: Any) -> None:
        self.p = p
        self.model = mujoco.MjModel.from_xml_string(diamond_mjcf(p))
        self.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
        self.data = mujoco.MjData(self.model)
        m = self.model
        jid = lambda n: m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)]  # noqa: E731
        self.dof = {n: int(jid(n)) for n in ('j2', 'j3', 'j6', 'j4', 'j5', 'j9', 'j8', 'j7')}
        self.site = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, n)
                     for n in ('p5_on_6', 'tip5', 'el_on_8', 'tip2', 'tip7', 'c_on_6', 'tool')}
        self.act = [self.dof['j2'], self.dof['j4']]
        self.pas = [i for i in range(m.nv) if i not in self.act]
        self._jp = np.zeros((3, m.nv))

    def tree_state(self, th: F64) -> F64:
        """Hinge coordinates from θ2..θ5 (linear: also maps rates and accelerations)."""
        t2, t3, t4, t5 = th
        out = np.zeros(self.model.nv)
        for name, val in {'j2': t2, 'j3': t3 - t2, 'j6': -t3, 'j4': t4, 'j5': t5 - t4,
                          'j9': t2, 'j8': -t2, 'j7': t3}.items():
            out[self.dof[name]] = val
        return out

    def _jac(self, site: str) -> F64:
        mujoco.mj_jacSite(self.model, self.data, self._jp, None, self.site[site])
        return self._jp[:2].copy()

    def closure_jacobian(self) -> F64:
        """(6, nv) Jacobian of the three site-pair loops (x, y rows) at the current data."""
        return np.concatenate([self._jac(a) - self._jac(b) for a, b in _LOOPS], axis=0)

    def inverse_dynamics(self, q: F64, qd: F64, qdd: F64, F_e: Any = None) -> F64:
        """τ (N, 2) along tool-point samples (N, 2); one mj_inverse + projection per sample."""
        p, m, d = self.p, self.model, self.data
        F = np.asarray(p.F_e if F_e is None else F_e, dtype=float)
        cs = chain_state(p, q, qd, qdd)
        n = cs.th.shape[0]
        F = np.broadcast_to(F, (n, 2))
        out = np.empty((n, 2))
        for k in range(n):
            d.qpos[:] = self.tree_state(cs.th[k])
            d.qvel[:] = self.tree_state(cs.om[k])
            d.qacc[:] = self.tree_state(cs.al[k])
            mujoco.mj_inverse(m, d)
            tau_tree = d.qfrc_inverse.copy() - self._jac('tool').T @ F[k]
            J = self.closure_jacobian()
            lam = np.linalg.solve(J[:, self.pas].T, tau_tree[self.pas])
            out[k] = tau_tree[self.act] - J[:, self.act].T @ lam
        return out

    def closure_residual(self, q: F64) -> float:
        """Max site-pair mismatch of the loops for tool point(s) q [m] (model self-check)."""
        z = np.zeros_like(np.atleast_2d(np.asarray(q, dtype=float)))
        cs = chain_state(self.p, q, z, z)
        worst = 0.0
        for th in cs.th:
            self.data.qpos[:] = self.tree_state(th)
            mujoco.mj_kinematics(self.model, self.data)
            for a, b in _LOOPS:
                diff = self.data.site_xpos[self.site[a]] - self.data.site_xpos[self.site[b]]
                worst = max(worst, float(np.max(np.abs(diff))))
        return worst

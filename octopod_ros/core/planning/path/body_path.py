"""The compiled body path: CG path, arc-length table, both modules at any time (Silva Rico 2009, ch. IV).

Module 1 (the master) moves its CG along the **CG path** ``c(γ) = r(γ) + h n(r(γ))``: the tracking
curve r lies on the surface F = 0 and the CG is lifted by the body height h along the unit normal
(docs/decisions/octopod-planning-cg-path.md). The arc length of c follows the quintic of Appendix B
(eqs. B.6–B.8, the printed coefficients read as a3 = 10 S/t_f³ …), γ(t) is the exact inverse of the
tabulated arc length instead of the thesis' numerical solution of eqs. 4.4–4.4a ([A],
docs/decisions/octopod-planning-arc-length-inversion.md), and every velocity and acceleration
is the analytic chain rule through γ(t), no numerical differentiation:

    ṡ = γ̇ ‖c'(γ)‖  (4.4)   ⇒   γ̇ = ṡ/‖c'‖,   γ̈ = (s̈ − γ̇² c'·c''/‖c'‖)/‖c'‖ [D]

Orientation of module 1 (eqs. 4.6–4.9 with the proper-rotation correction of
docs/decisions/octopod-planning-module1-frame.md):
``ez = n``, ``ey = unit(n × c')``, ``ex = ey × n``, ``R_c1^0 = [ex, ey, ez]`` (= [t, n×t, n] when
c' ⊥ n; the cross products project c' onto the tangent plane [A]).

Module 2 (§4.2.2, eqs. 4.13–4.15): the spherical joint ``p_s = x_c1 + R_c1^0 (−L_s, 0, 0)``; CG2 is the nearest
intersection behind CG1 of the sphere ‖c(γ2) − p_s‖ = L_s with the CG path (Fig. 4.1: the sphere is
centred on the joint, radius joint–CG1); ``ex2 = unit(p_s − x_c2)``, ``ey2 = unit(n2 × ex2)``,
``ez2 = ex2 × ey2``. γ̇2, γ̈2 by implicit differentiation of ½‖c(γ2) − p_s(t)‖² = ½L_s² [D]:

    d = c(γ2) − p_s,  γ̇2 = d·ṗ_s / d·c2',  γ̈2 = (d·p̈_s − ḋ·ḋ − d·c2'' γ̇2²) / d·c2'

Angular velocity and acceleration from ``Ω× = Ṙ Rᵀ`` and ``α = vee(skew(R̈ Rᵀ))`` [A]; Euler
angles (x–y′–z″, eq. 2.8) and their rates/accelerations through frames.module_euler and the
E(ψ, θ) map of eqs. 3.3–3.9.

# code      thesis        meaning                                                 unit    shape
# gamma     γ             curve parameter of module j's CG                        —       (N, 2)
# s         s(t)          arc length of module 1's CG path from γ0 (4.3)          m       (N,)
# x         r_j(t)        CG of module j (4.5, "4.12")                            m       (N, 2, 3)
# v, a      ṙ_j, r̈_j      CG velocity, acceleration (4.16–4.19)                    m/s(²)  (N, 2, 3)
# R         R_cj^0        module → world rotation [ex, ey, ez] (4.9, corrected)   —       (N, 2, 3, 3)
# omega     Ω_j           angular velocity, world axes                            rad/s   (N, 2, 3)
# alpha     α_j           angular acceleration, world axes                        rad/s²  (N, 2, 3)
# euler     ψ_j, θ_j, φ_j module Euler angles (4.10–4.12, atan2 form)             rad     (N, 2, 3)
# p_s       —             spherical joint point, world                            m       (N, 3)
# h         —             body height of the CG above the surface along n [A]     m       ()
# L_s       —             CG ↔ spherical joint distance (placeholder [A])          m       ()
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from closed_chain_sim.core.errors import ParameterError, SingularityError
from closed_chain_sim.core.quintic import quintic_profile
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite

from ...kinematics.frames import euler_to_alpha, module_euler, omega_to_euler_rates
from .description import BodyPathParams
from .motion import BodyMotion, ModuleMotion, check_gimbal, check_motion_finite, module_motion
from .moving_frame import cross3, dot, frame3, unit3, unit4

GL_NODES, GL_WEIGHTS = np.polynomial.legendre.leggauss(8)  # 8-point Gauss–Legendre on [−1, 1]


@dataclass(frozen=True, slots=True)
class BodyPath:
    """Compiled CG path, arc-length table and validation of one :class:`BodyPathParams`.

    Build with :func:`build_body_path`; evaluate with :meth:`motion` (time) or :meth:`motion_at_arc`.
    """

    params: BodyPathParams
    S: float  # total arc length of module 1's CG path, γ0 → γf [m]
    gamma_lo: float  # lowest γ of the table (module 2 room behind γ0)
    _r: Any = field(repr=False)
    _G: Any = field(repr=False)
    _edges: F64 = field(repr=False)
    _cum: F64 = field(repr=False)
    _s0: float = field(repr=False)
    work: int = field(default=0, repr=False)  # symbolic work of the build [tree nodes], bounded

    # --- CG path derivatives --------------------------------------------------------------
    def _eval(self, funcs: list[list[Any]], gamma: F64, order: int) -> list[F64]:
        return [np.stack([f(gamma) for f in funcs[k]], axis=-1) for k in range(order + 1)]

    def curve_derivs(self, gamma: F64, order: int = 3) -> list[F64]:
        """r(γ) and its γ-derivatives up to ``order``, each (..., 3)."""
        return self._eval(self._r, np.asarray(gamma, dtype=np.float64), order)

    def gradient_derivs(self, gamma: F64, order: int = 3) -> list[F64]:
        """∇F(r(γ)) and its γ-derivatives up to ``order``, each (..., 3)."""
        return self._eval(self._G, np.asarray(gamma, dtype=np.float64), order)

    def curve_point(self, gamma: F64) -> F64:
        """r(γ) (..., 3) on the surface [m]."""
        return self._eval(self._r, np.asarray(gamma, dtype=np.float64), 0)[0]

    def normal_derivs(self, gamma: F64, order: int = 3) -> list[F64]:
        """n(r(γ)) and its γ-derivatives up to ``order`` (0, 1 or 3), each (..., 3)."""
        gamma = np.asarray(gamma, dtype=np.float64)
        if order == 0:
            G0 = self._eval(self._G, gamma, 0)[0]
            return [G0 / np.linalg.norm(G0, axis=-1)[..., None]]
        if order == 1:
            G1 = self._eval(self._G, gamma, 1)
            return list(unit3(G1[0], G1[1], np.zeros_like(G1[1])))[:2]
        G3 = self._eval(self._G, gamma, 3)
        return list(unit4(G3[0], G3[1], G3[2], G3[3]))[: order + 1]

    def cg_point_tangent(self, gamma: F64) -> tuple[F64, F64]:
        """(c, c') at γ, each (..., 3)."""
        gamma = np.asarray(gamma, dtype=np.float64)
        r = self._eval(self._r, gamma, 1)
        if self.params.h == 0.0:
            return r[0], r[1]
        n = self.normal_derivs(gamma, 1)
        return r[0] + self.params.h * n[0], r[1] + self.params.h * n[1]

    def cg_derivs(self, gamma: F64) -> tuple[list[F64], list[F64]]:
        """(c, c', c'', c''') and (n, n', n'', n''') at γ, each (..., 3)."""
        gamma = np.asarray(gamma, dtype=np.float64)
        r = self._eval(self._r, gamma, 3)
        n = self.normal_derivs(gamma, 3)
        h = self.params.h
        return [r[k] + h * n[k] for k in range(4)], n

    def speed(self, gamma: F64) -> F64:
        """‖c'(γ)‖, the CG path's length per unit γ [m]."""
        speed: F64 = np.linalg.norm(self.cg_point_tangent(gamma)[1], axis=-1)
        return speed

    # --- arc length ------------------------------------------------------------------------
    def _cum_arc(self, gamma: F64) -> F64:
        """∫_{γ_lo}^{γ} ‖c'‖ dγ from the panel table + one 8-point Gauss–Legendre panel."""
        e = self._edges
        j = np.clip(np.searchsorted(e, gamma, side='right') - 1, 0, len(e) - 2)
        a = e[j]
        half = 0.5 * (gamma - a)
        nodes = a[..., None] + half[..., None] * (1.0 + GL_NODES)
        return self._cum[j] + half * (self.speed(nodes) @ GL_WEIGHTS)

    def arc_length(self, gamma: F64) -> F64:
        """s(γ) = ∫_{γ0}^{γ} ‖c'(γ)‖ dγ (eq. 4.2, CG path), negative behind γ0 [m]."""
        return self._cum_arc(np.asarray(gamma, dtype=np.float64)) - self._s0

    def gamma_at_arc(self, s: F64) -> F64:
        """Exact inverse of :meth:`arc_length` (table interpolation + Newton to round-off).

        Raises:
            ParameterError: s outside the tabulated range (module 2 behind the curve's start).
        """
        s = np.asarray(s, dtype=np.float64)
        target = s + self._s0
        if np.any(target < self._cum[0] - 1e-12) or np.any(target > self._cum[-1] + 1e-9):
            msg = (f'curve {self.params.curve.name}: arc length {float(np.min(s)):.6g}..{float(np.max(s)):.6g} m '
                   f'is outside the tabulated range {-self._s0:.6g}..{self._cum[-1] - self._s0:.6g} m '
                   f'(docs/decisions/octopod-planning-module2-placement.md: extend the curve below gamma0 '
                   f'or start further along)')
            raise ParameterError(msg)
        g = np.interp(target, self._cum, self._edges)
        for _ in range(6):
            step = (self._cum_arc(g) - target) / self.speed(g)
            g = g - step
            if np.all(np.abs(step) <= 1e-15 * (1.0 + np.abs(g))):
                break
        return g

    # --- module 1 ------------------------------------------------------------------------
    def module1(self, s: F64, s_d: F64, s_dd: F64) -> ModuleMotion:
        """Module 1 from its arc length and its time derivatives (shape (N,)), §4.2.1 (eqs. 4.4–4.12)."""
        g = self.gamma_at_arc(s)
        c, n = self.cg_derivs(g)
        sigma = np.linalg.norm(c[1], axis=-1)
        gd = s_d / sigma
        sigma_1 = dot(c[1], c[2]) / sigma  # d‖c'‖/dγ
        gdd = (s_dd - sigma_1 * gd**2) / sigma
        gd_, gdd_ = gd[..., None], gdd[..., None]
        x = c[0]
        v = c[1] * gd_
        a = c[2] * gd_**2 + c[1] * gdd_
        nt = (n[0], n[1] * gd_, n[2] * gd_**2 + n[1] * gdd_)
        qt = (c[1], c[2] * gd_, c[3] * gd_**2 + c[2] * gdd_)
        ey = unit3(*cross3(nt, qt))
        ex = cross3(ey, nt)
        R, Rd, Rdd = frame3(ex, ey, nt)
        return module_motion(g, gd, gdd, x, v, a, R, Rd, Rdd)

    # --- module 2 ------------------------------------------------------------------------
    def module2(self, m1: ModuleMotion, s: F64) -> tuple[ModuleMotion, F64]:
        """Module 2 behind module 1 (§4.2.2, Fig. 4.1, eqs. 4.13–4.15); returns (motion, p_s (N, 3)).

        Raises:
            ParameterError: no intersection within the search window.
            SingularityError: the CG path is tangent to the sphere at CG2 (d·c' = 0).
        """
        L = self.params.L_s
        ex1, ex1d, ex1dd = m1.R[..., :, 0], m1.R_d[..., :, 0], m1.R_dd[..., :, 0]
        ps, psd, psdd = m1.x - L * ex1, m1.v - L * ex1d, m1.a - L * ex1dd
        g2 = self._intersect(ps, s, m1.gamma)
        c, n = self.cg_derivs(g2)
        d = c[0] - ps
        den = dot(d, c[1])
        tiny = 1e-9 * L * np.linalg.norm(c[1], axis=-1)
        if np.any(np.abs(den) <= tiny):
            k = int(np.argmax(np.abs(den) <= tiny))
            msg = (f'module 2: CG path tangent to the joint sphere at gamma={g2[k]:.6g} '
                   f'(sample {k}); module 2 position is not differentiable there')
            raise SingularityError(msg)
        gd = dot(d, psd) / den
        gd_ = gd[..., None]
        dd = c[1] * gd_ - psd
        gdd = (dot(d, psdd) - dot(dd, dd) - dot(d, c[2]) * gd**2) / den
        gdd_ = gdd[..., None]
        x = c[0]
        v = c[1] * gd_
        a = c[2] * gd_**2 + c[1] * gdd_
        w = (ps - x, psd - v, psdd - a)
        ex = unit3(*w)
        nt = (n[0], n[1] * gd_, n[2] * gd_**2 + n[1] * gdd_)
        ey = unit3(*cross3(nt, ex))
        ez = cross3(ex, ey)
        R, Rd, Rdd = frame3(ex, ey, ez)
        return module_motion(g2, gd, gdd, x, v, a, R, Rd, Rdd), ps

    def _intersect(self, ps: F64, s1: F64, g1: F64) -> F64:
        """Largest γ2 < γ1 with ‖c(γ2) − p_s‖ = L_s (the first crossing behind CG1).

        Backward scan from CG1 in arc-length steps L_s/16 (γ from the monotone table), the first
        sign change of ‖c − p_s‖ − L_s brackets CG2; then bisection and safeguarded Newton in γ.
        """
        L = self.params.L_s
        ds = L / 16.0
        n_scan = max(16, math.ceil(self.params.search_window * 2.0 * L / ds))
        s_lo = float(self._cum[0] - self._s0)
        N = s1.shape[0]
        found = np.zeros(N, dtype=bool)
        lo = np.full(N, np.nan)
        hi = np.full(N, np.nan)
        chunk = 8
        for j0 in range(1, n_scan + 1, chunk):  # chunks of scan points, vectorised over samples
            js = np.arange(j0, min(j0 + chunk, n_scan + 1))
            todo = np.flatnonzero(~found)
            sj = np.maximum(s1[todo, None] - js * ds, s_lo)  # (M, J)
            gj = np.interp(sj + self._s0, self._cum, self._edges)
            phi = np.linalg.norm(self._cg(gj) - ps[todo, None], axis=-1) - L
            hit = phi >= 0.0
            anyhit = hit.any(axis=1)
            first = np.argmax(hit, axis=1)
            rows = todo[anyhit]
            jf = first[anyhit]
            lo[rows] = gj[anyhit, jf]
            prev_s = np.where(jf > 0, sj[anyhit, np.maximum(jf - 1, 0)], s1[rows] - (js[0] - 1) * ds)
            hi[rows] = np.interp(prev_s + self._s0, self._cum, self._edges)
            found[rows] = True
            if found.all():
                break
        if not np.all(found):
            k = int(np.argmax(~found))
            msg = (f'module 2: no intersection of the joint sphere (radius L_s={L:g} m) with the '
                   f'CG path within {self.params.search_window:g} x 2 L_s behind module 1 at '
                   f'gamma={g1[k]:.6g} (sample {k}); docs/decisions/octopod-planning-module2-placement.md: '
                   f'extend the curve below gamma0, '
                   f'start module 1 further along, or raise search_window')
            raise ParameterError(msg)
        ga, gb = lo, hi  # f(ga) >= 0 > f(gb)
        for _ in range(4):
            gm = 0.5 * (ga + gb)
            fm = np.linalg.norm(self._cg(gm) - ps, axis=-1) - L
            ga, gb = np.where(fm >= 0.0, gm, ga), np.where(fm >= 0.0, gb, gm)
        g: F64 = 0.5 * (ga + gb)
        width = np.abs(gb - ga)
        for _ in range(8):
            c, c1 = self.cg_point_tangent(g)
            d = c - ps
            step = 0.5 * (dot(d, d) - L * L) / dot(d, c1)
            g = np.clip(g - step, np.minimum(ga, gb) - width, np.maximum(ga, gb) + width)
            if np.all(np.abs(step) <= 1e-15 * (1.0 + np.abs(g))):
                break
        resid = np.abs(np.linalg.norm(self._cg(g) - ps, axis=-1) - L)
        if np.any(resid > 1e-10):
            k = int(np.argmax(resid))
            msg = f'module 2: sphere–curve intersection did not converge at sample {k} (residual {resid[k]:.3g} m)'
            raise ParameterError(msg)
        return g

    def _cg(self, gamma: F64) -> F64:
        r = self._eval(self._r, gamma, 0)[0]
        if self.params.h == 0.0:
            return r
        return r + self.params.h * self.normal_derivs(gamma, 0)[0]

    # --- both modules ------------------------------------------------------------------------
    @np.errstate(all='ignore')  # overflow and NaN are refused explicitly below
    def motion_at_arc(self, s: F64, s_d: F64 | None = None, s_dd: F64 | None = None,
                      t: F64 | None = None) -> BodyMotion:
        """Both modules at module-1 arc lengths s (N,) with rates ṡ, s̈ (default 0: at rest).

        Raises:
            ParameterError: a non-finite value (a derivative of the curve or surface overflows).
        """
        s = np.atleast_1d(np.asarray(s, dtype=np.float64))
        s_d = np.zeros_like(s) if s_d is None else np.atleast_1d(np.asarray(s_d, dtype=np.float64))
        s_dd = np.zeros_like(s) if s_dd is None else np.atleast_1d(np.asarray(s_dd, dtype=np.float64))
        m1 = self.module1(s, s_d, s_dd)
        m2, ps = self.module2(m1, s)

        def stack(name: str) -> F64:
            """Field ``name`` of both modules, stacked on the module axis 1."""
            return np.stack([getattr(m1, name), getattr(m2, name)], axis=1)

        R = stack('R')
        euler = module_euler(R)
        if euler.shape[0] > 1:
            euler = np.unwrap(euler, axis=0)
        omega, alpha = stack('omega'), stack('alpha')
        check_gimbal(euler)
        euler_d = omega_to_euler_rates(euler, omega)
        bias = euler_to_alpha(euler, euler_d, np.zeros_like(euler_d))
        euler_dd = omega_to_euler_rates(euler, alpha - bias)
        motion = BodyMotion(
            t=np.full_like(s, np.nan) if t is None else t, s=s, s_d=s_d, s_dd=s_dd,
            gamma=stack('gamma'), gamma_d=stack('gamma_d'), gamma_dd=stack('gamma_dd'),
            x=stack('x'), v=stack('v'), a=stack('a'), R=R, omega=omega, alpha=alpha,
            euler=euler, euler_d=euler_d, euler_dd=euler_dd, p_s=ps)
        check_motion_finite(self.params.where(), motion._asdict(), motion.gamma[:, 0], motion.t)
        return motion

    def motion(self, t: F64) -> BodyMotion:
        """Both modules at times t (N,) [s] (sorted t gives continuous, unwrapped Euler angles).

        s(t) = S (10τ³ − 15τ⁴ + 6τ⁵), τ = t/t_f (4.3, B.6–B.8), held at the ends outside [0, t_f].
        """
        t = np.atleast_1d(as_array(t, 't'))
        check_finite(t, 't')
        q = quintic_profile(t, self.params.duration, self.S)
        return self.motion_at_arc(q.s, q.sd, q.sdd, t=t)


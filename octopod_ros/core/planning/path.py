"""Body trajectories of modules 1 and 2 along a curve on a surface (Silva Rico 2009, ch. IV).

Module 1 (the master) moves its CG along the **CG path** ``c(γ) = r(γ) + h n(r(γ))``: the tracking
curve r lies on the surface F = 0 and the CG is lifted by the body height h along the unit normal
(docs/decisions/octopod-planning-cg-path.md). The arc length of c follows the quintic of Appendix B
(eqs. B.6–B.8, the printed coefficients read as a3 = 10 S/t_f³ …), γ(t) is the exact inverse of the
tabulated arc length instead of the thesis' numerical solution of eqs. 4.4–4.4a ([A],
docs/decisions/octopod-planning-arc-length-inversion.md), and every velocity and acceleration is the analytic chain rule
through γ(t), no numerical
differentiation:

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
from typing import Any, NamedTuple

import numpy as np
import sympy as sp

from closed_chain_sim.core.errors import ParameterError, SingularityError
from closed_chain_sim.core.quintic import quintic_profile
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite

from ..kinematics.frames import euler_to_alpha, module_euler, omega_to_euler_rates
from ..params import BODY_HEIGHT, L_S
from .curve import Curve
from .expressions import Work, compile_expression, differentiate, ordinal, substitute
from .surface import Surface

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)  # 8-point Gauss–Legendre on [−1, 1]
#: the arc-length table reaches at most MAX_BACK_SPAN · (γf − γ0) behind γ0 (module 2 starts there), in at most
#: MAX_BACK_PANELS · n_panels panels (wider than the forward ones beyond that): a short walk or a
#: slowly parametrised curve cannot ask for millions of panels (docs/decisions/octopod-planning-bounded-expressions.md)
MAX_BACK_SPAN = 32.0
MAX_BACK_PANELS = 8


# ---------------------------------------------------------------------------- vector helpers
def _dot(a: F64, b: F64) -> F64:
    out: F64 = np.einsum('...i,...i->...', a, b)
    return out


def _unit3(v: F64, vd: F64, vdd: F64) -> tuple[F64, F64, F64]:
    """u = v/‖v‖ and its first two derivatives (v = u w, w = ‖v‖, w' = u·v', w'' = u'·v' + u·v'')."""
    w = np.linalg.norm(v, axis=-1)[..., None]
    u = v / w
    w1 = _dot(u, vd)[..., None]
    u1 = (vd - u * w1) / w
    w2 = (_dot(u1, vd) + _dot(u, vdd))[..., None]
    u2 = (vdd - 2.0 * u1 * w1 - u * w2) / w
    return u, u1, u2


def _unit4(v: F64, v1: F64, v2: F64, v3: F64) -> tuple[F64, F64, F64, F64]:
    """As :func:`_unit3` plus the third derivative, u''' = (v''' − 3u''w' − 3u'w'' − u w''')/w."""
    u, u1, u2 = _unit3(v, v1, v2)
    w = np.linalg.norm(v, axis=-1)[..., None]
    w1 = _dot(u, v1)[..., None]
    w2 = (_dot(u1, v1) + _dot(u, v2))[..., None]
    w3 = (_dot(u2, v1) + 2.0 * _dot(u1, v2) + _dot(u, v3))[..., None]
    u3 = (v3 - 3.0 * u2 * w1 - 3.0 * u1 * w2 - u * w3) / w
    return u, u1, u2, u3


def _cross3(a: tuple[F64, F64, F64], b: tuple[F64, F64, F64]) -> tuple[F64, F64, F64]:
    """a × b and its first two derivatives (product rule)."""
    return (np.cross(a[0], b[0]),
            np.cross(a[1], b[0]) + np.cross(a[0], b[1]),
            np.cross(a[2], b[0]) + 2.0 * np.cross(a[1], b[1]) + np.cross(a[0], b[2]))


def _vee(M: F64) -> F64:
    """Axial vector of the skew part of M (..., 3, 3) → (..., 3)."""
    return 0.5 * np.stack([M[..., 2, 1] - M[..., 1, 2],
                           M[..., 0, 2] - M[..., 2, 0],
                           M[..., 1, 0] - M[..., 0, 1]], axis=-1)


def _frame3(ex: tuple[F64, F64, F64], ey: tuple[F64, F64, F64], ez: tuple[F64, F64, F64]) -> tuple[F64, F64, F64]:
    """Columns → R, Ṙ, R̈ (..., 3, 3)."""
    R, R_d, R_dd = (np.stack([ex[k], ey[k], ez[k]], axis=-1) for k in range(3))
    return R, R_d, R_dd


# ---------------------------------------------------------------------------- results
class ModuleMotion(NamedTuple):
    """Motion of one module at N samples (world axes). Shapes for N samples."""

    gamma: F64  # (N,) curve parameter of the CG
    gamma_d: F64  # (N,) γ̇ [1/s]
    gamma_dd: F64  # (N,) γ̈ [1/s²]
    x: F64  # (N, 3) CG [m]
    v: F64  # (N, 3) [m/s]
    a: F64  # (N, 3) [m/s²]
    R: F64  # (N, 3, 3) module → world
    R_d: F64  # (N, 3, 3) Ṙ [1/s]
    R_dd: F64  # (N, 3, 3) R̈ [1/s²]
    omega: F64  # (N, 3) Ω [rad/s]
    alpha: F64  # (N, 3) α [rad/s²]


class BodyMotion(NamedTuple):
    """Both modules at N samples (module axis 1: index 0 = module 1, 1 = module 2)."""

    t: F64  # (N,) [s]
    s: F64  # (N,) arc length of module 1's CG path from γ0 [m]
    s_d: F64  # (N,) ṡ [m/s]
    s_dd: F64  # (N,) s̈ [m/s²]
    gamma: F64  # (N, 2) [—]
    gamma_d: F64  # (N, 2) [1/s]
    gamma_dd: F64  # (N, 2) [1/s²]
    x: F64  # (N, 2, 3) CGs [m]
    v: F64  # (N, 2, 3) [m/s]
    a: F64  # (N, 2, 3) [m/s²]
    R: F64  # (N, 2, 3, 3) R_cj^0
    omega: F64  # (N, 2, 3) [rad/s]
    alpha: F64  # (N, 2, 3) [rad/s²]
    euler: F64  # (N, 2, 3) (ψ, θ, φ) [rad], unwrapped along the time axis
    euler_d: F64  # (N, 2, 3) [rad/s]
    euler_dd: F64  # (N, 2, 3) [rad/s²]
    p_s: F64  # (N, 3) spherical joint [m]


# ---------------------------------------------------------------------------- description
@dataclass(frozen=True, slots=True, kw_only=True)
class BodyPathParams:
    """Inputs of the body trajectory (the thesis' surface, curve and total time; plus h and L_s).

    Attributes:
        surface: walking surface F = 0, ∇F pointing away from the ground.
        curve: tracking curve r(γ) on the surface, defined for γ < gamma0 too (module 2 starts behind).
        gamma0, gamma_f: start and end parameter of module 1 ([A]; γ0 = 0 in eq. 4.4a,
            any value accepted here) [—].
        duration: total time t_f [s].
        h: CG height along the surface normal [A] [m].
        L_s: CG ↔ spherical-joint distance, r_s1 = (−L_s, 0, 0) (docs/decisions/octopod-kinematics-placeholders.md) [m].
        on_surface_tol: accepted |F(r)|/‖∇F‖ on the curve [m].
        n_panels: Gauss–Legendre panels of the arc-length table over module 1's range.
        gamma_min: lowest γ the curve is defined at (None: unbounded, extended as needed).
        search_window: how far behind CG1 (arc length, in units of 2 L_s) to look for CG2.
    """

    surface: Surface
    curve: Curve
    gamma0: float = 0.0
    gamma_f: float
    duration: float = 40.0
    h: float = BODY_HEIGHT
    L_s: float = L_S
    on_surface_tol: float = 1e-6
    n_panels: int = 1024
    gamma_min: float | None = None
    search_window: float = 3.0

    def __post_init__(self) -> None:
        if not isinstance(self.surface, Surface):
            msg = f'surface: expected a Surface, got {type(self.surface).__name__}'
            raise ParameterError(msg)
        if not isinstance(self.curve, Curve):
            msg = f'curve: expected a Curve, got {type(self.curve).__name__}'
            raise ParameterError(msg)
        for key in ('gamma0', 'gamma_f', 'duration', 'h', 'L_s', 'on_surface_tol', 'search_window'):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                msg = f'{key}: expected a finite number, got {value!r}'
                raise ParameterError(msg)
        for key in ('duration', 'L_s', 'on_surface_tol', 'search_window'):
            if getattr(self, key) <= 0.0:
                msg = f'{key}: expected > 0, got {getattr(self, key)!r}'
                raise ParameterError(msg)
        if self.h < 0.0:
            msg = f'h: body height must be >= 0 m, got {self.h!r}'
            raise ParameterError(msg)
        if not self.gamma_f > self.gamma0:
            msg = f'gamma_f must exceed gamma0, got gamma0={self.gamma0!r}, gamma_f={self.gamma_f!r}'
            raise ParameterError(msg)
        if not isinstance(self.n_panels, int) or self.n_panels < 8:
            msg = f'n_panels: expected an int >= 8, got {self.n_panels!r}'
            raise ParameterError(msg)
        if self.gamma_min is not None and not self.gamma_min < self.gamma0:
            msg = f'gamma_min must be < gamma0, got {self.gamma_min!r}'
            raise ParameterError(msg)


# ---------------------------------------------------------------------------- the model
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
            return list(_unit3(G1[0], G1[1], np.zeros_like(G1[1])))[:2]
        G3 = self._eval(self._G, gamma, 3)
        return list(_unit4(G3[0], G3[1], G3[2], G3[3]))[: order + 1]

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

    def _speed(self, gamma: F64) -> F64:
        speed: F64 = np.linalg.norm(self.cg_point_tangent(gamma)[1], axis=-1)
        return speed

    # --- arc length ------------------------------------------------------------------------
    def _cum_arc(self, gamma: F64) -> F64:
        """∫_{γ_lo}^{γ} ‖c'‖ dγ from the panel table + one 8-point Gauss–Legendre panel."""
        e = self._edges
        j = np.clip(np.searchsorted(e, gamma, side='right') - 1, 0, len(e) - 2)
        a = e[j]
        half = 0.5 * (gamma - a)
        nodes = a[..., None] + half[..., None] * (1.0 + _GL_X)
        return self._cum[j] + half * (self._speed(nodes) @ _GL_W)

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
            step = (self._cum_arc(g) - target) / self._speed(g)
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
        sigma_1 = _dot(c[1], c[2]) / sigma  # d‖c'‖/dγ
        gdd = (s_dd - sigma_1 * gd**2) / sigma
        gd_, gdd_ = gd[..., None], gdd[..., None]
        x = c[0]
        v = c[1] * gd_
        a = c[2] * gd_**2 + c[1] * gdd_
        nt = (n[0], n[1] * gd_, n[2] * gd_**2 + n[1] * gdd_)
        qt = (c[1], c[2] * gd_, c[3] * gd_**2 + c[2] * gdd_)
        ey = _unit3(*_cross3(nt, qt))
        ex = _cross3(ey, nt)
        R, Rd, Rdd = _frame3(ex, ey, nt)
        return _module_motion(g, gd, gdd, x, v, a, R, Rd, Rdd)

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
        den = _dot(d, c[1])
        tiny = 1e-9 * L * np.linalg.norm(c[1], axis=-1)
        if np.any(np.abs(den) <= tiny):
            k = int(np.argmax(np.abs(den) <= tiny))
            msg = (f'module 2: CG path tangent to the joint sphere at gamma={g2[k]:.6g} '
                   f'(sample {k}); module 2 position is not differentiable there')
            raise SingularityError(msg)
        gd = _dot(d, psd) / den
        gd_ = gd[..., None]
        dd = c[1] * gd_ - psd
        gdd = (_dot(d, psdd) - _dot(dd, dd) - _dot(d, c[2]) * gd**2) / den
        gdd_ = gdd[..., None]
        x = c[0]
        v = c[1] * gd_
        a = c[2] * gd_**2 + c[1] * gdd_
        w = (ps - x, psd - v, psdd - a)
        ex = _unit3(*w)
        nt = (n[0], n[1] * gd_, n[2] * gd_**2 + n[1] * gdd_)
        ey = _unit3(*_cross3(nt, ex))
        ez = _cross3(ex, ey)
        R, Rd, Rdd = _frame3(ex, ey, ez)
        return _module_motion(g2, gd, gdd, x, v, a, R, Rd, Rdd), ps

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
            step = 0.5 * (_dot(d, d) - L * L) / _dot(d, c1)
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
        _check_gimbal(euler)
        euler_d = omega_to_euler_rates(euler, omega)
        bias = euler_to_alpha(euler, euler_d, np.zeros_like(euler_d))
        euler_dd = omega_to_euler_rates(euler, alpha - bias)
        motion = BodyMotion(
            t=np.full_like(s, np.nan) if t is None else t, s=s, s_d=s_d, s_dd=s_dd,
            gamma=stack('gamma'), gamma_d=stack('gamma_d'), gamma_dd=stack('gamma_dd'),
            x=stack('x'), v=stack('v'), a=stack('a'), R=R, omega=omega, alpha=alpha,
            euler=euler, euler_d=euler_d, euler_dd=euler_dd, p_s=ps)
        check_motion_finite(_where(self.params), motion._asdict(), motion.gamma[:, 0], motion.t)
        return motion

    def motion(self, t: F64) -> BodyMotion:
        """Both modules at times t (N,) [s] (sorted t gives continuous, unwrapped Euler angles).

        s(t) = S (10τ³ − 15τ⁴ + 6τ⁵), τ = t/t_f (4.3, B.6–B.8), held at the ends outside [0, t_f].
        """
        t = np.atleast_1d(as_array(t, 't'))
        check_finite(t, 't')
        q = quintic_profile(t, self.params.duration, self.S)
        return self.motion_at_arc(q.s, q.sd, q.sdd, t=t)


def _where(P: BodyPathParams) -> str:
    return f'curve {P.curve.name} on surface {P.surface.expression!r}'


def _not_finite(values: dict[str, F64]) -> tuple[str, int, str] | None:
    """First (name, leading index, problem) of a non-finite value in ``values`` (arrays (N, ...)), or None."""
    for name, value in values.items():
        v = np.asarray(value, dtype=np.float64).reshape(np.shape(value)[0], -1)
        bad = ~np.isfinite(v)
        if np.any(bad):
            k = int(np.argmax(bad.any(axis=1)))
            problem = 'grows beyond float range' if np.any(np.isinf(v[k])) else 'is undefined (NaN)'
            return name, k, problem
    return None


def check_motion_finite(where: str, values: dict[str, F64], gamma: F64, t: F64 | None = None) -> None:
    """Refuse a planned motion holding inf or NaN: the planner never hands one on.

    Args:
        where: the curve and surface, for the message.
        values: arrays with the sample axis first, by name (``t`` is skipped).
        gamma: (N,) curve parameter of module 1 per sample, t: (N,) times [s] (or None).

    Raises:
        ParameterError: naming the quantity, the sample, its time and γ.
    """
    bad = _not_finite({k: v for k, v in values.items() if k != 't'})
    if bad is not None:
        name, k, problem = bad
        at = f't={t[k]:.6g} s, ' if t is not None and np.isfinite(t[k]) else ''
        msg = (f'{where}: the planned {name} {problem} at sample {k} ({at}gamma={gamma[k]:.6g}); '
               f'a derivative of the curve or the surface overflows there '
               f'(docs/decisions/octopod-planning-bounded-expressions.md)')
        raise ParameterError(msg)


def _check_gimbal(euler: F64) -> None:
    cth = np.cos(euler[..., 1])
    if np.any(np.abs(cth) < 1e-6):
        index = tuple(int(i) for i in np.argwhere(np.abs(cth) < 1e-6)[0])
        msg = (f'module Euler pitch theta = ±90 deg at (sample, module) {index}: Euler rates undefined '
               f'(docs/decisions/octopod-planning-module1-frame.md)')
        raise SingularityError(msg)


def _module_motion(g: F64, gd: F64, gdd: F64, x: F64, v: F64, a: F64,
                   R: F64, Rd: F64, Rdd: F64) -> ModuleMotion:
    Rt = np.swapaxes(R, -1, -2)
    omega = _vee(Rd @ Rt)
    alpha = _vee(Rdd @ Rt)  # d/dt(Ṙ Rᵀ) = R̈ Rᵀ + Ṙ Ṙᵀ; the second term is symmetric
    return ModuleMotion(g, gd, gdd, x, v, a, R, Rd, Rdd, omega, alpha)


# ---------------------------------------------------------------------------- construction
@np.errstate(all='ignore')  # overflow and NaN on the table are refused explicitly
def build_body_path(params: BodyPathParams) -> BodyPath:
    """Compile the CG path, tabulate its arc length and validate the inputs (§4.2.1).

    The composite G(γ) = ∇F(r(γ)) and r(γ) are differentiated three times with sympy; the table
    covers [γ_lo, γ_f] with γ_lo far enough behind γ0 for module 2.

    Raises:
        ParameterError: the curve leaves the surface, ∇F = 0, a degenerate tangent (r' = 0 or
            c' ∥ n), a non-finite value, or too little curve behind γ0 — naming the curve, the
            surface and the γ where it fails.
    """
    P = params
    gsym = P.curve.gamma
    xs, ys, zs = P.surface.symbols
    r_sym = list(P.curve.r_sym)
    sub = {xs: r_sym[0], ys: r_sym[1], zs: r_sym[2]}
    work = Work(_where(P))  # bounded symbolic work (docs/decisions/octopod-planning-bounded-expressions.md)
    grad_sym = [substitute(g, sub, work, step=f'dF/d{v}(r(gamma))')
                for g, v in zip(P.surface.grad_sym, 'xyz', strict=True)]
    F_on_curve = compile_expression(substitute(P.surface.F_sym, sub, work, step='F(r(gamma))'), [gsym], work,
                                    step='F(r(gamma))')

    def derivs(exprs: list[sp.Expr], labels: list[str]) -> list[list[Any]]:
        """Compiled exprs and their γ-derivatives up to the 3rd (the 4th is never built)."""
        out, cur = [], exprs
        for k in range(4):
            out.append([compile_expression(e, [gsym], work, step=f'{label}, derivative {k}')
                        for e, label in zip(cur, labels, strict=True)])
            if k < 3:
                cur = [differentiate(e, gsym, work, step=f'the {ordinal(k + 1)} derivative of {label} in gamma')
                       for e, label in zip(cur, labels, strict=True)]
        return out

    r_f = derivs(r_sym, ['x(gamma)', 'y(gamma)', 'z(gamma)'])
    G_f = derivs(grad_sym, ['dF/dx(r(gamma))', 'dF/dy(r(gamma))', 'dF/dz(r(gamma))'])
    dummy = BodyPath(P, 1.0, P.gamma0, r_f, G_f, np.array([P.gamma0, P.gamma_f]), np.zeros(2), 0.0)

    # room behind γ0 for module 2: need search_window · 2 L_s of arc length
    need = P.search_window * 2.0 * P.L_s + 4.0 * P.L_s
    span = P.gamma_f - P.gamma0
    max_back = MAX_BACK_SPAN * span  # at most MAX_BACK_SPAN · n_panels panels behind γ0
    lo = P.gamma0
    if P.gamma_min is not None:
        lo = max(P.gamma_min, P.gamma0 - max_back)
    else:
        back = 0.25 * span
        while True:
            lo = P.gamma0 - back
            nodes = np.linspace(lo, P.gamma0, 257)
            with np.errstate(all='ignore'):
                sp_ = dummy._speed(nodes)
            if not np.all(np.isfinite(sp_)):
                break
            if np.trapezoid(sp_, nodes) >= need or back >= max_back:
                break  # too little room shows as the module-2 start error when module 2 is placed
            back = min(2.0 * back, max_back)
    # panels: n_panels over [γ0, γf], the same width behind, at most MAX_BACK_PANELS · n_panels of them
    width = span / P.n_panels
    n_back = math.ceil((P.gamma0 - lo) / width)
    edges: F64 = P.gamma0 + width * np.arange(-n_back, P.n_panels + 1, dtype=np.float64)
    if n_back > MAX_BACK_PANELS * P.n_panels:  # far behind (short walk, slow curve): wider panels there
        n_back = MAX_BACK_PANELS * P.n_panels
        behind = P.gamma0 - (P.gamma0 - lo) * np.arange(n_back, 0, -1, dtype=np.float64) / n_back
        edges = np.concatenate([behind, edges[edges >= P.gamma0]])
    edges[0] = max(edges[0], lo)
    a, b = edges[:-1], edges[1:]
    half = 0.5 * (b - a)
    nodes = a[:, None] + half[:, None] * (1.0 + _GL_X)
    _validate_nodes(P, dummy, F_on_curve, np.sort(np.concatenate([nodes.ravel(), edges])))
    speed = dummy._speed(nodes)
    cum = np.concatenate([[0.0], np.cumsum(half * (speed @ _GL_W))])
    i0 = n_back
    s0 = float(cum[i0])
    path = BodyPath(P, float(cum[-1] - s0), float(edges[0]), r_f, G_f, edges, cum, s0, work.used)
    if not path.S > 0.0:
        msg = f'curve {P.curve.name}: zero arc length between gamma0 and gamma_f'
        raise ParameterError(msg)
    return path


def _validate_nodes(P: BodyPathParams, path: BodyPath, F_on_curve: Any, g: F64) -> None:
    """Check the curve and surface at the quadrature nodes; name the first failing γ."""
    where = _where(P)
    with np.errstate(all='ignore'):
        r = path._eval(path._r, g, 3)
        Gs = path._eval(path._G, g, 3)
        F = F_on_curve(g)
    bad = _not_finite({'r(gamma)': r[0], "r'(gamma)": r[1], 'grad F(r(gamma))': Gs[0], 'F(r(gamma))': F})
    if bad is not None:
        name, k, problem = bad
        msg = (f'{where}: not finite at gamma={g[k]:.6g}: {name} {problem} there (the curve and surface must '
               f'be defined on [{g.min():.6g}, {g.max():.6g}], including room behind gamma0 for module 2, '
               f'docs/decisions/octopod-planning-module2-placement.md; set gamma_min if the curve ends there)')
        raise ParameterError(msg)
    G = Gs[0]
    gn = np.linalg.norm(G, axis=-1)
    if np.any(gn <= 1e-12):
        k = int(np.argmax(gn <= 1e-12))
        msg = f'{where}: zero surface gradient at gamma={g[k]:.6g}, point {r[0][k].round(6).tolist()}'
        raise ParameterError(msg)
    off = np.abs(F) / gn
    if np.any(off > P.on_surface_tol):
        k = int(np.argmax(off))
        msg = (f'{where}: the curve is not on the surface: |F|/|grad F| = {off[k]:.3g} m > '
               f'{P.on_surface_tol:g} m at gamma={g[k]:.6g}')
        raise ParameterError(msg)
    rn = np.linalg.norm(r[1], axis=-1)
    if np.any(rn <= 1e-9):
        k = int(np.argmax(rn <= 1e-9))
        msg = f"{where}: degenerate tangent r'(gamma) = 0 at gamma={g[k]:.6g}"
        raise ParameterError(msg)
    higher = {f'the {ordinal(j)} derivative of {name} in gamma': values[j]
              for name, values in (('r(gamma)', r), ('grad F(r(gamma))', Gs)) for j in (1, 2, 3)}
    bad = _not_finite(higher)
    if bad is not None:  # the body accelerations need them all
        name, k, problem = bad
        msg = f'{where}: {name} {problem} at gamma={g[k]:.6g} (docs/decisions/octopod-planning-bounded-expressions.md)'
        raise ParameterError(msg)
    n = G / gn[:, None]
    with np.errstate(all='ignore'):
        c = path.cg_derivs(g)[0]
    lateral = np.linalg.norm(np.cross(n, c[1]), axis=-1) / np.linalg.norm(c[1], axis=-1)
    degenerate = ~(lateral > 1e-6) | ~(_dot(c[1], r[1]) > 0.0)  # c' must run along r' (h < radius of curvature)
    if np.any(degenerate):
        k = int(np.argmax(degenerate))
        msg = (f"{where}: degenerate CG-path tangent at gamma={g[k]:.6g} (c' = 0 or parallel to the "
               f'normal; body height h={P.h:g} m exceeds the radius of curvature?)')
        raise ParameterError(msg)

"""Module 2 of the online planner: the thesis' sphere–curve rule on the curve walked so far
(Silva Rico 2009, §4.2.2, Fig. 4.1, eqs. 4.13–4.15), on the *trail* that module 1 lays by walking
forward (docs/decisions/octopod-planning-online-module2-trail.md).

The thesis puts module 2's CG on the curve module 1's CG follows, at the intersection behind CG1 of
the sphere of radius L_s about the spherical joint p_s = x_c1 − L_s e_x1. Online, that curve is the
one walked so far. Walking forward along the heading this is exactly the thesis' rule; but a
lateral step or a turn on the spot walks no curve behind module 1 (the sphere meets none), so the
trail is laid only by the forward part of the motion: in module 1's tangent plane, a unicycle with
forward speed vx (walking forward only: vx > 0) and the *trail yaw rate*

    ω_f = κ_max vx sat(wz / (κ_max vx)),   sat(u) = u for |u| ≤ ½, smooth (C²) to ±1 beyond [A]

(κ_max = 2/follow_radius): an arc of radius ≥ follow_radius is laid exactly as walked; the rest
of the yaw rate, the lateral speed and walking backwards carry trail and module 2 along with
module 1 (module 2 keeps its articulation). The trail is kept as samples (σ_k, ψ_k, κ_k, X_k) of forward distance σ,
trail heading ψ, curvature κ = dψ/dσ and trail-plane point X, with ψ(σ) the cubic Hermite between
samples and X = X_k + ∫ (cos ψ, sin ψ) dσ (Gauss–Legendre), so the trail is C².

The intersection σ2 < σ1 of ‖X(σ2) − P_s‖ = L_s, P_s = X(σ1) − L_s u(ψ1), gives module 2's heading
u2 = (P_s − X(σ2))/L_s and the articulation β = ∠u2 − ψ1; its rates by implicit differentiation,
as the offline planner does for γ2 (eqs. 4.13–4.15 [D]):

    d = X(σ2) − P_s,  σ̇2 = d·Ṗ_s / d·X',  σ̈2 = (d·P̈_s − ḋ·ḋ − d·X'' σ̇2²) / d·X'

Module 2 in 3-D is module 1's frame turned by β about module 1's normal at the joint:
``R_c2^0 = R_c1^0 Rz(β)``, ``x_c2 = p_s − L_s R_c2^0 e_x`` — the thesis' module 2 on a plane; on a
curved surface module 2 shares module 1's tangent plane [A] (its CG then sits off its nominal
height by the surface's sag over 2 L_s: measured in the decision record).

# code     thesis / [A]   meaning                                              unit    shape
# sigma    σ              forward distance walked by module 1 (trail parameter)  m      ()
# psi_f    ψ_f            trail heading of module 1 (trail plane)                rad     ()
# beta     β [A]          articulation: module 2's yaw relative to module 1      rad     ()
# p_s      —              spherical joint, world                                 m       (3,)
"""

from __future__ import annotations

import bisect
import math
from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.errors import ParameterError, SingularityError
from closed_chain_sim.core.types import F64

from ..kinematics.frames import Rz
from .surface_walk import Module1Motion, vee

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
SAT_LINEAR = 0.5  # sat(u) = u for |u| ≤ SAT_LINEAR
NEWTON_STEPS, NEWTON_TOL = 8, 1e-13  # module 2's intersection: at most 8 Newton steps, to |Δσ| ≤ 1e-13 L_s


def sat(u: float) -> tuple[float, float]:
    """sat(u) and sat'(u): identity for |u| ≤ ½, then ½ + ½ tanh(2(|u| − ½)) with u's sign (C²)."""
    a = SAT_LINEAR
    if abs(u) <= a:
        return u, 1.0
    th = math.tanh((abs(u) - a) / (1.0 - a))
    return math.copysign(a + (1.0 - a) * th, u), 1.0 - th * th


def trail_rate(vx: float, wz: float, ax: float, az: float, kappa_max: float) -> tuple[float, float, float, float]:
    """(σ̇, σ̈, ω_f, ω̇_f): the trail's laying speed and yaw rate with their time derivatives.

    Only walking forward lays trail (σ̇ = vx for vx > 0, else 0): walking backwards module 2 would be
    pushed ahead of module 1 along a trail that is not there [A]; it then keeps its articulation.
    """
    if vx <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    b = kappa_max * vx
    u = wz / b
    s, ds = sat(u)
    b_d = kappa_max * ax
    u_d = (az - u * b_d) / b
    return vx, ax, b * s, b_d * s + b * ds * u_d


class Articulation(NamedTuple):
    """Module 2's yaw relative to module 1 and its rates."""

    beta: float
    beta_d: float
    beta_dd: float


def _rot2(psi: F64) -> F64:
    return np.stack([np.cos(psi), np.sin(psi)], axis=-1)


def _perp(u: F64) -> F64:
    return np.stack([-u[..., 1], u[..., 0]], axis=-1)


def _cross2(a: F64, b: F64) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


class Trail:
    """The trail laid by module 1's forward motion, and module 2 on it (module docstring).

    Args:
        L_s: CG ↔ spherical-joint distance [m].
        follow_radius: trail arcs of this radius or more are walked exactly (κ_max = 2/follow_radius) [m].
        behind: initial straight trail behind module 1 [m] (the offline planner's D7 extension).
    """

    def __init__(self, L_s: float, follow_radius: float, behind: float | None = None) -> None:
        if not (math.isfinite(follow_radius) and follow_radius > 0.0):
            msg = f'follow_radius: expected a finite number > 0 m, got {follow_radius!r}'
            raise ParameterError(msg)
        self.L_s = L_s
        self.kappa_max = 1.0 / (SAT_LINEAR * follow_radius)
        self.behind = 20.0 * L_s if behind is None else behind
        self.sigma: list[float] = [-self.behind, 0.0]
        self.psi: list[float] = [0.0, 0.0]
        self.kappa: list[float] = [0.0, 0.0]
        self.X: list[F64] = [np.array([-self.behind, 0.0]), np.zeros(2)]
        self._lag = 2.0 * L_s  # σ1 − σ2 of the last intersection (a first guess for the next)

    # --- the trail as a curve X(σ) --------------------------------------------------------------
    def _hermite(self, j: int, s: F64 | float) -> tuple[F64 | float, F64 | float]:
        """ψ(σ) and dψ/dσ on [σ_j, σ_j+1] (cubic Hermite in the samples' ψ and κ); of an array of σ
        or, in plain floats, of one."""
        s0, s1 = self.sigma[j], self.sigma[j + 1]
        L = s1 - s0
        t = (s - s0) / L
        p0, p1, m0, m1 = self.psi[j], self.psi[j + 1], self.kappa[j] * L, self.kappa[j + 1] * L
        h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
        d00, d10, d01, d11 = 6 * t**2 - 6 * t, 3 * t**2 - 4 * t + 1, -6 * t**2 + 6 * t, 3 * t**2 - 2 * t
        psi = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1
        kappa = (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / L
        return psi, kappa

    def _segment(self, s: float) -> int:
        j = bisect.bisect_right(self.sigma, s) - 1
        return min(max(j, 0), len(self.sigma) - 2)

    def position(self, s: float) -> F64:
        """X(σ) (2,) alone: what the intersection's bracketing needs (:meth:`point` without X', X'')."""
        if s < self.sigma[0]:
            return self.X[0] + (s - self.sigma[0]) * _rot2(np.array(self.psi[0]))
        j = self._segment(s)
        s0 = self.sigma[j]
        half = 0.5 * (s - s0)
        psi_n = np.asarray(self._hermite(j, s0 + half * (1.0 + _GL_X))[0])  # ψ at the Gauss–Legendre nodes
        X: F64 = self.X[j] + half * (_rot2(psi_n).T @ _GL_W)
        return X

    def point(self, s: float) -> tuple[F64, F64, F64]:
        """X(σ), X'(σ), X''(σ) (each (2,)), σ within the trail; straight beyond its first sample."""
        if s < self.sigma[0]:
            u = _rot2(np.array(self.psi[0]))
            return self.X[0] + (s - self.sigma[0]) * u, u, np.zeros(2)
        psi, kappa = self._hermite(self._segment(s), float(s))
        u = np.array([math.cos(psi), math.sin(psi)])
        return self.position(s), u, kappa * np.array([-u[1], u[0]])

    # --- laying the trail ---------------------------------------------------------------------
    def lay(self, sigma: float, psi: float, kappa: float) -> None:
        """Module 1 is at trail distance σ (never less than the last) with heading ψ and curvature κ."""
        if sigma < self.sigma[-1]:
            msg = f'trail: distance {sigma!r} m behind the last sample {self.sigma[-1]!r} m (the trail only grows)'
            raise ParameterError(msg)
        if sigma == self.sigma[-1]:
            self.psi[-1], self.kappa[-1] = psi, kappa
            return
        self.sigma.append(sigma)
        self.psi.append(psi)
        self.kappa.append(kappa)
        self.X.append(np.zeros(2))
        self.X[-1] = self.position(sigma)
        reach = self.behind + 4.0 * self.L_s  # forget the trail far behind (never reached again)
        while len(self.sigma) > 2 and self.sigma[1] < sigma - reach:
            for seq in (self.sigma, self.psi, self.kappa, self.X):
                del seq[0]

    # --- module 2 on the trail ------------------------------------------------------------------
    def articulation(self, sigma: float, psi: float, vx: float, ax: float,
                     w_f: float, w_f_d: float) -> Articulation:
        """β and its rates with module 1 at the trail's end (σ, ψ) laying it at (σ̇, σ̈, ω_f, ω̇_f) = (vx, ax, …).

        Raises:
            SingularityError: the trail touches the joint sphere tangentially at module 2.
            ParameterError: no intersection within the trail kept behind module 1.
        """
        L = self.L_s
        X1 = self.position(sigma)
        u1 = _rot2(np.array(psi))
        n1 = _perp(u1)
        Ps = X1 - L * u1
        Ps_d = vx * u1 - L * w_f * n1
        Ps_dd = ax * u1 + vx * w_f * n1 - L * (w_f_d * n1 - w_f * w_f * u1)
        s2 = self._intersect(sigma, Ps)
        X2, X2_d, X2_dd = self.point(s2)
        d = X2 - Ps
        den = float(d @ X2_d)
        if abs(den) <= 1e-9 * L:
            msg = f'module 2: the trail is tangent to the joint sphere at sigma={s2:.6g} m (articulation undefined)'
            raise SingularityError(msg)
        s2_d = float(d @ Ps_d) / den
        dd = X2_d * s2_d - Ps_d
        s2_dd = float(d @ Ps_dd - dd @ dd - (d @ X2_dd) * s2_d**2) / den
        ddd = X2_dd * s2_d**2 + X2_d * s2_dd - Ps_dd
        u2, u2_d, u2_dd = -d / L, -dd / L, -ddd / L
        theta2 = math.atan2(u2[1], u2[0])
        beta = math.remainder(theta2 - psi, 2.0 * math.pi)
        return Articulation(beta, _cross2(u2, u2_d) - w_f, _cross2(u2, u2_dd) - w_f_d)

    def _intersect(self, sigma: float, Ps: F64) -> float:
        """Largest σ2 < σ with ‖X(σ2) − P_s‖ = L_s.

        Bracketed like the offline planner (D6): f(σ) = ‖X(σ) − P_s‖ − L_s is < 0 just behind module 1
        and ≥ 0 at the first scan point behind it, in steps of L_s/16 from the last tick's root
        backwards (the root moves far less than a step per tick), checked from module 1 on when the
        root is not found there; then Newton steps from the last tick's root (the bracket's end
        nearest it), each kept inside the bracket, which narrows with every step's sign of f, until
        a step is below round-off (NEWTON_TOL L_s; at most NEWTON_STEPS: from ds the error squares
        every step). The root moves by about vx dt per tick, so two or three steps reach it
        (docs/decisions/live-driven-pace.md).
        """
        L = self.L_s
        ds = L / 16.0

        def f(s: float) -> float:
            return float(np.linalg.norm(self.position(s) - Ps)) - L

        guess = sigma - self._lag
        hi = min(guess + ds, sigma - 1e-9 * L)
        if not (hi < sigma and f(hi) < 0.0 and all(f(s) < 0.0 for s in np.linspace(hi, sigma, 4)[1:-1])):
            hi = sigma - 1e-9 * L  # the root is not near the last one: scan from module 1
        lo = hi
        for _ in range(int(4.0 * 16)):  # within 4 L_s of trail behind the start of the scan
            lo = hi - ds
            if f(lo) >= 0.0:
                break
            hi = lo
        else:
            msg = (f'module 2: no point of the trail within 4 L_s behind module 1 (sigma={sigma:.6g} m) lies on the '
                   f'joint sphere of radius L_s={L:g} m')
            raise ParameterError(msg)
        s = min(max(guess, lo), hi)
        for _ in range(NEWTON_STEPS):  # Newton on ‖d‖² = L², kept inside the bracket [lo, hi]
            X, X_d, _ = self.point(s)
            d = X - Ps
            g = float(d @ d - L * L)  # ≥ 0 outside the sphere (toward lo)
            lo, hi = (s, hi) if g >= 0.0 else (lo, s)
            step = min(max(s - 0.5 * g / float(d @ X_d), lo), hi) - s
            s += step
            if abs(step) <= NEWTON_TOL * L + 4.0 * math.ulp(s):  # round-off of σ itself on a long walk
                break
        self._lag = sigma - s
        return s


class Module2Motion(NamedTuple):
    """Module 2 at one instant (world axes) and the spherical joint."""

    x: F64  # (3,) CG [m]
    v: F64
    a: F64
    R: F64  # (3, 3) R_c2^0
    omega: F64
    alpha: F64
    p_s: F64  # (3,) spherical joint [m]


def module2_motion(m1: Module1Motion, art: Articulation, L_s: float) -> Module2Motion:
    """Module 2 = module 1's frame turned by β about its normal at the joint (module docstring)."""
    beta, bd, bdd = art
    A = Rz(beta)
    Sz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    A_d = A @ Sz * bd
    A_dd = A @ (Sz @ Sz * bd**2 + Sz * bdd)
    R2 = m1.R @ A
    R2_d = m1.R_d @ A + m1.R @ A_d
    R2_dd = m1.R_dd @ A + 2.0 * m1.R_d @ A_d + m1.R @ A_dd
    ex = np.array([1.0, 0.0, 0.0])
    p_s = m1.x - L_s * m1.R @ ex
    x = p_s - L_s * R2 @ ex
    v = m1.v - L_s * (m1.R_d + R2_d) @ ex
    a = m1.a - L_s * (m1.R_dd + R2_dd) @ ex
    return Module2Motion(x, v, a, R2, vee(R2_d @ R2.T), vee(R2_dd @ R2.T), p_s)

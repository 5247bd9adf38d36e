"""Module 1 driven by body velocities on the surface F = 0 (the online form of Silva Rico 2009,
§4.2.1: the module-1 curve is integrated from commands instead of being given).

The tracking point r lies on F = 0; module 1's frame is ``R_c1^0 = [e, l, n]`` with n = ∇F/‖∇F‖ the
surface normal at r (eq. 4.7, D5), e the unit heading in the tangent plane and l = n × e; its CG is
lifted by the body height h along n, ``x_c1 = r + h n`` (docs/decisions.md §5 D3). The command
(vx, vy, wz) is the velocity of r in (e, l) and the yaw rate about n:

    ṙ = vx e + vy l,     ė = wz l − (e·ṅ) n,     ṅ = Dn[ṙ]                       [D]

(the second term keeps e tangent: the heading is parallel-transported, turned only by wz). The
pair (r, e) is integrated with the classical Runge–Kutta method over each tick (a true recursion),
then r is projected back onto F = 0 and e onto its tangent plane. Velocities and accelerations
are the analytic time derivatives of the same expressions [D]:

    r̈ = ax e + ay l + vx ė + vy l̇,   n̈ = D²n[ṙ, ṙ] + Dn[r̈],   l̇ = ṅ × e + n × ė
    ë = αz l + wz l̇ − (ė·ṅ + e·n̈) n − (e·ṅ) ṅ,   l̈ = n̈ × e + 2 ṅ × ė + n × ë
    x = r + h n,  v = ṙ + h ṅ,  a = r̈ + h n̈;   Ω× = Ṙ Rᵀ,  α = vee(R̈ Rᵀ)

where Dn[u] and D²n[u, u] are the first and second directional derivatives of the unit normal,
taken by central differences of the surface's analytic gradient along u (exactly zero on a plane:
docs/decisions/octopod-planning-online-surface-walk.md gives the step sizes and their error).

# code     thesis / [D]   meaning                                             unit    shape
# r        r(γ(t))        tracking point on F = 0                              m       (3,)
# e, l, n  e_{1,1} …      module-1 axes x (heading), y (left), z (normal)      —       (3,)
# x, v, a  r_1, ṙ_1, r̈_1  module-1 CG and its derivatives                      m…      (3,)
# R        R_c1^0         [e, l, n]                                            —       (3, 3)
# omega    Ω_1            angular velocity, world axes                        rad/s   (3,)
# alpha    α_1            angular acceleration, world axes                     rad/s²  (3,)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.spatial import cross
from closed_chain_sim.core.types import F64

from .commands import ProfileState, VelocityProfile
from .surface import Surface

#: step of the first and second directional differences of the normal [m] (decision record)
D1_STEP = 1e-5
D2_STEP = 1e-4


class WalkState(NamedTuple):
    """The integrated state: tracking point r on F = 0 and unit tangent heading e (both (3,))."""

    r: F64
    e: F64


class Module1Motion(NamedTuple):
    """Module 1 at one instant (world axes)."""

    x: F64  # (3,) CG [m]
    v: F64  # (3,) [m/s]
    a: F64  # (3,) [m/s²]
    R: F64  # (3, 3) R_c1^0 = [e, l, n]
    R_d: F64  # (3, 3) Ṙ
    R_dd: F64  # (3, 3) R̈
    omega: F64  # (3,) [rad/s]
    alpha: F64  # (3,) [rad/s²]


def vee(M: F64) -> F64:
    """Axial vector of the skew part of M (..., 3, 3) → (..., 3)."""
    return 0.5 * np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0],
                           M[..., 1, 0] - M[..., 0, 1]], axis=-1)


class Ground:
    """The surface as the integrator uses it: unit normal, its directional derivatives, projection.

    A surface whose gradient is constant (a plane) has one normal everywhere: it is computed once,
    its derivatives are exactly zero and one Newton step projects exactly. Any other surface goes
    through its compiled gradient, with the derivatives of the normal by central differences.
    """

    def __init__(self, surface: Surface) -> None:
        self.surface = surface
        constant = all(not g.free_symbols for g in surface.grad_sym)
        self.flat: F64 | None = surface.normal(np.zeros(3)) if constant else None

    def normal(self, r: F64) -> F64:
        """Unit normal ∇F/‖∇F‖ at r (..., 3)."""
        if self.flat is not None:
            return np.broadcast_to(self.flat, np.shape(r)).copy()
        return self.surface.normal(r)

    def project(self, r: F64) -> F64:
        """r moved onto F = 0 along the gradient."""
        if self.flat is not None:
            return r - float(self.surface.value(r)) * self.flat / float(np.linalg.norm(self.surface.gradient(r)))
        return self.surface.project(r)

    def d1(self, r: F64, u: F64) -> F64:
        """Dn[u]: the rate of the unit normal at r moving with velocity u (central difference)."""
        speed = float(np.linalg.norm(u))
        if self.flat is not None or speed == 0.0:
            return np.zeros(3)
        step = (D1_STEP / speed) * u
        n = self.surface.normal(np.stack([r + step, r - step]))
        out: F64 = (n[0] - n[1]) * (speed / (2.0 * D1_STEP))
        return out

    def d2(self, r: F64, u: F64) -> F64:
        """D²n[u, u]: the second directional derivative of the unit normal along u (central difference)."""
        speed = float(np.linalg.norm(u))
        if self.flat is not None or speed == 0.0:
            return np.zeros(3)
        step = (D2_STEP / speed) * u
        n = self.surface.normal(np.stack([r + step, r, r - step]))
        out: F64 = (n[0] - 2.0 * n[1] + n[2]) * (speed / D2_STEP) ** 2
        return out


def start_state(ground: Ground, start: F64, heading: float) -> WalkState:
    """(r, e) at ``start`` projected onto F = 0, heading ``heading`` [rad] from the projected world x.

    Raises:
        ParameterError: the surface is vertical there (world x and y both along the normal).
    """
    surface = ground.surface
    r = ground.project(np.asarray(start, dtype=np.float64))
    n = ground.normal(r)
    x = np.array([1.0, 0.0, 0.0])
    ex = x - (x @ n) * n
    if np.linalg.norm(ex) < 1e-6:
        y = np.array([0.0, 1.0, 0.0])
        ex = cross(y, n)
    ex = ex / np.linalg.norm(ex)
    ey = cross(n, ex)
    e = np.cos(heading) * ex + np.sin(heading) * ey
    if not np.all(np.isfinite(e)):
        msg = f'start {np.asarray(start).tolist()}: no tangent heading on surface {surface.expression!r}'
        raise ParameterError(msg)
    return WalkState(r, e / np.linalg.norm(e))


def _rates(ground: Ground, r: F64, e: F64, v: F64) -> tuple[F64, F64]:
    n = ground.normal(r)
    r_d = v[0] * e + v[1] * cross(n, e)
    n_d = ground.d1(r, r_d)
    e_d = v[2] * cross(n, e) - (e @ n_d) * n
    return r_d, e_d


def step(ground: Ground, state: WalkState, profile: VelocityProfile, t0_ns: int, t1_ns: int) -> WalkState:
    """Integrate (r, e) from ``t0_ns`` to ``t1_ns`` (one Runge–Kutta step), then project onto F = 0."""
    if t1_ns == t0_ns:
        return state
    h = (t1_ns - t0_ns) * 1e-9
    t_mid = t0_ns + (t1_ns - t0_ns) // 2
    v0, vm, v1 = (profile.at(t).v for t in (t0_ns, t_mid, t1_ns))
    r, e = state
    k1 = _rates(ground, r, e, v0)
    k2 = _rates(ground, r + 0.5 * h * k1[0], e + 0.5 * h * k1[1], vm)
    k3 = _rates(ground, r + 0.5 * h * k2[0], e + 0.5 * h * k2[1], vm)
    k4 = _rates(ground, r + h * k3[0], e + h * k3[1], v1)
    r = r + (h / 6.0) * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
    e = e + (h / 6.0) * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
    r = ground.project(r)
    n = ground.normal(r)
    e = e - (e @ n) * n
    return WalkState(r, e / np.linalg.norm(e))


def module1_motion(ground: Ground, h: float, state: WalkState, prof: ProfileState) -> Module1Motion:
    """Module 1's CG, frame and their first two derivatives at ``state`` with the profile ``prof``."""
    r, e = state
    (vx, vy, wz), (ax, ay, az) = prof.v, prof.a
    n = ground.normal(r)
    l = cross(n, e)
    r_d = vx * e + vy * l
    n_d = ground.d1(r, r_d)
    e_d = wz * l - (e @ n_d) * n
    l_d = cross(n_d, e) + cross(n, e_d)
    r_dd = ax * e + ay * l + vx * e_d + vy * l_d
    n_dd = ground.d2(r, r_d) + ground.d1(r, r_dd)
    e_dd = az * l + wz * l_d - (e_d @ n_d + e @ n_dd) * n - (e @ n_d) * n_d
    l_dd = cross(n_dd, e) + 2.0 * cross(n_d, e_d) + cross(n, e_dd)
    R = np.stack([e, l, n], axis=-1)
    R_d = np.stack([e_d, l_d, n_d], axis=-1)
    R_dd = np.stack([e_dd, l_dd, n_dd], axis=-1)
    return Module1Motion(r + h * n, r_d + h * n_d, r_dd + h * n_dd, R, R_d, R_dd,
                         vee(R_d @ R.T), vee(R_dd @ R.T))

"""Timing laws s(t) along a cycle path under actuator limits: time-optimal and the thesis' quintic [D].

Along a path q(s) the Euler–Lagrange model of thesis (T4.149) (docs/decisions/diamond-dynamics-model.md) gives, with
q̇ = q' ṡ and q̈ = q' s̈ + q'' ṡ² (K q̇ is quadratic in q̇),

    τ(s) = a(s) s̈ + b(s) ṡ² + c(s),   a = ID(q, 0, q') − c,  b = ID(q, q', q'') − c,  c = ID(q, 0, 0),
    θ̇a = J24(q) q' ṡ                                                         (T4.142)

and the limits |τ2|, |τ4| ≤ τ_lim, |θ̇2|, |θ̇4| ≤ ω_max are linear in (s̈, ṡ²). Three laws
(decision record docs/decisions/diamond-timing-method.md):

* :func:`time_optimal` — TOPP-RA (Pham & Pham 2018, the ``toppra`` library): the fastest timing
  on a grid of the path, by reachability analysis (controllable sets, one small LP per stage);
* :func:`time_optimal_ni` — the independent check: the classical numerical-integration method
  (Bobrow, Dubowsky & Gibson 1985; Shin & McKay 1985) on the phase plane x = ṡ²: the maximum
  velocity curve by bisection per grid point, a forward pass at the largest
  admissible s̈, a backward pass at the smallest, the lower envelope of the three;
* :func:`quintic_timing` — the thesis' rest-to-rest quintic s = S (10τ³ − 15τ⁴ + 6τ⁵) (§5.2.1,
  docs/decisions/diamond-quintic-on-ellipse-angle.md), its duration the shortest that keeps the same limits (bisection).

A grid timing is exact between grid points as piecewise-constant s̈ (the discretisation both
methods share): :class:`GridTiming`. The limits hold at the grid points; :func:`dense_check`
evaluates τ and θ̇a between them, and :func:`time_optimal` shrinks the torque bound until the dense
check passes, so the timing never exceeds τ_lim along the path.

# code      meaning                                                     unit      shape
# s, sd, sdd  path position, speed, acceleration                        m, m/s, m/s²  (n,)
# x         ṡ²                                                          m²/s²     (n,)
# a, b, c   torque coefficients of s̈, ṡ², 1                              N·m·s²/m, N·m·s²/m², N·m  (n, 2)
# w         J24 q': joint rates per unit path speed                     rad/m     (n, 2)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.quintic import quintic_profile
from closed_chain_sim.core.types import F64

from .cycle import CyclePath, PathPoint
from .dynamics import inverse_dynamics
from .ik import ik_position
from .params import DiamondParams

__all__ = [
    'DenseCheck',
    'GridTiming',
    'Limits',
    'PathCoefficients',
    'QuinticTiming',
    'Timing',
    'dense_check',
    'path_coefficients',
    'quintic_timing',
    'time_optimal',
    'time_optimal_ni',
]

DEFAULT_GRID = 400  # stages of the TOPP-RA grid
DEFAULT_NI_GRID = 4000  # stages of the independent check's grid (finer: a different discretisation)
DENSE_DT = 2.5e-4  # [s] sampling of the dense check


@dataclass(frozen=True)
class Limits:
    """Actuator limits the timing keeps (decision record docs/decisions/diamond-torque-limit.md)."""

    tau_max: float  # |τ2|, |τ4| bound of the plant's actuators [N·m]
    omega_max: float  # |θ̇2|, |θ̇4| bound [rad/s]
    headroom: float = 0.1  # share of tau_max kept free for the feedback: the timing uses (1 − headroom) tau_max

    def __post_init__(self) -> None:
        """Validate (ParameterError names the field)."""
        for name in ('tau_max', 'omega_max'):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                msg = f'{name}: expected a finite number > 0, got {value!r}'
                raise ParameterError(msg)
        if not 0.0 <= self.headroom < 1.0:
            msg = f'headroom: expected in [0, 1), got {self.headroom!r}'
            raise ParameterError(msg)

    @property
    def tau_plan(self) -> float:
        """The torque bound of the timing, (1 − headroom) τ_max [N·m]."""
        return (1.0 - self.headroom) * self.tau_max


class PathCoefficients(NamedTuple):
    """The constraint coefficients at path positions s (see the module docstring)."""

    s: F64
    a: F64
    b: F64
    c: F64
    w: F64


class Timing(NamedTuple):
    """s, ṡ, s̈ at times t."""

    s: F64
    sd: F64
    sdd: F64


def _point(path: CyclePath, s: F64, back: bool) -> PathPoint:
    return path.at(s, back=back)


def path_coefficients(p: DiamondParams, path: CyclePath, s: F64, *, back: bool = False) -> PathCoefficients:
    """a, b, c of τ = a s̈ + b ṡ² + c and w = J24 q' at path positions s (n,) (batch model calls)."""
    pt = _point(path, s, back)
    zero = np.zeros_like(pt.q)
    c = inverse_dynamics(p, pt.q, zero, zero)
    a = inverse_dynamics(p, pt.q, zero, pt.dq) - c
    b = inverse_dynamics(p, pt.q, pt.dq, pt.ddq) - c
    w = np.einsum('...ij,...j->...i', ik_position(p, pt.q).J24, pt.dq)
    return PathCoefficients(np.asarray(s, dtype=np.float64), a, b, c, w)


@dataclass(frozen=True)
class GridTiming:
    """A timing given by ṡ at grid points s_i with constant s̈ on each stage (exact between them)."""

    s_grid: F64   # (n + 1,) [m]
    sd_grid: F64  # (n + 1,) [m/s], 0 at both ends (rest to rest)
    shrink: float = 1.0  # the factor on the planned bounds the grid was solved with (dense check, below)

    @property
    def _stage(self) -> tuple[F64, F64, F64]:
        ds = np.diff(self.s_grid)
        x = self.sd_grid**2
        u = np.diff(x) / (2.0 * ds)  # s̈ per stage
        dt = 2.0 * ds / (self.sd_grid[:-1] + self.sd_grid[1:])
        return u, dt, np.concatenate(([0.0], np.cumsum(dt)))

    @property
    def duration(self) -> float:
        """Time from rest to rest [s]."""
        return float(self._stage[2][-1])

    def at(self, t: F64 | float) -> Timing:
        """s, ṡ, s̈ at time(s) t ∈ [0, duration] (held at the ends outside)."""
        u, _, t_grid = self._stage
        t = np.clip(np.asarray(t, dtype=np.float64), 0.0, t_grid[-1])
        i = np.clip(np.searchsorted(t_grid, t, side='right') - 1, 0, len(u) - 1)
        tau = t - t_grid[i]
        sd = np.maximum(self.sd_grid[i] + u[i] * tau, 0.0)
        s = np.minimum(self.s_grid[i] + self.sd_grid[i] * tau + 0.5 * u[i] * tau**2, self.s_grid[-1])
        return Timing(s, sd, u[i])


@dataclass(frozen=True)
class QuinticTiming:
    """s = S · (10τ³ − 15τ⁴ + 6τ⁵), τ = t / T (thesis §5.2.1)."""

    length: float   # S [m]
    duration: float  # T [s]

    def at(self, t: F64 | float) -> Timing:
        """s, ṡ, s̈ at time(s) t."""
        prof = quintic_profile(t, self.duration, self.length)
        return Timing(prof.s, prof.sd, prof.sdd)


class DenseCheck(NamedTuple):
    """Peak |τ| and |θ̇a| of a timing on a dense time grid."""

    tau_peak: float  # [N·m]
    omega_peak: float  # [rad/s]
    t_tau_peak: float  # [s]


def dense_check(p: DiamondParams, path: CyclePath, timing: GridTiming | QuinticTiming, *, back: bool = False,
                dt: float = DENSE_DT) -> DenseCheck:
    """τ and θ̇a along the timed path every ``dt`` (batch inverse dynamics), their peaks."""
    t = np.arange(0.0, timing.duration + dt, dt)
    law = timing.at(t)
    pt = _point(path, law.s, back)
    qd = pt.dq * law.sd[:, None]
    qdd = pt.dq * law.sdd[:, None] + pt.ddq * (law.sd**2)[:, None]
    tau = inverse_dynamics(p, pt.q, qd, qdd)
    omega = np.einsum('...ij,...j->...i', ik_position(p, pt.q).J24, qd)
    k = int(np.argmax(np.abs(tau).max(axis=-1)))
    return DenseCheck(float(np.abs(tau).max()), float(np.abs(omega).max()), float(t[k]))


def _toppra_grid(p: DiamondParams, path: CyclePath, limits: Limits, shrink: float, back: bool,
                 n_grid: int) -> GridTiming:
    """TOPP-RA on ``n_grid`` stages with both bounds shrunk by the factor ``shrink`` ≤ 1."""
    tau_lim, omega_lim = shrink * limits.tau_plan, shrink * limits.omega_max
    knots = path.spline.x
    waypoints = path.spline(knots)
    if back:
        knots, waypoints = path.length - knots[::-1], waypoints[::-1]
    toppra_path = toppra.SplineInterpolator(knots, waypoints, bc_type=path.bc_type)

    def inv_dyn(q: F64, qd: F64, qdd: F64) -> F64:
        return inverse_dynamics(p, q, qd, qdd)

    def joint_rates_squared(q: F64, qd: F64, qdd: F64) -> F64:
        del qdd  # (J24 q̇)² = (J24 q') ² ṡ²: a pure ṡ² term of the second-order form
        rates: F64 = (ik_position(p, q).J24 @ qd) ** 2
        return rates

    # 'Interpolation': each stage keeps the bounds at both its ends (collocation only at its start
    # overshot τ by up to 13 % between grid points on the blended corners)
    scheme = toppra.constraint.DiscretizationType.Interpolation
    bounds = np.array([[-tau_lim, tau_lim]] * 2)
    torque = toppra.constraint.JointTorqueConstraint(inv_dyn, bounds, np.zeros(2), discretization_scheme=scheme)
    speed = toppra.constraint.SecondOrderConstraint(
        joint_rates_squared, lambda _q: np.eye(2), lambda _q: np.full(2, omega_lim**2), dof=2,
        discretization_scheme=scheme)
    grid = np.linspace(0.0, path.length, n_grid + 1)
    instance = toppra.algorithm.TOPPRA([torque, speed], toppra_path, gridpoints=grid)
    _, sd, _ = instance.compute_parameterization(0.0, 0.0)
    if sd is None or not np.all(np.isfinite(sd)):
        msg = (f'tau_max = {limits.tau_max:.6g} N m: the {"back" if back else "go"} path has no timing within '
               f'the limits (the static torque alone exceeds the bound somewhere)')
        raise ParameterError(msg)
    return GridTiming(grid, np.maximum(np.asarray(sd, dtype=np.float64), 0.0), shrink)


def _shrink_until_dense(p: DiamondParams, path: CyclePath, limits: Limits, back: bool,
                        solve: Callable[[float], GridTiming]) -> GridTiming:
    """Solve with the bounds shrunk by (1 − k · 0.25 %) until the dense check keeps the planned ones."""
    for k in range(40):
        timing = solve(1.0 - 0.0025 * k)
        check = dense_check(p, path, timing, back=back)
        if check.tau_peak <= limits.tau_plan and check.omega_peak <= limits.omega_max:
            return timing
    msg = f'no timing of the path keeps tau <= {limits.tau_plan:.6g} N m on the dense check'
    raise ParameterError(msg)


def time_optimal(p: DiamondParams, path: CyclePath, limits: Limits, *, back: bool = False,
                 n_grid: int = DEFAULT_GRID) -> GridTiming:
    """The time-optimal rest-to-rest timing of the go (or back) path under ``limits`` (TOPP-RA).

    Raises:
        ParameterError: the path admits no timing within the limits.
    """
    return _shrink_until_dense(p, path, limits, back,
                               lambda shrink: _toppra_grid(p, path, limits, shrink, back, n_grid))


def _u_bounds(coef: PathCoefficients, x: F64, tau_lim: float) -> tuple[F64, F64]:
    """The interval [lo, hi] of admissible s̈ at every grid point for x = ṡ² there (empty: lo > hi)."""
    rest = coef.b * x[:, None] + coef.c  # (n, 2)
    a = coef.a
    with np.errstate(divide='ignore', invalid='ignore'):
        first, second = (-tau_lim - rest) / a, (tau_lim - rest) / a  # the bounds' s̈, ordered by sign of a
    lo = np.where(a > 0.0, first, np.where(a < 0.0, second, -np.inf)).max(axis=-1)
    hi = np.where(a > 0.0, second, np.where(a < 0.0, first, np.inf)).min(axis=-1)
    infeasible = ((a == 0.0) & (np.abs(rest) > tau_lim)).any(axis=-1)
    return np.where(infeasible, np.inf, lo), np.where(infeasible, -np.inf, hi)


def _max_velocity_curve(coef: PathCoefficients, tau_lim: float, omega_max: float) -> F64:
    """max x = ṡ² at each grid point with an admissible s̈ (bisection: the admissible x form an interval
    [0, x*]), and under the speed bound x ≤ ω_max² / max_j w_j²."""
    n = len(coef.s)
    lo_x, hi_x = np.zeros(n), np.full(n, 1e4)
    for _ in range(80):
        mid = 0.5 * (lo_x + hi_x)
        lo_u, hi_u = _u_bounds(coef, mid, tau_lim)
        ok = lo_u <= hi_u
        lo_x, hi_x = np.where(ok, mid, lo_x), np.where(ok, hi_x, mid)
    w2 = np.max(coef.w**2, axis=-1)
    with np.errstate(divide='ignore'):
        return np.minimum(lo_x, np.where(w2 > 0.0, omega_max**2 / w2, np.inf))


def _row(coef: PathCoefficients, i: int) -> PathCoefficients:
    return PathCoefficients(*(v[i:i + 1] for v in coef))


def time_optimal_ni(p: DiamondParams, path: CyclePath, limits: Limits, *, back: bool = False,
                    n_grid: int = DEFAULT_NI_GRID, shrink: float = 1.0) -> GridTiming:
    """The independent check of :func:`time_optimal`: forward–backward integration on the phase plane.

    Args:
        shrink: the factor on the planned bounds (compare with a :class:`GridTiming` of
            :func:`time_optimal` at its ``shrink``).
    """
    bound = shrink * limits.tau_plan
    s = np.linspace(0.0, path.length, n_grid + 1)
    coef = path_coefficients(p, path, s, back=back)
    x_mvc = _max_velocity_curve(coef, bound, shrink * limits.omega_max)
    ds = np.diff(s)
    forward = np.zeros(len(s))
    for i in range(n_grid):  # accelerate as hard as admissible at i, under the maximum velocity curve
        hi = _u_bounds(_row(coef, i), forward[i:i + 1], bound)[1][0]
        forward[i + 1] = min(max(forward[i] + 2.0 * ds[i] * hi, 0.0), x_mvc[i + 1])
    backward = np.zeros(len(s))
    for i in range(n_grid - 1, -1, -1):  # brake as hard as admissible at i + 1, backwards from rest at S
        lo = _u_bounds(_row(coef, i + 1), backward[i + 1:i + 2], bound)[0][0]
        backward[i] = min(max(backward[i + 1] - 2.0 * ds[i] * lo, 0.0), x_mvc[i])
    x = np.minimum(forward, backward)
    x[0] = x[-1] = 0.0
    return GridTiming(s, np.sqrt(x), shrink)


def quintic_timing(p: DiamondParams, path: CyclePath, limits: Limits, *, back: bool = False) -> QuinticTiming:
    """The shortest quintic rest-to-rest timing whose dense check keeps ``limits`` (bisection on T).

    Raises:
        ParameterError: no duration up to 60 s keeps the limits (the static torque exceeds the bound).
    """

    def ok(T: float, dt: float) -> bool:
        check = dense_check(p, path, QuinticTiming(path.length, T), back=back, dt=dt)
        return check.tau_peak <= limits.tau_plan and check.omega_peak <= limits.omega_max

    lo, hi = 0.01, 60.0
    if not ok(hi, 1e-2):
        msg = f'tau_max = {limits.tau_max:.6g} N m: no quintic timing up to {hi:g} s keeps the limits'
        raise ParameterError(msg)
    while hi - lo > 1e-4 * hi:  # on a 1 ms grid, then confirmed (and lengthened if needed) on the dense one
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if ok(mid, 1e-3) else (mid, hi)
    while not ok(hi, DENSE_DT):
        hi *= 1.0 + 1e-4
    return QuinticTiming(path.length, hi)

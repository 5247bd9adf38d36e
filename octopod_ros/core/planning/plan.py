"""Whole-run motion plan of the octopod: body paths + gait, sampled on integer-ns ticks.

Silva Rico 2009, chapter IV; the [A] choices in docs/decisions/octopod-planning-*.md.

``plan_walk(WalkConfig(...)) -> Plan`` builds the thesis example by default: a 3 m straight line on
the plane z = 0 in 40 s (the thesis' example), sampled at 100 Hz [A]. Every array has time as the leading
axis and is ready for the batch IK ``leg_ik`` (module poses (N, 2, ·), feet (N, 8, 3)).

# code         meaning                                                    unit     shape
# t_ns, t      tick times k · dt_ns, t = t_ns · 1e-9                     ns, s    (N,)
# x, v, a      module CG position / velocity / acceleration              m…       (N, 2, 3)
# R            module → world rotations R_cj^0                            —        (N, 2, 3, 3)
# euler        module Euler angles (ψ, θ, φ), x–y′–z″ (eq. 2.8)            rad      (N, 2, 3)
# omega, alpha module angular velocity / acceleration, world axes         rad/s…   (N, 2, 3)
# feet_p/v/a   foot tips d0_i and derivatives                             m…       (N, 8, 3)
# stance       True = foot on the ground                                  —        (N, 8)
# progress     swing progress σ ∈ [0, 1] (0 in stance)                    —        (N, 8)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple, cast

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from ..params import OctopodParams, default_params
from .curve import Curve, line
from .gait import FootMotion, GaitParams, GaitSchedule, feet_motion, schedule
from .path import BodyMotion, BodyPath, BodyPathParams, build_body_path, check_motion_finite
from .surface import Surface, as_surface, plane
from .timing import BodyTiming


@dataclass(frozen=True, slots=True, kw_only=True)
class WalkConfig:
    """Inputs of :func:`plan_walk` (the thesis' surface, curve and time, plus [A] choices); validated on construction.

    Attributes:
        surface: a Surface or an expression string F(x, y, z) (e.g. ``'z - 0.05*sin(2*x)'``).
        curve: a Curve or three expression strings in ``gamma``.
        gamma0, gamma_f: parameter range of module 1.
        duration: t_f [s]; must be a whole number of ticks.
        rate_hz: sample rate [Hz]; dt_ns = round(1e9 / rate_hz) must divide the duration.
        robot: the robot description; the plan takes the body height h (``robot.body_height``) and
            the CG ↔ spherical-joint distance ``robot.L_s`` from it, so that the plan and the
            kinematics and dynamics of the same robot cannot disagree.
        gait: gait parameters.
        gamma_min: lowest γ where the curve is defined (None: unbounded).
        timing: the body's time law along its path (default: the thesis' quintic, Appendix B;
            :mod:`.timing`).
    """

    surface: Surface | str = field(default_factory=plane)
    curve: Curve | tuple[str, str, str] = field(default_factory=line)
    gamma0: float = 0.0
    gamma_f: float = 3.0
    duration: float = 40.0
    rate_hz: float = 100.0
    robot: OctopodParams = field(default_factory=default_params)
    gait: GaitParams = field(default_factory=GaitParams)
    gamma_min: float | None = None
    timing: BodyTiming = field(default_factory=BodyTiming)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'surface', as_surface(self.surface))
        if isinstance(self.curve, (tuple, list)):
            if len(self.curve) != 3 or not all(isinstance(c, str) for c in self.curve):
                msg = f'curve: expected three expression strings (x, y, z) in gamma, got {self.curve!r}'
                raise ParameterError(msg)
            object.__setattr__(self, 'curve', Curve(*self.curve))
        elif not isinstance(self.curve, Curve):
            msg = f'curve: expected a Curve or three strings, got {type(self.curve).__name__}'
            raise ParameterError(msg)
        if not isinstance(self.robot, OctopodParams):
            msg = f'robot: expected OctopodParams, got {type(self.robot).__name__}'
            raise ParameterError(msg)
        if not isinstance(self.gait, GaitParams):
            msg = f'gait: expected GaitParams, got {type(self.gait).__name__}'
            raise ParameterError(msg)
        if not isinstance(self.timing, BodyTiming):
            msg = f'timing: expected BodyTiming, got {type(self.timing).__name__}'
            raise ParameterError(msg)
        for key in ('duration', 'rate_hz'):
            value = getattr(self, key)
            number = not isinstance(value, bool) and isinstance(value, (int, float))
            if not (number and math.isfinite(value) and value > 0):
                msg = f'{key}: expected a finite number > 0, got {value!r}'
                raise ParameterError(msg)
        if self.duration_ns % self.dt_ns:
            msg = (f'duration {self.duration!r} s is not a whole number of ticks of '
                   f'{self.dt_ns} ns (rate_hz={self.rate_hz!r})')
            raise ParameterError(msg)

    @property
    def body_height(self) -> float:
        """h, the CG height above the surface along the normal [m] (from ``robot``)."""
        return self.robot.body_height

    @property
    def L_s(self) -> float:
        """CG ↔ spherical-joint distance [m] (from ``robot``)."""
        return self.robot.L_s

    @property
    def dt_ns(self) -> int:
        """Tick period [ns]."""
        return round(1e9 / self.rate_hz)

    @property
    def duration_ns(self) -> int:
        """t_f [ns]."""
        return round(self.duration * 1e9)

    def path_params(self) -> BodyPathParams:
        """The body-path part of the configuration."""
        return BodyPathParams(surface=cast(Surface, self.surface), curve=cast(Curve, self.curve),
                              gamma0=self.gamma0, gamma_f=self.gamma_f, duration=self.duration,
                              h=self.body_height, L_s=self.L_s, gamma_min=self.gamma_min)


class PlanSample(NamedTuple):
    """One tick of a :class:`Plan` (same fields, without the time axis)."""

    k: int
    t_ns: int
    t: float
    s: float
    x: F64  # (2, 3)
    v: F64
    a: F64
    R: F64  # (2, 3, 3)
    euler: F64  # (2, 3)
    euler_d: F64
    euler_dd: F64
    omega: F64
    alpha: F64
    feet_p: F64  # (8, 3)
    feet_v: F64
    feet_a: F64
    stance: NDArray[np.bool_]  # (8,)
    progress: F64  # (8,)
    phase: int


@dataclass(frozen=True, slots=True, eq=False)
class Plan:
    """Whole-run plan sampled at ticks k = 0..N−1, t_ns = k · dt_ns (all arrays read-only)."""

    config: WalkConfig
    path: BodyPath
    gait: GaitSchedule
    t_ns: NDArray[np.int64]  # (N,)
    t: F64  # (N,)
    s: F64  # (N,) module-1 arc length [m]
    s_d: F64  # (N,)
    s_dd: F64  # (N,)
    gamma: F64  # (N, 2)
    x: F64  # (N, 2, 3)
    v: F64
    a: F64
    R: F64  # (N, 2, 3, 3)
    euler: F64  # (N, 2, 3)
    euler_d: F64
    euler_dd: F64
    omega: F64
    alpha: F64
    p_s: F64  # (N, 3) spherical joint
    feet_p: F64  # (N, 8, 3)
    feet_v: F64
    feet_a: F64
    stance: NDArray[np.bool_]  # (N, 8)
    progress: F64  # (N, 8)
    phase: NDArray[np.int64]  # (N,)
    step: NDArray[np.int64]  # (N,)

    @property
    def n(self) -> int:
        """Number of ticks N."""
        return int(self.t_ns.shape[0])

    def at(self, k: int) -> PlanSample:
        """Tick k (0 ≤ k < N).

        Raises:
            ParameterError: k out of range.
        """
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k < self.n:
            msg = f'plan tick {k!r} out of range 0..{self.n - 1}'
            raise ParameterError(msg)
        k = int(k)
        return PlanSample(
            k=k, t_ns=int(self.t_ns[k]), t=float(self.t[k]), s=float(self.s[k]),
            x=self.x[k], v=self.v[k], a=self.a[k], R=self.R[k], euler=self.euler[k],
            euler_d=self.euler_d[k], euler_dd=self.euler_dd[k], omega=self.omega[k], alpha=self.alpha[k],
            feet_p=self.feet_p[k], feet_v=self.feet_v[k], feet_a=self.feet_a[k],
            stance=self.stance[k], progress=self.progress[k], phase=int(self.phase[k]))


@np.errstate(all='ignore')  # overflow and NaN are refused explicitly (check_motion_finite)
def plan_walk(config: WalkConfig | None = None) -> Plan:
    """Plan the whole walk: body paths of both modules (ch. IV) and feet (the gait) at every tick.

    Args:
        config: the walk (default: the thesis example, 3 m line on z = 0 in 40 s at 100 Hz).

    Returns:
        The :class:`Plan`.

    Raises:
        ParameterError: invalid configuration or geometry (see :func:`.path.build_body_path`), or
            a planned value that is not finite (docs/decisions/octopod-planning-bounded-expressions.md).
        SingularityError: module 2 tangent to the joint sphere, or module pitch ±90° (Euler singularity).
    """
    cfg = WalkConfig() if config is None else config
    path = build_body_path(cfg.path_params())
    n = cfg.duration_ns // cfg.dt_ns + 1
    t_ns = np.arange(n, dtype=np.int64) * np.int64(cfg.dt_ns)
    t = t_ns.astype(np.float64) * 1e-9
    if cfg.timing.law == 'quintic':
        body: BodyMotion = path.motion(t)  # the thesis' quintic (Appendix B)
    else:
        q = cfg.timing.profile(t, cfg.duration, path.S)
        body = path.motion_at_arc(q.s, q.sd, q.sdd, t=t)
    sched = schedule(path, cfg.gait)
    feet: FootMotion = feet_motion(sched, cfg.gait, body.s, body.s_d, body.s_dd)
    check_motion_finite(f'curve {path.params.curve.name} on surface {path.params.surface.expression!r}',
                        {'foot position': feet.p, 'foot velocity': feet.v, 'foot acceleration': feet.a},
                        body.gamma[:, 0], t)
    arrays: dict[str, NDArray[Any]] = {
        't_ns': t_ns, 't': t, 's': body.s, 's_d': body.s_d, 's_dd': body.s_dd, 'gamma': body.gamma,
        'x': body.x, 'v': body.v, 'a': body.a, 'R': body.R, 'euler': body.euler, 'euler_d': body.euler_d,
        'euler_dd': body.euler_dd, 'omega': body.omega, 'alpha': body.alpha, 'p_s': body.p_s,
        'feet_p': feet.p, 'feet_v': feet.v, 'feet_a': feet.a, 'stance': feet.stance,
        'progress': feet.progress, 'phase': feet.phase, 'step': feet.step}
    for arr in arrays.values():
        arr.setflags(write=False)
    return Plan(config=cfg, path=path, gait=sched, **arrays)

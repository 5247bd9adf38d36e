"""The online planner: body velocity commands → both modules and the eight feet, tick by tick
(Silva Rico 2009, ch. IV with the module-1 curve integrated online; docs/live.md).

Per tick k (t_k = k · dt_ns) the planner

1. applies the commands stamped in [t_{k−1}, t_k), each at its own stamp, in stamp order
   (:mod:`.commands`: clamped or refused with a diagnostic, then a jerk-limited profile from the
   body's velocity and acceleration at that stamp), so tick k is a function of the commands
   stamped before t_k and a command moves the planned acceleration by the first tick after it
   (half-open: a command stamped at a tick already planned, as a live one is, and the same
   command replayed from a recording are applied at the same tick);
2. integrates module 1 on F = 0 (:mod:`.surface_walk`) and the trail heading up to t_k;
3. places module 2 by the sphere–curve rule on the trail walked so far (:mod:`.trail`);
4. runs the online wave gait (:mod:`.online_gait`), its footholds from the module poses
   predicted by the current command.

A command stamped before the last planned tick cannot change the past: it takes effect at that
tick (its *effective* stamp, reported; a recording of effective stamps replays to the same plan).
The planner is a recursion over ticks; :func:`plan_online` is its batch form over a command
stream (arrays with the time axis first, ready for the batch IK and dynamics like a
:class:`.plan.Plan`).

# code         meaning                                                   unit     shape
# t_ns         tick times k · dt_ns                                       ns       (N,)
# s, s_d, s_dd forward distance of module 1 and its derivatives           m…       (N,)
# x, v, a      module CG position / velocity / acceleration              m…       (N, 2, 3)
# R            module → world rotations R_cj^0                            —        (N, 2, 3, 3)
# omega, alpha module angular velocity / acceleration, world axes         rad/s…   (N, 2, 3)
# beta         articulation: module 2's yaw relative to module 1         rad      (N,)
# twist        the profile's (vx, vy, wz) (what the body does)            m/s…     (N, 3)
# target       the command in force (clamped)                             m/s…     (N, 3)
# feet_p/v/a   foot tips and derivatives                                  m…       (N, 8, 3)
# stance       True = foot on the ground                                  —        (N, 8)
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, NamedTuple, cast

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.spatial import cross
from closed_chain_sim.core.types import F64

from ..kinematics.frames import Rz
from ..params import LEG_MODULE, OctopodParams, default_params
from . import surface_walk
from .commands import BodyCommand, CommandLimits, VelocityProfile, check_command
from .online_gait import FeetSample, OnlineGait, OnlineGaitParams, footholds_at
from .surface import Surface, as_surface, plane
from .trail import Trail, module2_motion, trail_rate

_GL4_X, _GL4_W = np.polynomial.legendre.leggauss(4)
#: Runge–Kutta step of the pose prediction for footholds [ns] (decision record: its error)
PREDICT_STEP_NS = 100_000_000


@dataclass(frozen=True, slots=True, kw_only=True)
class OnlineConfig:
    """Inputs of the online planner; validated on construction.

    Attributes:
        surface: a Surface or an expression F(x, y, z) (default the plane z = 0).
        robot: the robot description (body height h, L_s).
        gait: the online gait (table, swing, footholds, phase bounds).
        limits: speed, acceleration and jerk limits of the command profile.
        rate_hz: tick rate [Hz].
        start: module 1's tracking point at t = 0 (projected onto the surface) [m].
        heading: module 1's heading at t = 0, from the world x axis projected on the surface [rad].
        follow_radius: trail arcs of this radius or more are followed exactly by module 2 [m].
        command_timeout: a target other than zero falls back to zero this long after the last
            command's stamp [s] (a teleop pad that stops sending stops the robot); None: held.
    """

    surface: Surface | str = field(default_factory=plane)
    robot: OctopodParams = field(default_factory=default_params)
    gait: OnlineGaitParams = field(default_factory=OnlineGaitParams)
    limits: CommandLimits = field(default_factory=CommandLimits)
    rate_hz: float = 100.0
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    heading: float = 0.0
    follow_radius: float = 0.7
    command_timeout: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, 'surface', as_surface(self.surface))
        for key, kind in (('robot', OctopodParams), ('gait', OnlineGaitParams), ('limits', CommandLimits)):
            if not isinstance(getattr(self, key), kind):
                msg = f'{key}: expected {kind.__name__}, got {type(getattr(self, key)).__name__}'
                raise ParameterError(msg)
        for key in ('rate_hz', 'heading', 'follow_radius'):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                msg = f'{key}: expected a finite number, got {value!r}'
                raise ParameterError(msg)
        if not self.rate_hz > 0.0 or not self.follow_radius > 0.0:
            msg = f'rate_hz and follow_radius: expected > 0, got {self.rate_hz!r}, {self.follow_radius!r}'
            raise ParameterError(msg)
        timeout = self.command_timeout
        if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float))
                                    or not math.isfinite(timeout) or timeout <= 0.0):
            msg = f'command_timeout: expected None or a finite number > 0 s, got {timeout!r}'
            raise ParameterError(msg)
        if len(self.start) != 3 or not all(math.isfinite(float(c)) for c in self.start):
            msg = f'start: expected three finite coordinates, got {self.start!r}'
            raise ParameterError(msg)

    @property
    def dt_ns(self) -> int:
        """Tick period [ns]."""
        return round(1e9 / self.rate_hz)


class OnlineSample(NamedTuple):
    """One tick of the online plan (the fields of :class:`.plan.PlanSample` it shares mean the same)."""

    k: int
    t_ns: int
    s: float  # forward distance of module 1 [m]
    s_d: float
    s_dd: float
    x: F64  # (2, 3)
    v: F64
    a: F64
    R: F64  # (2, 3, 3)
    omega: F64
    alpha: F64
    p_s: F64  # (3,)
    beta: float
    twist: F64  # (3,) the profile's (vx, vy, wz)
    target: F64  # (3,) the command in force
    feet_p: F64  # (8, 3)
    feet_v: F64
    feet_a: F64
    stance: NDArray[np.bool_]  # (8,)
    progress: F64  # (8,)
    phase: int
    step: int
    diagnostics: tuple[str, ...]  # what the commands applied in this tick's interval said
    effective_stamps: tuple[int, ...]  # [ns] when each of those took effect
    commands: tuple[BodyCommand, ...]  # those commands as given, stamped at their effective stamps


class _Pending(NamedTuple):
    stamp_ns: int  # effective
    seq: int
    cmd: BodyCommand


class OnlinePlanner:
    """The online planner's state (module docstring): ``submit`` commands, ``step`` ticks."""

    def __init__(self, config: OnlineConfig | None = None) -> None:
        self.config = cfg = OnlineConfig() if config is None else config
        self.surface = cast(Surface, cfg.surface)
        self.ground = surface_walk.Ground(self.surface)
        self.h, self.L_s = cfg.robot.body_height, cfg.robot.L_s
        self.dt_ns = cfg.dt_ns
        self.profile = VelocityProfile(cfg.limits)
        self.walk = surface_walk.start_state(self.ground, np.asarray(cfg.start, dtype=np.float64), cfg.heading)
        self.trail = Trail(self.L_s, cfg.follow_radius)
        self.sigma = 0.0  # trail distance: forward distance walked forwards [m]
        self.psi_f = 0.0
        self.kappa = 0.0
        self.k = 0
        self._t_last: int | None = None  # last planned tick [ns]
        self._pending: list[_Pending] = []
        self._seq = 0
        self._target = np.zeros(3)
        self._last_command_ns: int | None = None
        self._timeout_ns = None if cfg.command_timeout is None else round(cfg.command_timeout * 1e9)
        self._footholds = np.asarray(cfg.gait.gait.footholds, dtype=np.float64)
        m1 = surface_walk.module1_motion(self.ground, self.h, self.walk, self.profile.at(0))
        m2 = module2_motion(m1, self.trail.articulation(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), self.L_s)
        feet = footholds_at(self._footholds, np.stack([m1.x, m2.x]), np.stack([m1.R, m2.R]), self.surface)
        self.gait = OnlineGait(cfg.gait, self.surface, feet, self.dt_ns)
        # nominal footholds in module 1's frame with the body straight (module 2 at −2 L_s)
        lead = np.where(np.asarray(LEG_MODULE)[:, None] == 1, np.array([-2.0 * self.L_s, 0.0, 0.0]), 0.0)
        self._arms = self._footholds + lead

    @property
    def next_tick_ns(self) -> int:
        """Time of the tick the next :meth:`step` plans [ns]."""
        return self.k * self.dt_ns

    def submit(self, cmd: BodyCommand) -> int:
        """Queue a command; returns its effective stamp [ns] (≥ the last planned tick)."""
        stamp = int(cmd.stamp_ns)
        if self._t_last is not None and stamp < self._t_last:
            stamp = self._t_last
        elif stamp < 0:
            stamp = 0
        bisect.insort(self._pending, _Pending(stamp, self._seq, cmd))
        self._seq += 1
        return stamp

    # --- one tick ------------------------------------------------------------------------------
    def _advance(self, t0: int, t1: int) -> None:
        """Integrate module 1 and the trail heading over [t0, t1] (one profile segment)."""
        if t1 <= t0:
            return
        self.walk = surface_walk.step(self.ground, self.walk, self.profile, t0, t1)
        half = 0.5 * (t1 - t0)
        rates = np.array([trail_rate(st.v[0], st.v[2], st.a[0], st.a[2], self.trail.kappa_max)
                          for st in (self.profile.at(t0 + round(half * (1.0 + xg))) for xg in _GL4_X)])
        self.sigma += half * 1e-9 * float(_GL4_W @ rates[:, 0])
        self.psi_f += half * 1e-9 * float(_GL4_W @ rates[:, 2])

    def step(self) -> OnlineSample:
        """Plan the next tick (module docstring, steps 1–4).

        Raises:
            SingularityError, ParameterError: module 2 cannot be placed on the trail (named).
        """
        t = self.next_tick_ns
        t_prev = t if self._t_last is None else self._t_last
        diags: list[str] = []
        applied: list[int] = []
        given: list[BodyCommand] = []
        while self._pending and self._pending[0].stamp_ns < t:
            stamp, _, cmd = self._pending.pop(0)
            t_prev = self._time_out(stamp, t_prev, diags)
            self._advance(t_prev, stamp)
            t_prev = max(t_prev, stamp)
            check = check_command(cmd, self.config.limits, self._target)
            if stamp != cmd.stamp_ns:
                diags.append(f'command stamped {cmd.stamp_ns} ns arrived late: takes effect at {stamp} ns')
            if check.diagnostic:
                diags.append(check.diagnostic)
            if check.accepted:
                self._target = self._within_gait(check.target, stamp, diags)
                self.profile.set_target(stamp, self._target)
                self._last_command_ns = stamp
            applied.append(stamp)
            given.append(cmd._replace(stamp_ns=stamp))
        t_prev = self._time_out(t, t_prev, diags)
        self._advance(t_prev, t)
        self.profile.forget_before(t)
        prof = self.profile.at(t)
        vx, wz, ax, az = prof.v[0], prof.v[2], prof.a[0], prof.a[2]
        s_d, s_dd, w_f, w_f_d = trail_rate(vx, wz, ax, az, self.trail.kappa_max)
        if s_d > 0.0:
            self.kappa = w_f / s_d
        self.trail.lay(self.sigma, self.psi_f, self.kappa)
        m1 = surface_walk.module1_motion(self.ground, self.h, self.walk, prof)
        art = self.trail.articulation(self.sigma, self.psi_f, s_d, s_dd, w_f, w_f_d)
        m2 = module2_motion(m1, art, self.L_s)
        x, R = np.stack([m1.x, m2.x]), np.stack([m1.R, m2.R])
        moving = not self.profile.at_rest_from(t)
        speed = self._foot_speed(x, R, m1.R, prof.v) if moving else 0.0
        self.gait.update(t, moving, speed, lambda t_c: self._predict(t, t_c, art.beta))
        feet: FeetSample = self.gait.sample(t)
        sample = OnlineSample(
            k=self.k, t_ns=t, s=float(prof.p[0]), s_d=float(vx), s_dd=float(ax), x=x,
            v=np.stack([m1.v, m2.v]), a=np.stack([m1.a, m2.a]), R=R, omega=np.stack([m1.omega, m2.omega]),
            alpha=np.stack([m1.alpha, m2.alpha]), p_s=m2.p_s, beta=art.beta, twist=prof.v.copy(),
            target=self._target.copy(), feet_p=feet.p, feet_v=feet.v, feet_a=feet.a, stance=feet.stance,
            progress=feet.progress, phase=feet.phase, step=feet.step, diagnostics=tuple(diags),
            effective_stamps=tuple(applied), commands=tuple(given))
        self._t_last = t
        self.k += 1
        return sample

    def _time_out(self, until: int, t_prev: int, diags: list[str]) -> int:
        """Zero the target at (last accepted command + timeout) if that is ≤ ``until``; returns the
        time integrated to."""
        if self._timeout_ns is None or self._last_command_ns is None or not np.any(self._target):
            return t_prev
        due = self._last_command_ns + self._timeout_ns
        if due > until:
            return t_prev
        due = max(due, t_prev)
        self._advance(t_prev, due)
        diags.append(f'no command for {self._timeout_ns} ns after {self._last_command_ns} ns: target set to zero '
                     f'at {due} ns (command_timeout)')
        self._target = np.zeros(3)
        self.profile.set_target(due, self._target)
        self._last_command_ns = None
        return due

    def _within_gait(self, target: F64, stamp: int, diags: list[str]) -> F64:
        """Scale a twist down so that no nominal foot moves faster than the gait can step [A].

        The arms are the nominal footholds from module 1's CG with the body straight; a foot
        faster than Δ / phase_min would travel more than Δ per phase (docs/decisions/
        octopod-planning-online-gait.md).
        """
        vx, vy, wz = target
        speed = float(np.max(np.hypot(vx - wz * self._arms[:, 1], vy + wz * self._arms[:, 0])))
        limit = self.gait.foot_speed_limit()
        if speed <= limit:
            return target
        scaled: F64 = target * (limit / speed)
        diags.append(f'command at {stamp} ns scaled by {limit / speed:.4g} to {np.round(scaled, 6).tolist()}: its '
                     f'fastest foot would move at {speed:.4g} m/s, the gait steps up to {limit:.4g} m/s '
                     f'(stride / P / phase_min)')
        return scaled

    def _foot_speed(self, x: F64, R: F64, R1: F64, v: F64) -> float:
        """Fastest nominal foot of the current and the commanded twist, as a rigid body [m/s]."""
        feet = x[np.asarray(LEG_MODULE)] + np.einsum('lij,lj->li', R[np.asarray(LEG_MODULE)], self._footholds)
        n = R1[:, 2]
        arm = feet - x[0]
        best = 0.0
        for vx, vy, wz in (v, self._target):
            lin = R1 @ np.array([vx, vy, 0.0])
            best = max(best, float(np.max(np.linalg.norm(lin + wz * cross(n, arm), axis=-1))))
        return best

    def _predict(self, t: int, t_c: int, beta: float) -> tuple[F64, F64]:
        """Both module poses at ``t_c`` under the current command (module 2 at today's articulation)."""
        state = self.walk
        tk = t
        while tk < t_c:  # steps of PREDICT_STEP_NS: a foothold needs millimetres, not round-off
            t_next = min(tk + PREDICT_STEP_NS, t_c)
            state = surface_walk.step(self.ground, state, self.profile, tk, t_next)
            tk = t_next
        m1 = surface_walk.module1_motion(self.ground, self.h, state, self.profile.at(t_c))
        R2 = m1.R @ Rz(beta)
        ex = np.array([1.0, 0.0, 0.0])
        x2 = m1.x - self.L_s * (m1.R @ ex + R2 @ ex)
        return np.stack([m1.x, x2]), np.stack([m1.R, R2])


@dataclass(frozen=True, slots=True, eq=False)
class OnlinePlan:
    """An online plan over ticks 0..N−1 (the fields of :class:`.plan.Plan` it shares mean the same)."""

    config: OnlineConfig
    t_ns: NDArray[np.int64]
    t: F64
    s: F64
    s_d: F64
    s_dd: F64
    x: F64
    v: F64
    a: F64
    R: F64
    omega: F64
    alpha: F64
    p_s: F64
    beta: F64
    twist: F64
    target: F64
    feet_p: F64
    feet_v: F64
    feet_a: F64
    stance: NDArray[np.bool_]
    progress: F64
    phase: NDArray[np.int64]
    step: NDArray[np.int64]
    diagnostics: tuple[tuple[int, str], ...]  # (tick time [ns], message)
    effective_stamps: NDArray[np.int64]  # of every applied command, in order

    @property
    def n(self) -> int:
        """Number of ticks N."""
        return int(self.t_ns.shape[0])


_ARRAYS = ('s', 's_d', 's_dd', 'x', 'v', 'a', 'R', 'omega', 'alpha', 'p_s', 'beta', 'twist', 'target',
           'feet_p', 'feet_v', 'feet_a', 'stance', 'progress', 'phase', 'step')


def plan_online(config: OnlineConfig | None, commands: Iterable[BodyCommand], n_ticks: int) -> OnlinePlan:
    """Run the online planner over ticks 0..n_ticks−1 with a command stream (its batch form).

    Raises:
        ParameterError: n_ticks < 1; the errors of :meth:`OnlinePlanner.step`.
    """
    if isinstance(n_ticks, bool) or not isinstance(n_ticks, int) or n_ticks < 1:
        msg = f'n_ticks: expected an integer >= 1, got {n_ticks!r}'
        raise ParameterError(msg)
    planner = OnlinePlanner(config)
    for cmd in commands:
        planner.submit(cmd)
    samples = [planner.step() for _ in range(n_ticks)]
    arrays: dict[str, Any] = {name: np.stack([np.asarray(getattr(s, name)) for s in samples]) for name in _ARRAYS}
    t_ns = np.array([s.t_ns for s in samples], dtype=np.int64)
    arrays['phase'] = arrays['phase'].astype(np.int64)
    arrays['step'] = arrays['step'].astype(np.int64)
    for value in arrays.values():
        value.setflags(write=False)
    return OnlinePlan(config=planner.config, t_ns=t_ns, t=t_ns.astype(np.float64) * 1e-9,
                      diagnostics=tuple((s.t_ns, d) for s in samples for d in s.diagnostics),
                      effective_stamps=np.array([e for s in samples for e in s.effective_stamps], dtype=np.int64),
                      **arrays)

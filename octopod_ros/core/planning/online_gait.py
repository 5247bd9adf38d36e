"""The online wave gait: phases started tick by tick, footholds from the planned horizon
(Silva Rico 2009, §2.2.1 and the conclusions; the offline gait's choices D8–D11 kept, its
arc-length scheduling D9 replaced: docs/decisions/octopod-planning-online-gait.md).

The contact table, swing height h_sw, swing-plane tilt β and nominal footholds are the offline
gait's (:class:`.gait.GaitParams`): phase k lifts the legs whose row of the table is False in
column k mod P, "six of the eight legs on the ground, three of the four of each module". Online
the body's future is known only as far as the current command, so each phase is decided when it
starts, at a tick t_a:

* its duration T = clip(Δ / v_feet, phase_min, phase_max), rounded up to whole ticks, with
  Δ = stride / P the offline planner's body travel per phase and v_feet the fastest nominal foot
  speed of the current and the commanded twist [A] (the offline rule "Δ of travel per phase"
  with time instead of arc length, so that a turn on the spot steps too, and bounded so that a
  swing always ends);
* each lifted foot lands at its nominal foothold (module frame, projected onto F = 0) for the
  module poses *predicted* half a stance after touchdown, t_b + (P − 1) T / 2 (the offline
  centred stance, D9) — the planned horizon;
* the swing is the offline parabola ``p = p_a + σ (p_b − p_a) + 4 h_sw σ(1−σ) m̂`` with
  ``m̂ = cos β n̂ + sin β unit(ĉ × n̂)`` (D11), σ the rest-to-rest quintic in (t − t_a)/T, so the foot
  leaves and lands at rest however the body moves;
* when the body is at rest and commanded to rest at the end of a phase, no phase starts: all
  eight feet stay down until a command moves the body;
* a walk from rest begins the cycle where its swings are shortest [A]: the feet stand wherever
  the last steps left them (up to 1.5 Δ off their nominal footholds, in the direction of the last
  motion), and the leg that steps last waits P − 1 phases, Δ of travel each, so the cycle begins
  at the column k0 of the table that minimises max_i (|p_b,i − p_i| + j_i(k0) Δ), j_i(k0) the
  phases leg i waits from k0 (the natural next column on a tie): a crab after a turn does not
  leave a trailing foot out of reach.

# code       thesis / [A]   meaning                                         unit   shape
# feet       d0_i           foot tips (footholds of the stance feet)          m      (8, 3)
# p, v, a    d0_i, ḋ0, d̈0   foot tip position / velocity / acceleration     m…     (8, 3)
# sigma      σ (D11)        swing progress                                   —      (8,)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.quintic import quintic_profile
from closed_chain_sim.core.spatial import cross
from closed_chain_sim.core.types import F64

from ..params import LEG_MODULE, N_LEGS
from .gait import GaitParams
from .surface import Surface

#: (x (2, 3), R (2, 3, 3)) of both modules predicted at a time [ns]
PosePredictor = Callable[[int], tuple[F64, F64]]


@dataclass(frozen=True, slots=True, kw_only=True)
class OnlineGaitParams:
    """The online gait: the offline gait's table, swing and footholds, and phase-duration bounds.

    Attributes:
        gait: contact table, stride (Δ = stride / P per phase), h_sw, beta, footholds (D8–D11).
        phase_min, phase_max: bounds of a phase's duration [s]; 0.18 s is the thesis walk's shortest
            phase (Δ = 0.025 m at its peak speed 0.14 m/s), so the swings ask no more than its own.
    """

    gait: GaitParams = field(default_factory=GaitParams)
    phase_min: float = 0.18
    phase_max: float = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.gait, GaitParams):
            msg = f'gait: expected GaitParams, got {type(self.gait).__name__}'
            raise ParameterError(msg)
        lo, hi = self.phase_min, self.phase_max
        if not (isinstance(lo, (int, float)) and isinstance(hi, (int, float)) and math.isfinite(lo)
                and math.isfinite(hi) and 0.0 < lo <= hi):
            msg = f'phase_min, phase_max: expected 0 < phase_min <= phase_max (s), got {lo!r}, {hi!r}'
            raise ParameterError(msg)


class FeetSample(NamedTuple):
    """The feet at one tick."""

    p: F64  # (8, 3) [m]
    v: F64  # (8, 3) [m/s]
    a: F64  # (8, 3) [m/s²]
    stance: NDArray[np.bool_]  # (8,)
    progress: F64  # (8,) σ (0 in stance)
    phase: int  # global phase index (of the phase in progress, or the next one when standing)
    step: int  # phase // P


@dataclass(slots=True)
class _Swing:
    legs: tuple[int, ...]
    t_a_ns: int
    t_b_ns: int
    p_a: F64  # (8, 3) (rows of the swinging legs used)
    p_b: F64
    m: F64


def footholds_at(footholds: F64, x: F64, R: F64, surface: Surface) -> F64:
    """Nominal footholds for module poses x (2, 3), R (2, 3, 3): project(x_j + R_j f_i) → (8, 3) (D10)."""
    j = np.asarray(LEG_MODULE)
    raw = x[j] + np.einsum('lij,lj->li', R[j], footholds)
    return surface.project(raw)


def apex_direction(surface: Surface, p_a: F64, p_b: F64, beta: float) -> F64:
    """m̂ = cos β n̂ + sin β unit(ĉ × n̂) for one swing, n̂ the normal at the chord midpoint (D11)."""
    n = surface.normal(0.5 * (p_a + p_b))
    chord = p_b - p_a
    side = cross(chord, n)
    size = float(np.linalg.norm(side))
    side = side / size if size > 1e-12 else np.zeros(3)  # no chord (a turn in place of a foot): straight up
    return math.cos(beta) * n + math.sin(beta) * side


class OnlineGait:
    """The gait state over the ticks (module docstring): ``update`` then ``sample`` each tick.

    Args:
        params: the gait.
        surface: ground F = 0.
        feet: (8, 3) initial footholds (on the surface).
        dt_ns: tick period [ns] (phase durations are whole ticks).
    """

    def __init__(self, params: OnlineGaitParams, surface: Surface, feet: F64, dt_ns: int) -> None:
        self.params = params
        self.surface = surface
        self.dt_ns = dt_ns
        self.feet = np.array(feet, dtype=np.float64)
        self.table = params.gait.table
        self.P = params.gait.n_phases
        self.delta = params.gait.stride / self.P
        self.count = 0  # phases started
        self.swing: _Swing | None = None
        self.resting = True  # no phase since the last rest (the next phase begins a walk from rest)
        # column of the table in which each leg's swing begins (a swing column after a stance one)
        table = np.asarray(self.table, dtype=bool)
        self.swing_column = np.argmax(~table & np.roll(table, 1, axis=1), axis=1)

    def foot_speed_limit(self) -> float:
        """The fastest foot speed at which a phase still lasts Δ of travel: Δ / phase_min [m/s]."""
        return self.delta / self.params.phase_min

    @property
    def standing(self) -> bool:
        """True when no phase is in progress (every foot down)."""
        return self.swing is None

    def phase_duration_ns(self, foot_speed: float) -> int:
        """T = clip(Δ / v_feet, phase_min, phase_max) rounded up to whole ticks [ns]."""
        lo, hi = self.params.phase_min, self.params.phase_max
        T = hi if foot_speed <= 0.0 else min(max(self.delta / foot_speed, lo), hi)
        return max(1, math.ceil(T * 1e9 / self.dt_ns - 1e-9)) * self.dt_ns

    def update(self, t_ns: int, moving: bool, foot_speed: float, predict: PosePredictor) -> None:
        """End the phase that ends at ``t_ns``; start the next one if the body moves (module docstring)."""
        if self.swing is not None and t_ns >= self.swing.t_b_ns:
            for i in self.swing.legs:
                self.feet[i] = self.swing.p_b[i]
            self.swing = None
        if self.swing is not None:
            return
        if not moving:
            self.resting = True
            return
        T_ns = self.phase_duration_ns(foot_speed)
        t_b = t_ns + T_ns
        x, R = predict(t_b + (self.P - 1) * T_ns // 2)
        target = footholds_at(np.asarray(self.params.gait.footholds, dtype=np.float64), x, R, self.surface)
        if self.resting:
            self.count += (self.first_column(target) - self.count) % self.P
            self.resting = False
        k = self.count % self.P
        legs = tuple(int(i) for i in np.flatnonzero(~self.table[:, k]))
        p_a, p_b, m = self.feet.copy(), self.feet.copy(), np.zeros((N_LEGS, 3))
        for i in legs:
            p_b[i] = target[i]
            m[i] = apex_direction(self.surface, p_a[i], p_b[i], self.params.gait.beta)
        self.swing = _Swing(legs, t_ns, t_b, p_a, p_b, m)
        self.count += 1

    def first_column(self, target: F64) -> int:
        """The column k0 of the table a walk from rest begins with, for the footholds ``target``
        (8, 3) of its first phase (module docstring)."""
        need = np.linalg.norm(target - self.feet, axis=-1)  # (8,) each foot's swing if it stepped now
        natural = self.count % self.P
        columns = [(natural + j) % self.P for j in range(self.P)]  # the natural column first: it wins a tie
        costs = [float(np.max(need + ((self.swing_column - k0) % self.P) * self.delta)) for k0 in columns]
        return columns[int(np.argmin(costs))]

    def sample(self, t_ns: int) -> FeetSample:
        """The feet at ``t_ns``: stance feet on their footholds at rest, swing feet on their parabola."""
        p = self.feet.copy()
        v = np.zeros((N_LEGS, 3))
        a = np.zeros((N_LEGS, 3))
        stance = np.ones(N_LEGS, dtype=bool)
        progress = np.zeros(N_LEGS)
        sw = self.swing
        if sw is not None:
            T = (sw.t_b_ns - sw.t_a_ns) * 1e-9
            q = quintic_profile((t_ns - sw.t_a_ns) * 1e-9, T)
            s, s_d, s_dd = float(q.s), float(q.sd), float(q.sdd)
            h = self.params.gait.h_sw
            for i in sw.legs:
                D = sw.p_b[i] - sw.p_a[i]
                tangent = D + 4.0 * h * (1.0 - 2.0 * s) * sw.m[i]
                p[i] = sw.p_a[i] + s * D + 4.0 * h * s * (1.0 - s) * sw.m[i]
                v[i] = tangent * s_d
                a[i] = tangent * s_dd - 8.0 * h * s_d**2 * sw.m[i]
                stance[i] = False
                progress[i] = s
        phase = self.count - 1 if sw is not None else self.count
        return FeetSample(p, v, a, stance, progress, phase, phase // self.P)

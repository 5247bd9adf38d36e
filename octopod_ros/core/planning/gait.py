"""Gait scheduler: contact table, footholds and parabolic swings (Silva Rico 2009, §2.2.1, Fig. 2.16,
and the conclusions; docs/decisions/octopod-planning-*.md).

The thesis: "at every moment six of the eight legs rest on the ground … three of the four legs of
each module are in contact"; "a step is the sequence of these four movements"; the swing foot
follows "a parabola in a plane whose inclination with respect to the surface can vary"; a smooth
velocity profile is applied to the legs. Everything else is an [A] choice recorded in
docs/decisions/octopod-planning-{gait-table,arc-length-scheduling,nominal-footholds,swing-trajectory}.md:

* a legs × phases **contact table** (True = stance); default a 4-phase wave: phase k lifts
  leg ``(3, 1, 4, 2)[k]`` of module 1 and ``(5, 7, 6, 8)[k]`` of module 2;
* phases are scheduled by module 1's **arc length**: a step of stride λ has P phases of
  Δ = λ/P; the stride is shrunk so that the path holds a whole number of steps (λ_eff = S/n_steps);
* the phase of a sample is ``k = min(⌊s/Δ⌋, n_phases − 1)`` (so ticks, via s(t_k), decide it);
* footholds: nominal points fixed in the module frames, placed for the module pose half a stance
  ahead of touchdown (centred stance), and projected onto the surface;
* swing [A]: ``p = p_a + σ (p_b − p_a) + 4 h_sw σ(1−σ) m̂``,
  ``m̂ = cos β n̂ + sin β unit(ĉ × n̂)``, σ = quintic in the phase's arc-length progress u, so the
  foot leaves and lands at rest: ``σ̇ = q'(u) ṡ/L``, ``σ̈ = q''(u) ṡ²/L² + q'(u) s̈/L``.

# code       thesis / [A]     meaning                                         unit   shape
# contact    Fig. 2.16 (lost) legs × phases stance table                      —      (8, P)
# stride     λ [A]            body arc length per step                        m      ()
# h_sw       h_sw [A]         swing apex height                               m      ()
# beta       β [A]            tilt of the swing plane about the chord         rad    ()
# footholds  —                nominal foot points in the module frames        m      (8, 3)
# p, v, a    d0_i, ḋ0, d̈0     foot tip position / velocity / acceleration    m…     (N, 8, 3)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.quintic import quintic_profile
from closed_chain_sim.core.types import F64

from ..params import LEG_MODULE, N_LEGS
from .path import BodyPath
from .surface import Surface

SWING_PROFILES = ('parabola', 'bump')
"""Swing paths of :class:`GaitParams`: the thesis' parabola [A] and the ``'bump'`` of :func:`swing_bump`."""

FOOTHOLD_CENTERS = ('module', 'gravity')
"""Where the foothold pattern is centred (:func:`nominal_feet`)."""

#: [A] phase k lifts (module-1 leg, module-2 leg), 1-based leg numbers
WAVE_ORDER: tuple[tuple[int, ...], ...] = ((3, 5), (1, 7), (4, 6), (2, 8))

#: nominal footholds in the module frames at h = 0.20 m: the feet of the reference stance R1
#: (module 1 at (0, 0, 0.2), module 2 at (−0.44, 0, 0.2)), expressed in c1 / c2 [A]
# fmt: off
R1_FOOTHOLDS: tuple[tuple[float, float, float], ...] = (
    (0.06, 0.37, -0.20), (0.06, -0.37, -0.20),    # legs 1, 2 (module 1, long, front)
    (-0.12, 0.28, -0.20), (-0.12, -0.28, -0.20),  # legs 3, 4 (module 1, short, rear)
    (0.18, 0.28, -0.20), (0.18, -0.28, -0.20),    # legs 5, 6 (module 2, short, front)
    (0.00, 0.37, -0.20), (0.00, -0.37, -0.20),    # legs 7, 8 (module 2, long, rear)
)
# fmt: on


def wave_contact(order: tuple[tuple[int, ...], ...] = WAVE_ORDER) -> tuple[tuple[bool, ...], ...]:
    """Contact table (8 legs × P phases) that lifts the legs of ``order[k]`` in phase k.

    Raises:
        ParameterError: leg numbers outside 1..8, or a leg that never or repeatedly swings.
    """
    P = len(order)
    table = [[True] * P for _ in range(N_LEGS)]
    for k, legs in enumerate(order):
        for leg in legs:
            if not isinstance(leg, int) or not 1 <= leg <= N_LEGS:
                msg = f'gait order[{k}]: leg numbers are 1..8, got {leg!r}'
                raise ParameterError(msg)
            table[leg - 1][k] = False
    return tuple(tuple(row) for row in table)


class SwingEvent(NamedTuple):
    """One swing of one leg (arc lengths of module 1)."""

    leg: int  # 0-based
    phase0: int  # first phase of the swing (global index)
    phase1: int  # one past the last phase
    s_a: float  # lift-off arc [m]
    s_b: float  # touchdown arc [m]
    p_a: F64  # (3,) lift-off point [m]
    p_b: F64  # (3,) touchdown point [m]
    m: F64  # (3,) unit apex direction m̂


@dataclass(frozen=True, slots=True, kw_only=True)
class GaitParams:
    """Gait description [A] (docs/decisions/octopod-planning-gait-table.md and the records it links).

    Attributes:
        contact: legs × phases table, True = stance; each leg must swing in one contiguous,
            non-wrapping run of phases per step (default: the 4-phase wave).
        stride: nominal body arc length per step λ; shrunk to S / ceil(S/λ) [m].
        h_sw: swing apex height above the chord [m].
        beta: tilt of the parabola plane about the chord [rad] (0 = plane through the normal).
        footholds: nominal foot points in the module frames (8 × 3; z is replaced by the
            projection onto the surface) [m].
        min_stance_per_module: every phase must keep at least this many feet down per module.
        swing: the swing path, :data:`SWING_PROFILES`: ``'parabola'`` (the thesis'
            conclusions) or ``'bump'`` (σ along the chord, a separate lift h_sw b(u) along m̂:
            :func:`swing_bump`).
        center: where the foothold pattern is centred, :data:`FOOTHOLD_CENTERS`: ``'module'``
            (below the CG along the surface normal) or ``'gravity'`` (below it along gravity;
            the same on level ground, h tan α downhill on a slope: :func:`nominal_feet`).
    """

    contact: tuple[tuple[bool, ...], ...] = field(default_factory=wave_contact)
    stride: float = 0.10
    h_sw: float = 0.04
    beta: float = 0.0
    footholds: tuple[tuple[float, float, float], ...] = R1_FOOTHOLDS
    min_stance_per_module: int = 3
    swing: Literal['parabola', 'bump'] = 'parabola'
    center: Literal['module', 'gravity'] = 'module'

    def __post_init__(self) -> None:
        table = np.asarray(self.contact)
        if table.ndim != 2 or table.shape[0] != N_LEGS or table.shape[1] < 1 or table.dtype != bool:
            msg = f'gait contact: expected an 8 x P table of booleans, got shape {table.shape} dtype {table.dtype}'
            raise ParameterError(msg)
        for i, row in enumerate(table):
            swing = ~row
            if not swing.any():
                msg = f'gait contact: leg {i + 1} never swings'
                raise ParameterError(msg)
            if swing.all():
                msg = f'gait contact: leg {i + 1} never touches the ground'
                raise ParameterError(msg)
            starts = np.flatnonzero(swing & ~np.concatenate([[False], swing[:-1]]))
            if len(starts) != 1:
                msg = f'gait contact: leg {i + 1} must swing in one contiguous run per step, got {row.tolist()}'
                raise ParameterError(msg)
        for k in range(table.shape[1]):
            for j in range(2):
                down = int(table[[i for i in range(N_LEGS) if LEG_MODULE[i] == j], k].sum())
                if down < self.min_stance_per_module:
                    msg = (f'gait contact: phase {k} keeps {down} feet of module {j + 1} down, '
                           f'fewer than min_stance_per_module={self.min_stance_per_module}')
                    raise ParameterError(msg)
        for key in ('stride', 'h_sw', 'beta'):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                msg = f'gait {key}: expected a finite number, got {value!r}'
                raise ParameterError(msg)
        if not self.stride > 0.0:
            msg = f'gait stride: expected > 0 m, got {self.stride!r}'
            raise ParameterError(msg)
        if self.h_sw < 0.0:
            msg = f'gait h_sw: expected >= 0 m, got {self.h_sw!r}'
            raise ParameterError(msg)
        if not abs(self.beta) < math.pi / 2.0:
            msg = f'gait beta: expected |beta| < pi/2 rad, got {self.beta!r}'
            raise ParameterError(msg)
        if self.swing not in SWING_PROFILES:
            msg = f'gait swing: expected one of {list(SWING_PROFILES)}, got {self.swing!r}'
            raise ParameterError(msg)
        if self.center not in FOOTHOLD_CENTERS:
            msg = f'gait center: expected one of {list(FOOTHOLD_CENTERS)}, got {self.center!r}'
            raise ParameterError(msg)
        fh = np.asarray(self.footholds, dtype=np.float64)
        if fh.shape != (N_LEGS, 3) or not np.all(np.isfinite(fh)):
            msg = f'gait footholds: expected 8 x 3 finite numbers, got shape {fh.shape}'
            raise ParameterError(msg)

    @property
    def table(self) -> NDArray[np.bool_]:
        """(8, P) contact table, True = stance."""
        return np.asarray(self.contact, dtype=bool)

    @property
    def n_phases(self) -> int:
        """Phases per step P."""
        return len(self.contact[0])


class GaitSchedule(NamedTuple):
    """Arc-length schedule of a whole walk (independent of the sampling)."""

    S: float  # path length [m]
    stride: float  # λ_eff [m]
    n_steps: int
    n_phases: int  # total phases n_steps · P
    delta: float  # Δ = λ_eff / P [m]
    initial: F64  # (8, 3) initial footholds [m]
    events: tuple[tuple[SwingEvent, ...], ...]  # per leg, in order


class FootMotion(NamedTuple):
    """Feet at N samples."""

    phase: NDArray[np.int64]  # (N,) global phase index k
    step: NDArray[np.int64]  # (N,) step index k // P
    stance: NDArray[np.bool_]  # (N, 8) True = foot on the ground
    progress: F64  # (N, 8) swing progress σ ∈ [0, 1] (0 for stance feet)
    p: F64  # (N, 8, 3) foot tips [m]
    v: F64  # (N, 8, 3) [m/s]
    a: F64  # (N, 8, 3) [m/s²]


def nominal_feet(path: BodyPath, gait: GaitParams, s: F64) -> F64:
    """Nominal footholds of all legs for module poses at module-1 arc lengths s (M,) → (M, 8, 3).

    ``p = project_F(x_cj + R_cj^0 f_i)`` with f_i the module-frame foothold [A]; with
    ``gait.center == 'gravity'`` the pattern is moved by ``h (n − ẑ/n_z)`` (n the module's z axis,
    h the CG height): from below the CG along the normal to below it along gravity, i.e. by
    h tan α downhill on a slope α, so the support keeps its margins about the CG's plumb point
    (where the ground reaction must pass at rest) [A].
    """
    body = path.motion_at_arc(np.atleast_1d(s))
    f = np.asarray(gait.footholds, dtype=np.float64)
    j = np.asarray(LEG_MODULE)
    raw = body.x[:, j, :] + np.einsum('mlij,lj->mli', body.R[:, j], f)
    if gait.center == 'gravity':  # about the CG's plumb point: h (n − z/n_z), n = the module's z axis
        n = body.R[:, j][..., 2]
        raw = raw + path.params.h * (n - np.array([0.0, 0.0, 1.0]) / n[..., 2:3])
    return path.params.surface.project(raw)


def schedule(path: BodyPath, gait: GaitParams) -> GaitSchedule:
    """Swing events and footholds of the whole walk ([A] arc-length scheduling).

    Raises:
        ParameterError: a foothold cannot be projected onto the surface.
    """
    S = path.S
    P = gait.n_phases
    n_steps = max(1, math.ceil(S / gait.stride - 1e-9))
    lam = S / n_steps
    delta = lam / P
    n_phases = n_steps * P
    table = gait.table
    runs = []
    for i in range(N_LEGS):
        swing = np.flatnonzero(~table[i])
        runs.append((int(swing[0]), int(swing[-1]) + 1))
    # touchdown targets: centred in the following stance, clipped to the path end
    plan = []
    for i, (k0, k1) in enumerate(runs):
        stance_len = (P - (k1 - k0)) * delta
        for c in range(n_steps):
            a, b = c * P + k0, c * P + k1
            plan.append((i, a, b, min(S, b * delta + 0.5 * stance_len)))
    targets = nominal_feet(path, gait, np.array([p[3] for p in plan]))
    initial = nominal_feet(path, gait, np.array([0.0]))[0]
    surface: Surface = path.params.surface
    events: list[list[SwingEvent]] = [[] for _ in range(N_LEGS)]
    current = initial.copy()
    for (i, a, b, _), tgt in zip(plan, targets, strict=True):
        p_a, p_b = current[i].copy(), tgt[i]
        events[i].append(SwingEvent(i, a, b, a * delta, b * delta, p_a, p_b,
                                    _apex_direction(surface, p_a, p_b, gait.beta, path, a * delta)))
        current[i] = p_b
    return GaitSchedule(S, lam, n_steps, n_phases, delta, initial,
                        tuple(tuple(e) for e in events))


def _apex_direction(surface: Surface, p_a: F64, p_b: F64, beta: float, path: BodyPath, s_a: float) -> F64:
    """m̂ = cos β n̂ + sin β unit(ĉ × n̂), n̂ the surface normal at the chord midpoint [A]."""
    n = surface.normal(0.5 * (p_a + p_b))
    chord = p_b - p_a
    if np.linalg.norm(chord) < 1e-9:  # no advance (path end): use the module heading
        chord = path.motion_at_arc(np.array([s_a])).R[0, 0, :, 0]
    c = chord / np.linalg.norm(chord)
    lateral = np.cross(c, n)
    ln = np.linalg.norm(lateral)
    lateral = lateral / ln if ln > 1e-12 else np.zeros(3)
    return math.cos(beta) * n + math.sin(beta) * lateral


def swing_bump(u: F64) -> tuple[F64, F64, F64]:
    """The lift of a ``'bump'`` swing, b(u) = 64 u³ (1 − u)³, and its first two u-derivatives [A].

    b(0) = b(1) = 0, b(½) = 1; b' and b'' vanish at both ends, so the foot leaves and lands with
    zero velocity and acceleration along m̂; |b''| ≤ 24 (at u = ½), against 8 σ'² ≤ 28 plus
    4 |σ''| ≤ 23 for the parabola's apex term 4σ(1 − σ) at the same phase: the lift peaks where
    the motion along the chord has none (σ'' (½) = 0).
    """
    w = u * (1.0 - u)
    return 64.0 * w**3, 192.0 * w**2 * (1.0 - 2.0 * u), 384.0 * w * (1.0 - 5.0 * u + 5.0 * u * u)


def feet_motion(sched: GaitSchedule, gait: GaitParams, s: F64, s_d: F64, s_dd: F64) -> FootMotion:
    """Feet at module-1 arc lengths s (N,) with ṡ, s̈ (the plan's samples).

    Swing legs follow the quintic-timed parabola; stance feet sit on their last foothold with zero
    velocity and acceleration [T].
    """
    s = np.asarray(s, dtype=np.float64)
    N = s.shape[0]
    P = gait.n_phases
    with np.errstate(invalid='ignore'):
        k = np.clip(np.floor(s / sched.delta + 1e-12).astype(np.int64), 0, sched.n_phases - 1)
    stance = gait.table[:, k % P].T.copy()  # (N, 8)
    p = np.empty((N, N_LEGS, 3))
    v = np.zeros((N, N_LEGS, 3))
    a = np.zeros((N, N_LEGS, 3))
    progress = np.zeros((N, N_LEGS))
    h = gait.h_sw
    for i in range(N_LEGS):  # eight legs, vectorised over samples
        ev = sched.events[i]
        ph0 = np.array([e.phase0 for e in ev])
        ph1 = np.array([e.phase1 for e in ev])
        e_idx = np.searchsorted(ph0, k, side='right') - 1  # last swing started at or before k
        feet = np.concatenate([sched.initial[i][None], np.stack([e.p_b for e in ev])])  # after e
        in_swing = (e_idx >= 0) & (k < ph1[np.maximum(e_idx, 0)])
        p[:, i] = feet[e_idx + 1]
        if not np.any(in_swing):
            continue
        idx = np.flatnonzero(in_swing)
        E = e_idx[idx]
        s_a = np.array([e.s_a for e in ev])[E]
        s_b = np.array([e.s_b for e in ev])[E]
        pa = np.stack([e.p_a for e in ev])[E]
        D = np.stack([e.p_b - e.p_a for e in ev])[E]
        m = np.stack([e.m for e in ev])[E]
        L = (s_b - s_a)
        u = np.clip((s[idx] - s_a) / L, 0.0, 1.0)
        u_d, u_dd = s_d[idx] / L, s_dd[idx] / L
        q = quintic_profile(u, 1.0)
        sig = q.s
        sig_d = q.sd * u_d
        sig_dd = q.sdd * u_d**2 + q.sd * u_dd
        if gait.swing == 'parabola':  # the thesis' parabola: the apex term rides on the same σ
            dir_ = D + (4.0 * h * (1.0 - 2.0 * sig))[:, None] * m
            p[idx, i] = pa + sig[:, None] * D + (4.0 * h * sig * (1.0 - sig))[:, None] * m
            v[idx, i] = dir_ * sig_d[:, None]
            a[idx, i] = dir_ * sig_dd[:, None] - (8.0 * h * sig_d**2)[:, None] * m
        else:  # 'bump': σ(u) along the chord, h b(u) along m̂ (module docstring)
            b, b_1, b_2 = swing_bump(u)
            p[idx, i] = pa + sig[:, None] * D + (h * b)[:, None] * m
            v[idx, i] = sig_d[:, None] * D + (h * b_1 * u_d)[:, None] * m
            a[idx, i] = sig_dd[:, None] * D + (h * (b_2 * u_d**2 + b_1 * u_dd))[:, None] * m
        progress[idx, i] = sig
        stance[idx, i] = False
    return FootMotion(k, k // P, stance, progress, p, v, a)

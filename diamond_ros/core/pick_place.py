"""The pick-and-place cycle planned on the working rectangle, and N cycles run closed loop [A].

Planning (:func:`plan_cycles`): the working rectangle of the robot's IK branch
(:mod:`~diamond_ros.core.workspace`), the pick point A and the place point B at its bottom corners
(the working height; the stroke is the rectangle's width, the longest transfer it admits), the
go path (:mod:`~diamond_ros.core.cycle`), the planner check that the path stays in the rectangle,
and the timing of the go path (with the payload, if the controller's model knows it, else with the
rated payload: the torque an unknown payload up to the rating may take) and of the back path
(without) by the chosen law (:mod:`~diamond_ros.core.timing`); every segment lasts
whole ticks, so the pick and place events fall on tick stamps (a time law stretched to a whole
number of ticks keeps its bounds: τ = λ(a s̈ + b ṡ²) + c with λ ≤ 1 lies between the planned
torque and the static one).

Running (:func:`run_cycles`), per tick k of ``dt``: the reference at t_k; the feedforward
τ_ff = ID(q_ref, q̇_ref, q̈_ref) of the controller's model (thesis (T4.149)), which knows the payload
or not (``payload_known``); the joint PD of :class:`~diamond_ros.core.control.JointPD`; with
``observer``, the estimate of :class:`~diamond_ros.core.control.DisturbanceObserver` from the
states measured at t_k−1 and t_k and the mean torque applied between them (what the model lacks:
an unknown payload); the actuators saturate at τ_max (the clipped ticks are counted); one plant tick
(:func:`~diamond_ros.core.plant.step_fast`, zero-order hold) with the plant's mass: the payload m_p
is rigidly held at the tool between the pick and the place, so it adds to m6 (thesis: a payload
held at the end effector, docs/decisions/diamond-payload-and-external-force.md), exactly from the
pick stamp to the place stamp.

# code        meaning                                                        unit   shape
# t_ns        tick stamps                                                    ns     (n,)
# q_ref, q    reference and measured tool point                              m      (n, 2)
# tau         applied (saturated) actuator torques                           N·m    (n, 2)
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from .cycle import LIFT, CyclePath, cycle_path
from .dynamics import inverse_dynamics
from .ik import ik_position, ik_velocity
from .params import DiamondParams
from .plant import step_fast
from .timing import GridTiming, Limits, QuinticTiming, Timing, quintic_timing, time_optimal
from .trajectory import ReferencePoint
from .workspace import DEFAULT_MIN_LCI, Rectangle, check_path, working_rectangle, workspace_map

__all__ = [
    'ESTIMATORS',
    'HOLDS',
    'SUBSTEPS',
    'TIMINGS',
    'CubicFeedforward',
    'CycleFigures',
    'CyclePlan',
    'CycleRun',
    'PickPlaceConfig',
    'StretchedTiming',
    'cycle_figures',
    'feedforward_tables',
    'plan_cycles',
    'run_cycles',
]

TIMINGS: tuple[str, str] = ('time_optimal', 'quintic')
HOLDS: tuple[str, str, str] = ('cubic', 'table', 'zoh')
ESTIMATORS: tuple[str, str, str] = ('payload', 'observer', 'none')


@dataclass(frozen=True)
class PickPlaceConfig:
    """One pick-and-place experiment (decision records docs/decisions/diamond-test-cycle.md,
    diamond-torque-limit.md, diamond-timing-method.md)."""

    shape: str = 'standard'  # transfer shape: 'standard' (lift, across, lower) or 'semi_ellipse'
    timing: str = 'time_optimal'  # 'time_optimal' or 'quintic' (the thesis' profile at the same limits)
    cycles: int = 1  # consecutive cycles
    payload: float = 0.0  # m_p, picked at A, placed at B [kg]
    payload_known: bool = True  # the controller's model (feedforward and timing) includes m_p
    rated_payload: float = 0.3  # unknown m_p: the go path is timed for this rating instead [kg]
    dwell: float = 0.05  # gripper time at A and at B [s]
    lift: float = LIFT  # up at A and down at B [m]
    stroke: float = 0.0  # transfer A -> B from the rectangle's left corner [m] (0: its width, the longest)
    tau_max: float = 2.0  # actuator torque bound |τ2|, |τ4| [N·m]
    omega_max: float = 8.0  # actuator speed bound |θ̇2|, |θ̇4| [rad/s]
    headroom: float = 0.1  # share of tau_max the timing leaves to the feedback [1]
    min_lci: float = DEFAULT_MIN_LCI  # the working rectangle's bound on 1/κ(J24) [1]
    rate_hz: float = 100.0  # tick rate of the loop [Hz]
    kp: float = 20.0  # joint PD on θ2, θ4 [N·m/rad] (the thesis runs' 5 is too soft for 0.4 s moves)
    kd: float = 0.4  # [N·m·s/rad]
    feedforward_hold: str = 'cubic'  # τ_ff over a tick: 'cubic' fit or linear 'table' of tick/10 samples, 'zoh'
    estimator: str = 'payload'  # with the payload unknown: 'payload' (online mass, control.PayloadEstimator),
    #   'observer' (control.DisturbanceObserver's torque estimate) or 'none'
    observer_tau_f: float = 0.0  # the observer's low-pass time constant [s] (0: the raw one-tick estimate)

    method: str = 'DOP853'  # the plant's integrator (a solve_ivp method name) ...
    rtol: float = 1e-8  # ... and its tolerances over each tick (1e-10 / 1e-12 move the states by < 1e-9 m
    atol: float = 1e-10  #   and cost ~25 % more: docs/decisions/diamond-cycle-feedforward.md)

    def __post_init__(self) -> None:
        """Validate the fields (ParameterError names the field and the bound)."""
        if self.feedforward_hold not in HOLDS:
            msg = f'feedforward_hold: expected one of {HOLDS}, got {self.feedforward_hold!r}'
            raise ParameterError(msg)
        if self.estimator not in ESTIMATORS:
            msg = f'estimator: unknown {self.estimator!r}; valid: {", ".join(ESTIMATORS)}'
            raise ParameterError(msg)
        if self.timing not in TIMINGS:
            msg = f'timing: unknown {self.timing!r}; valid: {", ".join(TIMINGS)}'
            raise ParameterError(msg)
        if isinstance(self.cycles, bool) or not isinstance(self.cycles, int) or self.cycles < 1:
            msg = f'cycles: expected an integer >= 1, got {self.cycles!r}'
            raise ParameterError(msg)
        for name in ('payload', 'rated_payload', 'stroke', 'dwell', 'kp', 'kd', 'observer_tau_f'):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) >= 0.0):
                msg = f'{name}: expected a finite number >= 0, got {getattr(self, name)!r}'
                raise ParameterError(msg)
        if not (math.isfinite(self.rate_hz) and self.rate_hz > 0.0 and (1e9 / self.rate_hz).is_integer()):
            msg = f'rate_hz: expected > 0 Hz with a whole number of ns per tick, got {self.rate_hz!r}'
            raise ParameterError(msg)

    @property
    def limits(self) -> Limits:
        """The actuator limits of the timing."""
        return Limits(self.tau_max, self.omega_max, self.headroom)

    @property
    def tick_ns(self) -> int:
        """Tick [ns]."""
        return round(1e9 / self.rate_hz)


@dataclass(frozen=True)
class StretchedTiming:
    """A time law run in ``duration`` ≥ its own: s(t) = law(t · T_law / duration)."""

    law: GridTiming | QuinticTiming
    duration: float

    def at(self, t: F64) -> Timing:
        """s, ṡ, s̈ at times t [s] ∈ [0, duration]."""
        k = self.law.duration / self.duration
        law = self.law.at(np.asarray(t) * k)
        return Timing(law.s, law.sd * k, law.sdd * k * k)


class CyclePlan(NamedTuple):
    """The planned cycles: geometry, timing of each segment (whole ticks) and the event stamps."""

    config: PickPlaceConfig
    rectangle: Rectangle
    path: CyclePath
    go: StretchedTiming
    back: StretchedTiming
    segments_ns: tuple[int, int, int, int]  # dwell at A, go, dwell at B, back [ns]
    planned: tuple[float, float]  # the laws' own go and back durations before rounding to ticks [s]

    @property
    def cycle_ns(self) -> int:
        """One cycle [ns]."""
        return sum(self.segments_ns)

    @property
    def duration_ns(self) -> int:
        """All cycles [ns]."""
        return self.config.cycles * self.cycle_ns

    def events(self) -> list[tuple[int, str]]:
        """(stamp [ns], 'pick' | 'place') of every cycle: the ends of the dwells at A and at B."""
        dA, go, dB, _ = self.segments_ns
        return [e for k in range(self.config.cycles)
                for e in ((k * self.cycle_ns + dA, 'pick'), (k * self.cycle_ns + dA + go + dB, 'place'))]

    def held(self, t_ns: np.ndarray) -> np.ndarray:
        """Whether the payload is held during the tick starting at each stamp (pick ≤ t < place)."""
        dA, go, dB, _ = self.segments_ns
        phase = np.asarray(t_ns) % self.cycle_ns
        held: np.ndarray = (phase >= dA) & (phase < dA + go + dB)
        return held

    def reference(self, t_ns: np.ndarray) -> ReferencePoint:
        """The reference tool point at stamps t_ns (n,): dwell at A, go, dwell at B, back, repeated."""
        t_ns = np.asarray(t_ns, dtype=np.int64)
        dA, go, dB, _ = self.segments_ns
        phase = np.minimum(t_ns, self.duration_ns) - np.minimum(t_ns // self.cycle_ns, self.config.cycles - 1) \
            * self.cycle_ns
        on_go = (phase >= dA) & (phase < dA + go)
        on_back = phase >= dA + go + dB
        s, sd, sdd = np.zeros(len(t_ns)), np.zeros(len(t_ns)), np.zeros(len(t_ns))
        s[(phase >= dA + go) & ~on_back] = self.path.length  # at B
        q, dq, ddq = (np.empty((len(t_ns), 2)) for _ in range(3))
        for mask, law, start in ((on_go, self.go, dA), (on_back, self.back, dA + go + dB)):
            s[mask], sd[mask], sdd[mask] = law.at((phase[mask] - start) * 1e-9)
        go_side = ~on_back
        pt = self.path.at(s[go_side])
        q[go_side], dq[go_side], ddq[go_side] = pt
        pt = self.path.at(s[on_back], back=True)
        q[on_back], dq[on_back], ddq[on_back] = pt
        qd = dq * sd[:, None]
        qdd = dq * sdd[:, None] + ddq * (sd**2)[:, None]
        return ReferencePoint(t_ns * 1e-9, q, qd, qdd, s, sd, sdd)


@functools.lru_cache(maxsize=8)
def _rectangle(p: DiamondParams, min_lci: float) -> Rectangle:
    """The working rectangle of ``p`` (the workspace map computed once per robot in a process)."""
    return working_rectangle(workspace_map(p), min_lci)


def _law(p: DiamondParams, path: CyclePath, config: PickPlaceConfig, back: bool) -> GridTiming | QuinticTiming:
    """The time law of the go (or back) path under the limits, for the robot ``p`` (with the
    payload the go path is timed for); once per (robot, path, limits, law) in a process: the runs
    of a demo or a sweep share the back path's law, the same for every payload."""
    return _timed(p, path.A, path.B, path.shape, path.h, path.blend, config.limits, config.timing, back)


@functools.lru_cache(maxsize=64)
def _timed(p: DiamondParams, A: tuple[float, float], B: tuple[float, float], shape: str, h: float, blend: float,
           limits: Limits, timing: str, back: bool) -> GridTiming | QuinticTiming:
    path = cycle_path(A, B, shape=shape, h=h, blend=blend)
    if timing == 'time_optimal':
        return time_optimal(p, path, limits, back=back)
    return quintic_timing(p, path, limits, back=back)


def plan_cycles(p: DiamondParams, config: PickPlaceConfig) -> CyclePlan:
    """Plan the cycles of ``config`` for the robot ``p`` (see the module docstring).

    Raises:
        ParameterError: no working rectangle, a rectangle lower than the lift, a path leaving it
            (the first offending point named), or no timing within the limits.
    """
    rect = _rectangle(p, config.min_lci)
    if rect.height < config.lift:
        msg = f'lift = {config.lift:.6g} m: the working rectangle is only {rect.height:.6g} m high ({rect})'
        raise ParameterError(msg)
    x_B = rect.x_max if config.stroke == 0.0 else rect.x_min + config.stroke
    path = cycle_path((rect.x_min, rect.y_min), (x_B, rect.y_min), shape=config.shape, h=config.lift)
    check_path(rect, path.points(), what=f'{config.shape} cycle path')
    timed_for = config.payload if config.payload_known else config.rated_payload
    loaded = dataclasses.replace(p, payload_mass=p.payload_mass + timed_for)
    go, back = _law(loaded, path, config, False), _law(p, path, config, True)
    tick = config.tick_ns

    def whole_ticks(seconds: float) -> int:
        return max(1, math.ceil(round(seconds * 1e9) / tick)) * tick

    go_ns, back_ns, dwell_ns = whole_ticks(go.duration), whole_ticks(back.duration), whole_ticks(config.dwell)
    return CyclePlan(config, rect, path, StretchedTiming(go, go_ns * 1e-9), StretchedTiming(back, back_ns * 1e-9),
                     (dwell_ns, go_ns, dwell_ns, back_ns), (go.duration, back.duration))


class CycleRun(NamedTuple):
    """The figures of N cycles run closed loop (what the demo prints), and the recorded series."""

    cycle_time: float  # [s]
    cycles_per_minute: float
    rms_error: float  # tracking error |q − q_ref| over all ticks [m]
    max_error: float  # [m]
    placement_errors: tuple[float, ...]  # |q − B| at each place stamp [m]
    energy_per_cycle: float  # ∫ Σ |τ_j θ̇_j| dt per cycle, the actuators' absolute work [J]
    tau_peak: float  # max |τ| applied [N·m]
    tau_max: float  # the bound [N·m]
    saturated_ticks: int  # ticks whose command was clipped at tau_max
    real_time_factor: float  # sim time / wall time of the loop
    t: F64  # (n,) [s]
    q_ref: F64  # (n, 2) [m]
    q: F64  # (n, 2) [m]
    tau: F64  # (n, 2) the command at each tick's start, saturated at tau_max [N·m]
    feedback: F64  # (n, 2) the PD correction plus the observer's estimate, held over each tick [N·m]
    held: np.ndarray  # (n,) payload held during the tick from t


SUBSTEPS = 10  # feedforward samples per tick (the drive's interpolation of the plan)


@dataclass(frozen=True)
class CubicFeedforward:
    """The least-squares cubic through a tick's feedforward samples (times from the tick's start).

    Smooth within the tick, so the integrator takes the tick in one or two steps; measured against
    the piecewise-linear table of the same samples (docs/decisions/diamond-cycle-feedforward.md):
    2.7× less time a tick and a smaller placement error.
    """

    coef: F64  # (4, 2) polynomial coefficients, lowest order first
    max_step: float  # the tick [s]

    @classmethod
    def fit(cls, t: F64, tau: F64) -> CubicFeedforward:
        """Fit samples ``tau`` (m, 2) at times ``t`` (m,) [s]."""
        return cls(np.asarray(np.polynomial.polynomial.polyfit(t, tau, 3), dtype=np.float64), float(t[-1] - t[0]))

    @staticmethod
    def fit_all(t: F64, tau: F64) -> F64:
        """The coefficients (n, 4, 2) of every tick's fit at once: samples ``tau`` (n, m, 2) at the
        same in-tick times ``t`` (m,) [s] (one least-squares solve with 2n right-hand sides)."""
        n, m, _ = tau.shape
        coef = np.polynomial.polynomial.polyfit(t, np.moveaxis(tau, 1, 0).reshape(m, 2 * n), 3)  # (4, 2n)
        return np.ascontiguousarray(np.moveaxis(np.asarray(coef, dtype=np.float64).reshape(4, n, 2), 1, 0))

    def __call__(self, t: float) -> F64:
        """(τ2, τ4) at t [N·m] (Horner's rule on the coefficient rows)."""
        c = self.coef
        out: F64 = c[0] + t * (c[1] + t * (c[2] + t * c[3]))
        return out


def feedforward_tables(p: DiamondParams, plan: CyclePlan, t_ns: np.ndarray) -> F64:
    """τ_ff at ``SUBSTEPS`` + 1 points of every tick [t_k, t_k+1] (n, m, 2), by the controller's model
    of that tick (with the payload while it is held, if the model knows it)."""
    config = plan.config
    held = plan.held(t_ns)
    sub = t_ns[:, None] + np.arange(SUBSTEPS + 1) * (config.tick_ns // SUBSTEPS)  # (n, m)
    sub[:, -1] -= 1  # the tick's end as the limit from within it: segments change at tick stamps, s̈ jumps there
    ref = plan.reference(sub.ravel())
    tau = inverse_dynamics(p, ref.q, ref.qd, ref.qdd).reshape(*sub.shape, 2)
    if config.payload_known and np.any(held):
        model = dataclasses.replace(p, payload_mass=p.payload_mass + config.payload)
        loaded = np.repeat(held, SUBSTEPS + 1)
        tau.reshape(-1, 2)[loaded] = inverse_dynamics(model, ref.q[loaded], ref.qd[loaded], ref.qdd[loaded])
    return tau


def run_cycles(p: DiamondParams, plan: CyclePlan) -> CycleRun:
    """Run the planned cycles closed loop in the library (see the module docstring).

    The feedforward over a tick is the plan's τ_ff at ``tick / 10`` spacing, replayed as their
    least-squares cubic (``feedforward_hold='cubic'``) or linearly ('table'); 'zoh' holds τ_ff(t_k).
    The PD correction (plus the observer's estimate) is held over the tick.

    Raises:
        UnreachableError: the plant leaves the workspace margin (the tick is named).
    """
    from .cycle_loop import CycleController, CycleDrive  # the tick's parts (they import this module)

    config = plan.config
    tick = config.tick_ns
    drive = CycleDrive(p, plan)
    controller = CycleController(p, plan, drive)
    t_ns = drive.t_ns
    ref = plan.reference(t_ns)
    held = plan.held(t_ns)
    with_payload = dataclasses.replace(p, payload_mass=p.payload_mass + config.payload)
    n = len(t_ns)
    q, qd, tau, fb = np.empty((n, 2)), np.empty((n, 2)), np.zeros((n, 2)), np.zeros((n, 2))
    state = np.concatenate((ref.q[0], ref.qd[0]))
    saturated, tau_peak = 0, 0.0
    wall0 = time.perf_counter()
    for k in range(n):
        q[k], qd[k] = state[:2], state[2:]
        if k == n - 1:
            break
        sample = ReferencePoint(ref.t[k], ref.q[k], ref.qd[k], ref.qdd[k], ref.s[k], ref.sd[k], ref.sdd[k])
        fb[k] = controller.correction(int(t_ns[k]), state, sample)
        applied = drive.tick(int(t_ns[k]), fb[k])
        controller.applied(applied.mean)
        saturated += int(applied.saturated)
        tau_peak = max(tau_peak, applied.peak)
        tau[k] = np.clip(drive.planned(int(t_ns[k])) + fb[k], -config.tau_max, config.tau_max)  # the command, saturated
        state = step_fast(with_payload if held[k] else p, state, applied.held, tick * 1e-9,
                          feedforward=applied.feedforward, tau_max=config.tau_max, method=config.method,
                          rtol=config.rtol, atol=config.atol)
    wall = time.perf_counter() - wall0
    figures = cycle_figures(p, plan, t_ns, q, qd, tau)
    return CycleRun(*figures, tau_peak, config.tau_max, saturated, plan.duration_ns * 1e-9 / wall, ref.t, ref.q, q,
                    tau, fb, held)


class CycleFigures(NamedTuple):
    """What a run of cycles is judged by, from its recorded series (:func:`cycle_figures`)."""

    cycle_time: float  # [s]
    cycles_per_minute: float
    rms_error: float  # |q − q_ref| over all ticks [m]
    max_error: float  # [m]
    placement_errors: tuple[float, ...]  # |q − B| at each place stamp [m]
    energy_per_cycle: float  # ∫ Σ |τ_j θ̇_j| dt per cycle, the actuators' absolute work [J]


def cycle_figures(p: DiamondParams, plan: CyclePlan, t_ns: np.ndarray, q: F64, qd: F64, tau: F64) -> CycleFigures:
    """The figures of a run from its series at the tick stamps ``t_ns`` (n,): measured q, q̇ (n, 2) and
    the applied τ (n, 2) held over each tick (the library's run or a recorded bag's).

    Raises:
        ParameterError: ``t_ns`` not the plan's tick grid from 0 (a place stamp missing).
    """
    tick = plan.config.tick_ns
    index = {int(stamp): k for k, stamp in enumerate(np.asarray(t_ns))}
    place = [stamp for stamp, kind in plan.events() if kind == 'place']
    missing = [stamp for stamp in place if stamp not in index]
    if missing:
        msg = f't_ns: the place stamps {missing} ns are not among the series\' stamps'
        raise ParameterError(msg)
    err = np.linalg.norm(q - plan.reference(np.asarray(t_ns)).q, axis=-1)
    B = np.array(plan.path.B)
    omega = ik_velocity(p, ik_position(p, q), qd)[:, (0, 2)]
    work = float(np.sum(np.abs(tau * omega)) * tick * 1e-9)
    cycle_time = plan.cycle_ns * 1e-9
    return CycleFigures(cycle_time, 60.0 / cycle_time, float(np.sqrt(np.mean(err**2))), float(err.max()),
                        tuple(float(np.linalg.norm(q[index[stamp]] - B)) for stamp in place),
                        work / plan.config.cycles)

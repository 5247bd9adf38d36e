"""One tick of the pick-and-place loop, shared by the library run and the graph's nodes [A].

The loop of :func:`~diamond_ros.core.pick_place.run_cycles` split as the graph splits it:

* :class:`CycleDrive` (the plant node's actuators): the plan's feedforward τ_ff of the tick,
  replayed within it (docs/decisions/diamond-cycle-feedforward.md: a drive interpolating the plan
  between commands), plus the controller's correction held over the tick, saturated at τ_max;
* :class:`CycleController` (the dynamics node): the correction at t_k — the joint PD on the
  measured state, plus, with the payload unknown, the online mass estimate's m̂ · Y(reference)
  (:class:`~diamond_ros.core.control.PayloadEstimator`) or the disturbance observer's estimate,
  from the motion measured over the last tick and the torque the drive applied over it;
* :func:`cycle_plan`: one plan per (robot, configuration) in a process (the nodes of one graph
  and the library share it).

The command a controller sends at t_k is τ_ff(t_k) + correction; the drive recovers the correction
as command − τ_ff(t_k) (docs/decisions/diamond-cycle-graph.md).

# code         meaning                                                      unit   shape
# correction   PD (+ estimate) held over a tick                             N·m    (2,)
# samples      τ_ff at SUBSTEPS + 1 points of the tick                      N·m    (m, 2)
"""

from __future__ import annotations

import dataclasses
import functools
from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.types import F64

from .control import DisturbanceObserver, JointPD, PayloadEstimator
from .params import DiamondParams
from .pick_place import SUBSTEPS, CubicFeedforward, CyclePlan, PickPlaceConfig, feedforward_tables, plan_cycles
from .plant import Feedforward
from .simulate import TorqueTable
from .trajectory import ReferencePoint

__all__ = ['CycleController', 'CycleDrive', 'TickTorque', 'cycle_plan']


#: PickPlaceConfig fields the planning does not read (the controller's and the integrator's)
_NOT_PLANNING = {'kp': 0.0, 'kd': 0.0, 'estimator': 'none', 'observer_tau_f': 0.0, 'feedforward_hold': 'cubic',
                 'method': 'DOP853', 'rtol': 1e-8, 'atol': 1e-10}


def cycle_plan(p: DiamondParams, config: PickPlaceConfig) -> CyclePlan:
    """:func:`~diamond_ros.core.pick_place.plan_cycles`, planned once per (robot, planning fields) in a
    process: the graph's nodes, which see different controller fields, share one plan."""
    return _plan(p, dataclasses.replace(config, **_NOT_PLANNING))._replace(config=config)  # type: ignore[arg-type]


@functools.lru_cache(maxsize=32)
def _plan(p: DiamondParams, config: PickPlaceConfig) -> CyclePlan:
    return plan_cycles(p, config)


class TickTorque(NamedTuple):
    """What the drive applies over one tick."""

    feedforward: Feedforward | None  # the in-tick τ_ff (None: 'zoh', all in ``held``)
    held: F64  # (2,) the torque held over the tick (correction, or the whole command with 'zoh') [N·m]
    start: F64  # (2,) the applied torque at the tick's start, saturated [N·m]
    mean: F64  # (2,) its mean over the tick, saturated [N·m]
    extreme: F64  # (2,) per actuator the applied sample of largest magnitude (signed) [N·m]
    saturated: bool  # a sample of the command beyond τ_max

    @property
    def peak(self) -> float:
        """max |τ| applied over the tick's samples [N·m]."""
        return float(np.abs(self.extreme).max())


class CycleDrive:
    """The actuators of a planned cycle: τ_ff of the plan within each tick, the correction held,
    saturation at τ_max (the plant integrates the same clipped torque)."""

    def __init__(self, p: DiamondParams, plan: CyclePlan) -> None:
        config = plan.config
        self.plan, self.tau_max, self.tick_ns = plan, config.tau_max, config.tick_ns
        self.t_ns = np.arange(plan.duration_ns // self.tick_ns + 1, dtype=np.int64) * self.tick_ns
        self.tables = feedforward_tables(p, plan, self.t_ns)  # (n, m, 2)
        self.sub_t: F64 = np.arange(SUBSTEPS + 1, dtype=np.float64) * (self.tick_ns // SUBSTEPS) * 1e-9
        self.hold = config.feedforward_hold
        vander = np.polynomial.polynomial.polyvander(self.sub_t, 3)
        self.vander: F64 = np.asarray(vander, dtype=np.float64)  # (m, 4)
        # every tick's cubic fitted once (batch), as CubicFeedforward.fit fits one
        self.coefs = CubicFeedforward.fit_all(self.sub_t, self.tables) if self.hold == 'cubic' else None

    def index(self, t_ns: int) -> int:
        """The tick of stamp ``t_ns`` (clamped to the plan's last)."""
        return min(max(int(t_ns) // self.tick_ns, 0), len(self.t_ns) - 1)

    def planned(self, t_ns: int) -> F64:
        """τ_ff(t_k) of the plan (2,) [N·m]: what a command carries besides the correction."""
        return np.asarray(self.tables[self.index(t_ns), 0], dtype=np.float64)

    def tick(self, t_ns: int, correction: F64) -> TickTorque:
        """The torque over the tick from ``t_ns`` under ``correction`` (2,)."""
        samples = self.tables[self.index(t_ns)]
        bound = self.tau_max
        if self.hold == 'zoh':
            commanded = (samples[0] + correction)[None]
            applied = np.clip(commanded, -bound, bound)
            return TickTorque(None, applied[0], applied[0], applied[0], applied[0],
                              bool(np.any(np.abs(commanded) > bound)))
        if self.coefs is not None:
            fit = CubicFeedforward(self.coefs[self.index(t_ns)], float(self.sub_t[-1]))
            feedforward: Feedforward = fit
            within = self.vander @ fit.coef + correction  # the cubic at the samples' times, as the drive applies it
        else:
            feedforward, within = TorqueTable(self.sub_t, samples), samples + correction
        applied = np.clip(within, -bound, bound)
        extreme = applied[np.argmax(np.abs(applied), axis=0), (0, 1)]
        return TickTorque(feedforward, np.asarray(correction, dtype=np.float64), applied[0],
                          np.trapezoid(applied, dx=1.0 / SUBSTEPS, axis=0), extreme,
                          bool(np.any(np.abs(within) > bound)))


class CycleController:
    """The correction of each tick (module docstring); stateful: call :meth:`correction` once a
    tick, in order, then :meth:`applied` with what the drive applied over that tick."""

    def __init__(self, p: DiamondParams, plan: CyclePlan, drive: CycleDrive | None = None) -> None:
        config = plan.config
        self.plan, self.config = plan, config
        self.drive = drive or CycleDrive(p, plan)
        dt = config.tick_ns * 1e-9
        self.pd = JointPD(config.kp, config.kd, p)
        known = dataclasses.replace(p, payload_mass=p.payload_mass + config.payload) if config.payload_known else p
        # the observer's model is the controller's: with the payload while it is held, if it knows it
        self.observers = (DisturbanceObserver(dt, config.observer_tau_f, p),
                          DisturbanceObserver(dt, config.observer_tau_f, known))
        self.estimator = PayloadEstimator(dt, p)
        self.estimating = config.estimator == 'payload' and not config.payload_known
        self.observing = config.estimator == 'observer'
        self.d_hat = np.zeros(2)
        self.sums = (0.0, 0.0)  # Σ Yᵀd, Σ YᵀY since the pick
        self.mass = 0.0  # the payload estimate m̂ [kg]
        self.last: tuple[F64, bool] | None = None  # the state measured at the previous tick, held then
        self.mean = np.zeros(2)  # the mean torque the drive applied over the previous tick

    def correction(self, t_ns: int, state: F64, ref: ReferencePoint) -> F64:
        """The correction (2,) [N·m] at tick ``t_ns`` from the measured state (x, y, ẋ, ẏ) and the reference."""
        state = np.asarray(state, dtype=np.float64)
        held = bool(self.plan.held(np.array([t_ns]))[0])
        out = self.pd(float(t_ns) * 1e-9, state[:2], state[2:], ref)
        if self.last is not None:
            previous, held_before = self.last
            if self.observing:  # the motion measured over the previous tick, under its mean torque
                self.d_hat = self.observers[int(held_before)].update(self.d_hat, self.mean, previous, state)
            if self.estimating and held and held_before:
                yd, yy = self.estimator.equation(self.mean, previous, state)
                self.sums = (self.sums[0] + yd, self.sums[1] + yy)
        if self.estimating and held and not (self.last is not None and self.last[1]):
            self.sums = (0.0, 0.0)  # a pick: a new payload
        self.last = (state, held)
        if self.observing:
            out = out + self.d_hat
        if self.estimating:
            self.mass = self.estimator.estimate(*self.sums) if held else 0.0
            if held:
                out = out + self.mass * self.estimator.regressor(np.asarray(ref.q), np.asarray(ref.qd),
                                                                 np.asarray(ref.qdd))
        return np.asarray(out, dtype=np.float64)

    def command(self, t_ns: int, state: F64, ref: ReferencePoint) -> F64:
        """The command (2,) [N·m] sent at t_k: τ_ff(t_k) + :meth:`correction`; the drive's
        application of it is recorded for the next tick's estimate."""
        correction = self.correction(t_ns, state, ref)
        self.applied(self.drive.tick(t_ns, correction).mean)
        return self.drive.planned(t_ns) + correction

    def applied(self, mean: F64) -> None:
        """The mean torque the drive applied over the tick just commanded."""
        self.mean = np.asarray(mean, dtype=np.float64)

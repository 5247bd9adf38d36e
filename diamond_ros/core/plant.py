"""One plant tick of the diamond robot: the forward dynamics integrated over [t, t + dt] (thesis §5.3).

State ``s = (x, y, ẋ, ẏ)``, ``ṡ = (q̇, q̈)`` with ``q̈ = forward_dynamics(p, q, q̇, τ(t))`` (thesis
§5.3.1 steps 2–6), τ held over the tick (zero-order hold, a digital drive) or linear to the next
command (first-order hold, Simulink's "From Workspace" of the thesis' open-loop replay). The tick
fails when the singularity margin falls below the stop value (docs/decisions/diamond-stop-on-margin.md).

:func:`step` is the readable form: ``scipy.integrate.solve_ivp`` with the numpy model and a
terminal margin event. :func:`step_fast` takes the same steps by stepping scipy's public solver
class itself with the float right-hand side of :mod:`diamond_ros.core.fast` (the plant node's
path: the diamond graph misses its real-time goal, docs/decisions/speed-graph-goals.md and
docs/decisions/speed-diamond-plant-step.md); the two are tested equal (``test/diamond/test_plant_step.py``).

# code       meaning                                            unit       shape
# state      (x, y, ẋ, ẏ)                                        m, m/s     (4,)
# tau        (τ2, τ4) at the start of the tick                  N·m        (2,)
# tau_end    (τ2, τ4) at its end (first-order hold), or None    N·m        (2,)
# feedforward  a torque table added over the tick, read at t0 + t  N·m       (m, 2)
# tau_max    actuator bound: the sum is clipped to ±tau_max      N·m        ()
# dt         tick                                               s          ()
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, OdeSolver, Radau, solve_ivp
from scipy.optimize import brentq

from closed_chain_sim.core.errors import ParameterError, ShapeError, SingularityError, UnreachableError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite

from .dynamics import forward_dynamics
from .fast import forward_dynamics_floats, margin_floats
from .ik import ik_position
from .lumped import lumped_inertia
from .params import DiamondParams
from .simulate import MarginEvent, margin

__all__ = ['SOLVERS', 'Feedforward', 'step', 'step_fast']

#: ``solve_ivp``'s method names and their public solver classes
SOLVERS: dict[str, type[OdeSolver]] = {c.__name__: c for c in (RK23, RK45, DOP853, Radau, BDF, LSODA)}
_EVENT_XTOL = 4.0 * np.finfo(np.float64).eps  # solve_ivp's tolerance on an event time


class Feedforward(Protocol):
    """A planned torque ``t -> (τ2, τ4)`` [N·m] added over a tick, and the integrator's step bound on it.

    ``max_step`` keeps the solver's steps within its smooth pieces (a table's kinks between steps).
    """

    @property
    def max_step(self) -> float:
        """Largest integrator step on it [s]."""
        ...

    def __call__(self, t: float) -> F64:
        """(τ2, τ4) at t [N·m]."""
        ...


class _Tick:
    """The checked arguments of one tick and the error it raises when the state leaves the margin."""

    def __init__(self, p: DiamondParams, state: object, tau: object, dt: float, method: str,
                 stop_margin: float | None, tau_end: object, margin_of: Callable[[DiamondParams, F64], float]) -> None:
        self.state, self.tau = as_array(state, 'state'), as_array(tau, 'tau')
        if self.state.shape != (4,) or self.tau.shape != (2,):
            msg = f'state, tau: expected (4,) and (2,), got {self.state.shape} and {self.tau.shape}'
            raise ShapeError(msg)
        check_finite(self.state, 'state')
        check_finite(self.tau, 'tau')
        if not (np.isfinite(dt) and dt > 0.0):
            msg = f'dt: expected > 0 s, got {dt!r}'
            raise ParameterError(msg)
        self.dt = float(dt)
        self.slope = np.zeros(2)
        if tau_end is not None:
            end = as_array(tau_end, 'tau_end')
            if end.shape != (2,):
                msg = f'tau_end: expected (2,), got {end.shape}'
                raise ShapeError(msg)
            check_finite(end, 'tau_end')
            self.slope = (end - self.tau) / self.dt
        if method not in SOLVERS:
            msg = f'method = {method!r}: expected one of {sorted(SOLVERS)}'
            raise ParameterError(msg)
        self.solver_class = SOLVERS[method]
        self.bound = p.singular_margin if stop_margin is None else float(stop_margin)
        ik_position(p, self.state[:2])  # raises UnreachableError if the start is already outside
        if margin_of(p, self.state[:2]) <= self.bound:
            raise self.fail(0.0, 'the start is within the margin')

    def fail(self, t: float, why: str) -> UnreachableError:
        s, tau = self.state, self.tau
        detail = (f'state left the workspace during a {self.dt:.6g} s step from q = ({s[0]:.6g}, '
                  f'{s[1]:.6g}) m, qd = ({s[2]:.6g}, {s[3]:.6g}) m/s, tau = ({tau[0]:.6g}, '
                  f'{tau[1]:.6g}) N m: singularity margin < {self.bound:.6g} after {t:.6g} s ({why})')
        return UnreachableError('diamond step', index=(), ratio=None, detail=detail)


def step(p: DiamondParams, state: F64, tau: F64, dt: float, *, rtol: float = 1e-10, atol: float = 1e-12,
         method: str = 'DOP853', stop_margin: float | None = None, tau_end: F64 | None = None,
         feedforward: Feedforward | None = None, t0: float = 0.0, tau_max: float | None = None) -> F64:
    """Advance ``state = (x, y, ẋ, ẏ)`` by one tick ``dt`` under a held or linear torque.

    Args:
        p: robot description.
        state: (4,) [m, m, m/s, m/s].
        tau: (τ2, τ4) [N·m], (2,), held over the tick (zero-order hold) ...
        tau_end: ... or, if given, the torque at the end of the tick: τ goes linearly from ``tau``
            to ``tau_end`` (first-order hold, as a sampled table replayed by Simulink's "From
            Workspace" block of thesis §5.3).
        dt: tick [s], > 0.
        rtol, atol, method: ``solve_ivp`` settings over [0, dt].
        feedforward: a planned torque replayed over the tick at times t0 + t (a drive that
            interpolates the planned feedforward between commands), added to the held command.
        t0: the tick's start on the feedforward's clock [s].
        tau_max: the actuators' bound: the torque is clipped to ±tau_max (saturation).
        stop_margin: the step fails when the singularity margin
            (docs/decisions/diamond-singularity-margin.md) falls below this during the tick;
            default ``p.singular_margin``. (Near the reach boundary the dynamics get stiff and an
            adaptive solver would crawl, so the margin, not the boundary itself, is the limit, as
            in :func:`~diamond_ros.core.simulate.simulate`.)

    Returns:
        The new state (4,).

    Raises:
        ShapeError: bad state / tau.
        ParameterError: dt not positive, unknown method.
        UnreachableError: the start is outside the workspace, or the step reaches the margin
            (the state, torque and tick are named).
    """
    tick = _Tick(p, state, tau, dt, method, stop_margin, tau_end, margin)

    def torque(t: float) -> F64:
        total = tick.tau + tick.slope * t + (0.0 if feedforward is None else feedforward(t0 + t))
        return total if tau_max is None else np.clip(total, -tau_max, tau_max)

    def rhs(t: float, s: F64) -> F64:
        try:
            qdd = forward_dynamics(p, s[:2], s[2:], torque(t))
        except (UnreachableError, SingularityError):
            return np.full(4, np.nan)  # a trial stage outside the workspace: the solver shrinks the step
        return np.concatenate((s[2:], qdd))

    sol = solve_ivp(rhs, (0.0, tick.dt), tick.state, method=method, rtol=rtol, atol=atol,
                    events=MarginEvent(p, tick.bound))
    if sol.status == 1:
        raise tick.fail(float(sol.t_events[0][0]), sol.message)
    if sol.status != 0:
        raise tick.fail(float(sol.t[-1]), sol.message)
    end: F64 = sol.y[:, -1]
    return end


def _margin_floats(p: DiamondParams, q: F64) -> float:
    return margin_floats(p, float(q[0]), float(q[1]))


def _crossing(event: Callable[[F64], float], solver: OdeSolver, t_old: float) -> float:
    """Where ``event`` crosses zero in the solver's last step [t_old, solver.t] (as solve_ivp locates it)."""
    dense = solver.dense_output()
    return float(brentq(lambda t: event(dense(t)), t_old, solver.t, xtol=_EVENT_XTOL, rtol=_EVENT_XTOL))


def step_fast(p: DiamondParams, state: F64, tau: F64, dt: float, *, rtol: float = 1e-10, atol: float = 1e-12,
              method: str = 'DOP853', stop_margin: float | None = None, tau_end: F64 | None = None,
              feedforward: Feedforward | None = None, t0: float = 0.0, tau_max: float | None = None) -> F64:
    """:func:`step`, taking the same integrator steps at less cost per tick (the plant node's path).

    The solver class of ``method`` is stepped directly (what ``solve_ivp`` runs, without its
    per-call set-up and the dense output it builds when events are given); the margin is tested
    after every accepted step, as ``solve_ivp`` tests events, and only on a stop is the dense output
    built and the crossing located with ``brentq`` at ``solve_ivp``'s tolerance. The right-hand side
    and the margin are the float forms of :mod:`diamond_ros.core.fast`. Arguments, result and
    errors as :func:`step`.
    """
    tick = _Tick(p, state, tau, dt, method, stop_margin, tau_end, _margin_floats)
    (tau2, tau4), (k2, k4) = tick.tau.tolist(), tick.slope.tolist()

    bound = math.inf if tau_max is None else float(tau_max)
    lumped = lumped_inertia(p)

    def rhs(t: float, s: F64) -> F64:
        x, y, xd, yd = s.tolist()
        t = float(t)
        t2, t4 = tau2 + k2 * t, tau4 + k4 * t
        if feedforward is not None:
            f2, f4 = feedforward(t0 + t).tolist()
            t2, t4 = t2 + f2, t4 + f4
        t2, t4 = min(max(t2, -bound), bound), min(max(t4, -bound), bound)
        qdd = forward_dynamics_floats(p, x, y, xd, yd, t2, t4, L=lumped)
        if qdd is None:  # a stage outside the workspace or singular: NaN makes the solver reject the step
            return np.full(4, np.nan)
        return np.array((xd, yd, *qdd))

    def event(s: F64) -> float:
        return _margin_floats(p, s) - tick.bound

    # a table's kinks between steps, not inside one (else the solver rejects step after step); a
    # feedforward smooth over the whole tick leaves the steps to the solver
    spacing = {}
    if feedforward is not None and feedforward.max_step < tick.dt:
        spacing = {'first_step': feedforward.max_step, 'max_step': feedforward.max_step}
    solver = tick.solver_class(rhs, 0.0, tick.state, tick.dt, rtol=rtol, atol=atol, **spacing)
    while solver.status == 'running':
        t_old = solver.t
        message = solver.step()
        if solver.status == 'failed':
            raise tick.fail(solver.t, message or 'the solver failed')
        if event(solver.y) <= 0.0:  # the margin fell below the stop value in this step
            raise tick.fail(_crossing(event, solver, t_old), 'A termination event occurred.')
    end: F64 = solver.y
    return end

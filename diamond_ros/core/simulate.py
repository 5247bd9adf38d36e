"""Forward simulation of the diamond robot (García Gálvez 2008, §5.3 and Appendix C: the Simulink simulator).

State ``s = (x, y, ẋ, ẏ)``; ``ṡ = (q̇, q̈)`` with ``q̈ = forward_dynamics(p, q, q̇, τ)`` (thesis §5.3.1).
The torque is a callable of time (exact feedforward) or a :class:`TorqueTable` (sampled, linear
interpolation, like Simulink's "From Workspace" blocks "Par 2" / "Par 4"), plus an optional
feedback controller (:mod:`diamond_ros.core.control`). A terminal event stops the run cleanly
when the state approaches the workspace boundary or a singularity (docs/decisions/diamond-stop-on-margin.md).

# code     thesis     meaning                                              unit     shape
# t        t          time                                                 s        (N,)
# state    —          (x, y, ẋ, ẏ)                                          m, m/s   (4,)
# q, qd    q, q̇       tool point, velocity                                 m, m/s   (N, 2)
# tau      τ2, τ4     actuator torques (CCW positive)                       N·m      (2,) / (N, 2)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple, Protocol

import numpy as np
from scipy.integrate import solve_ivp

from closed_chain_sim.core.errors import ParameterError, ShapeError, SingularityError, UnreachableError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite, check_shape

from .dynamics import forward_dynamics, inverse_dynamics
from .fk import singularity_margins
from .ik import ik_position, reach_slack
from .params import DiamondParams

if TYPE_CHECKING:
    from .trajectory import ReferencePoint, SemiEllipse


__all__ = [
    'Controller',
    'MarginEvent',
    'SimResult',
    'TorqueTable',
    'feedforward',
    'margin',
    'simulate',
]

DEFAULT_MAX_STEP = 0.01  # [s] keeps every torque-table interval and the stop event resolved


class Controller(Protocol):
    """Feedback law: ``tau_fb = controller(t, q, qd, ref)``, added to the feedforward torque."""

    def __call__(self, t: float, q: F64, qd: F64, ref: ReferencePoint) -> F64: ...


@dataclass(frozen=True)
class TorqueTable:
    """Sampled torque history, linearly interpolated (Simulink "From Workspace").

    Why: docs/decisions/diamond-torque-replay.md.

    Before ``t[0]`` and after ``t[-1]`` the end values are held [A] (Simulink's default would
    extrapolate linearly; holding is the safe choice for a rest-to-rest trajectory).

    Attributes:
        t: sample times [s], (N,), strictly increasing, N >= 2.
        tau: torques (τ2, τ4) [N·m], (N, 2).
    """

    t: F64
    tau: F64

    def __post_init__(self) -> None:
        """Validate shapes, finiteness and monotonic time."""
        t = as_array(self.t, 't')
        tau = as_array(self.tau, 'tau')
        check_shape(tau, (2,), 'tau')
        if t.ndim != 1 or tau.ndim != 2 or tau.shape[0] != t.shape[0] or t.shape[0] < 2:
            msg = f'TorqueTable: expected t (N,) and tau (N, 2) with N >= 2, got {t.shape} and {tau.shape}'
            raise ShapeError(msg)
        check_finite(t, 't')
        check_finite(tau, 'tau')
        if np.any(np.diff(t) <= 0.0):
            k = int(np.argmax(np.diff(t) <= 0.0))
            msg = f'TorqueTable: t must be strictly increasing; t[{k}] = {t[k]:.6g} >= t[{k + 1}] = {t[k + 1]:.6g}'
            raise ShapeError(msg)
        object.__setattr__(self, 't', t)
        object.__setattr__(self, 'tau', tau)

    @property
    def max_step(self) -> float:
        """The smallest spacing of the table [s] (an integrator's step bound: its kinks between steps)."""
        return float(np.min(np.diff(self.t)))

    def __call__(self, t: float) -> F64:
        """Torque (2,) at time t [N·m]."""
        return np.array([np.interp(t, self.t, self.tau[:, 0]), np.interp(t, self.t, self.tau[:, 1])])

    @classmethod
    def from_function(cls, torque: Callable[[F64], F64], t: F64) -> TorqueTable:
        """Tabulate a vectorised torque function ``torque(t (N,)) -> (N, 2)`` at times t."""
        t = as_array(t, 't')
        return cls(t, np.asarray(torque(t), dtype=np.float64))

    @classmethod
    def from_trajectory(cls, p: DiamondParams, traj: SemiEllipse, dt: float = 0.01) -> TorqueTable:
        """Ideal torques ``inverse_dynamics`` along ``traj`` every ``dt`` s (thesis §5.2.2 output)."""
        if not dt > 0.0:
            msg = f'dt: expected > 0 s, got {dt!r}'
            raise ParameterError(msg)
        n = round(traj.duration / dt) + 1
        t = traj.time_grid(n)
        ref = traj.sample(t)
        return cls(t, inverse_dynamics(p, ref.q, ref.qd, ref.qdd))


def feedforward(p: DiamondParams, traj: SemiEllipse) -> Callable[[float], F64]:
    """Exact feedforward ``t -> inverse_dynamics(p, ref(t))`` (τ evaluated at every solver stage)."""

    def torque(t: float) -> F64:
        ref = traj.sample(t)
        return inverse_dynamics(p, ref.q, ref.qd, ref.qdd)

    return torque


class SimResult(NamedTuple):
    """Outcome of :func:`simulate`."""

    t: F64        # (N,) [s]
    q: F64        # (N, 2) [m]
    qd: F64       # (N, 2) [m/s]
    status: str   # 'ok' | 'ik_infeasible' (stopped by the workspace/singularity event) | 'failed'
    message: str  # human-readable; names the stop time for 'ik_infeasible'


def margin(p: DiamondParams, q: F64) -> float:
    """min(type I, type II) singularity margin at one point q (2,); the reach slack (≤ 0) outside.

    ``min(reach_slack)`` where that is ≤ 0 (on or outside the workspace boundary), else the smaller
    of :func:`~diamond_ros.core.fk.singularity_margins` (docs/decisions/diamond-singularity-margin.md, §2.19).
    """
    slack = float(min(reach_slack(p, q)))
    if slack <= 0.0:
        return slack
    return float(min(singularity_margins(p, ik_position(p, q))))


@dataclass(frozen=True)
class MarginEvent:
    """``solve_ivp`` event: the singularity margin falls below ``bound`` (terminal, falling only)."""

    p: DiamondParams
    bound: float
    terminal: bool = True
    direction: float = -1.0

    def __call__(self, t: float, s: F64) -> float:
        """Margin minus the stop value at the state s (the event function of time t, state s)."""
        del t  # the margin depends on the state only
        return margin(self.p, s[:2]) - self.bound


def simulate(
    p: DiamondParams,
    q0: F64,
    qd0: F64,
    t_end: float,
    torque: Callable[[float], F64] | TorqueTable | None,
    *,
    controller: Controller | None = None,
    reference: SemiEllipse | None = None,
    method: str = 'DOP853',
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float = DEFAULT_MAX_STEP,
    t_eval: F64 | None = None,
    stop_margin: float | None = None,
) -> SimResult:
    """Integrate the forward dynamics from (q0, q̇0) over [0, t_end] (thesis §5.3).

    Integrator defaults: docs/decisions/diamond-integrator.md.

    τ(t) = torque(t) + controller(t, q, q̇, reference.sample(t)).

    Args:
        p: robot description.
        q0, qd0: initial tool point [m] and velocity [m/s], (2,).
        t_end: final time [s], > 0.
        torque: feedforward, a callable ``t -> (2,)``, a :class:`TorqueTable`, or None (zero).
        controller: optional feedback law; needs ``reference``.
        reference: the trajectory the controller tracks.
        method, rtol, atol, max_step, t_eval: passed to ``scipy.integrate.solve_ivp``.
        stop_margin: the run stops (status 'ik_infeasible') when the smaller singularity margin
            (docs/decisions/diamond-singularity-margin.md) falls below this; default ``p.singular_margin``. Stage points
            outside the workspace make the solver reject and shrink the step, so the stop is located
            exactly.

    Returns:
        SimResult; with ``t_eval`` the stop point is appended after the last requested time.

    Raises:
        ParameterError: bad t_end / stop_margin, or a controller without a reference.
        ShapeError: bad q0, qd0.
        UnreachableError, SingularityError: the initial state is already infeasible.
    """
    q0, qd0 = as_array(q0, 'q0'), as_array(qd0, 'qd0')
    for a, name in ((q0, 'q0'), (qd0, 'qd0')):
        if a.shape != (2,):
            msg = f'{name}: expected (2,), got {a.shape}'
            raise ShapeError(msg)
        check_finite(a, name)
    if not (np.isfinite(t_end) and t_end > 0.0):
        msg = f't_end: expected > 0 s, got {t_end!r}'
        raise ParameterError(msg)
    if controller is not None and reference is None:
        msg = 'reference: a controller needs the reference trajectory it tracks'
        raise ParameterError(msg)
    bound = p.singular_margin if stop_margin is None else float(stop_margin)
    if not 0.0 < bound < 1.0:
        msg = f'stop_margin: expected in (0, 1), got {stop_margin!r}'
        raise ParameterError(msg)
    m0 = margin(p, q0)
    if m0 <= bound:
        ik_position(p, q0)  # raises UnreachableError when outside the workspace
        msg = f'initial state q0 = {tuple(q0)}: singularity margin {m0:.6g} <= stop_margin {bound:.6g}'
        raise SingularityError(msg)

    def tau_at(t: float, q: F64, qd: F64) -> F64:
        tau = np.zeros(2) if torque is None else np.asarray(torque(t), dtype=np.float64)
        if controller is not None and reference is not None:  # (a controller without one is refused above)
            tau = tau + controller(t, q, qd, reference.sample(t))
        return tau

    def rhs(t: float, s: F64) -> F64:
        q, qd = s[:2], s[2:]
        try:
            qdd = forward_dynamics(p, q, qd, tau_at(t, q, qd))
        except (UnreachableError, SingularityError):
            return np.full(4, np.nan)  # a rejected trial stage: the solver shrinks the step
        return np.concatenate((qd, qdd))

    stop = MarginEvent(p, bound)
    sol = solve_ivp(rhs, (0.0, float(t_end)), np.concatenate((q0, qd0)), method=method, rtol=rtol,
                    atol=atol, max_step=max_step, t_eval=t_eval, events=stop)
    t, y = sol.t, sol.y.T
    if sol.status == 1:
        te, ye = float(sol.t_events[0][0]), sol.y_events[0][0]
        if t_eval is not None and (t.size == 0 or t[-1] < te):
            t, y = np.append(t, te), np.vstack((y, ye))
        status = 'ik_infeasible'
        message = (f'stopped at t = {te:.6g} s: singularity margin fell below stop_margin = {bound:.6g} '
                   f'at q = ({ye[0]:.6g}, {ye[1]:.6g}) m (workspace boundary or type II singularity)')
    elif sol.status == 0:
        status, message = 'ok', f'reached t_end = {t_end:.6g} s ({sol.nfev} evaluations)'
    else:
        status, message = 'failed', f'solver failed at t = {t[-1]:.6g} s: {sol.message}'
    return SimResult(t, y[:, :2], y[:, 2:], status, message)

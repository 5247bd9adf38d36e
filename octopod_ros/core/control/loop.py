"""The closed loop in the library: plan → balance controller → MuJoCo plant, tick by tick.

The same per-tick calls a graph makes (the plant's state at t_k is read before the command of tick
k, :meth:`~octopod_ros.core.plant.OctopodPlant.measure`; the controller's
:meth:`~.controller.BalanceController.step`; the plant's step under that command), so a run here
gives the arrays a graph run records — :class:`~octopod_ros.core.plant.metrics.PlantRun` for
:func:`~octopod_ros.core.plant.metrics.plant_metrics` — plus the controller's own report per tick.
For tuning, sweeps and the goals of docs/octopod-balance.md; the baseline controller (the plan's
feedforward + joint PD) runs through the same loop for comparison.

# code       meaning                                                      unit  shape
# status     controller status per tick: 0 ok, 1 relaxed, 2 infeasible    —     (N,)
# active     stance feet at the edge of their friction cone                —     (N, 8)
# delta_nu   what the QP gave up of the desired motion                      mixed (N, 9)
# feet       measured foot tips                                             m     (N, 8, 3)
# stance     the QP's stance set (touchdown rules; the plan's for the baseline)  —  (N, 8)
# early, late, bottomed, support  the touchdown rules' feet (landing.py)  —     (N, 8)

The controller gets the plant's contact reports of the ticks before (a foot carrying force at
t_k−1 or t_k−2, what a node has received when it computes tick k: :func:`debounced`, so a landing
foot's one-tick bounce does not end its stance); the first two ticks take the plan's stance:
the robot is placed on the ground unloaded, so the report of tick 0 holds only what its first
internal step loaded.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from ..dynamics.walk_contact import plan_normals
from ..dynamics.walk_dynamics import walk_dynamics, walk_joints
from ..model import OctopodModel, as_model
from ..params import ACTUATED_INDEX, OctopodParams
from ..planning.plan import Plan
from ..plant.ground import Ground
from ..plant.metrics import PlantRun, plant_metrics, recovery_time
from ..plant.plant import OctopodPlant, PlantCommand
from ..plant.settings import DriveGains, PlantSettings
from .controller import BalanceController, ControlOutput
from .reference import reference_at, swing_phase
from .wbc import STATUSES

__all__ = ['CONTACT_DEBOUNCE', 'CONTROLLERS', 'BalanceRun', 'balance_metrics', 'debounced', 'run_closed_loop']

CONTACT_DEBOUNCE = 2
"""Ticks of contact reports a foot counts as down over (:func:`debounced`)."""

CONTROLLERS = ('balance', 'baseline')
"""``'balance'``: :class:`~.controller.BalanceController`; ``'baseline'``: the plan's minimum-norm
feedforward with joint PD on the plan's IK (the plant graph's ``closed_loop``)."""


class BalanceRun(NamedTuple):
    """A closed-loop run (time = leading axis).

    Attributes:
        run: the recorded arrays (:class:`~octopod_ros.core.plant.metrics.PlantRun`).
        status: (N,) controller status codes (index into :data:`~.wbc.STATUSES`; 0 for the baseline).
        active: (N, 8) stance feet at the edge of their friction cone in the controller's solution.
        delta_nu: (N, 9) relaxation of the desired motion.
        feet: (N, 8, 3) measured foot tips [m].
        stance: (N, 8) the controller's stance set (the plan's for the baseline).
        early, late, bottomed, support: (N, 8) the touchdown rules' feet (all False for the baseline).
        messages: the controller's non-empty messages, in tick order.
        wall: (N,) wall time of each controller step [s] (not part of the result's bits).
        failure: '' or the message of the error that stopped the run (the tick is named).
    """

    run: PlantRun
    status: NDArray[np.int64]
    active: NDArray[np.bool_]
    delta_nu: F64
    feet: F64
    stance: NDArray[np.bool_]
    early: NDArray[np.bool_]
    late: NDArray[np.bool_]
    bottomed: NDArray[np.bool_]
    support: NDArray[np.bool_]
    messages: tuple[str, ...]
    wall: F64
    failure: str


def run_closed_loop(model: OctopodModel | OctopodParams, plan: Plan, *, controller: str = 'balance',
                    balance: BalanceController | None = None, settings: PlantSettings | None = None,
                    gains: DriveGains | None = None, ground: Ground | None = None, ticks: int | None = None,
                    name: str = 'run',
                    on_tick: Callable[[int, ControlOutput | None], None] | None = None) -> BalanceRun:
    """Run ``plan`` through the plant with ``controller`` for ``ticks`` ticks (default: all).

    Args:
        model: the robot the controller believes in (the plant is built from the same description).
        plan: the walk.
        controller: :data:`CONTROLLERS`.
        balance: the balance controller (default ``BalanceController(model)``).
        settings, gains: the plant's engine/contact settings (disturbances included) and drive gains.
        ground: the plant's ground (default: the plan's surface, ``plan_ground``; e.g. with
            unmodelled bumps).
        ticks: how many ticks to run.
        name: the run's name in the metrics.
        on_tick: called after every tick with (k, the controller's output or None for the baseline).

    Returns:
        :class:`BalanceRun`; a run stopped by a failing tick (the plant diverged, the controller
        could not solve the measured state) is cut there, with ``failure`` saying why and where.

    Raises:
        ParameterError: unknown controller or ticks out of range.
    """
    if controller not in CONTROLLERS:
        msg = f'controller = {controller!r}: expected one of {list(CONTROLLERS)}'
        raise ParameterError(msg)
    n = plan.n if ticks is None else ticks
    if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= plan.n:
        msg = f'ticks = {ticks!r}: expected an integer in 2..{plan.n}'
        raise ParameterError(msg)
    model = as_model(model)
    ik, rates = walk_joints(model, plan)
    normals = plan_normals(plan)
    phase = swing_phase(plan.stance)
    plant = OctopodPlant.from_plan(model.params, plan, settings, gains, ground=ground)
    ctl = balance if balance is not None else BalanceController(model)
    tau_plan = walk_dynamics(model, plan, static=False).solution if controller == 'baseline' else None
    rec = {k: [] for k in ('x', 'R', 'in_contact', 'force', 'slip', 'F07', 'tau', 'effort', 'feet')
           }  # type: dict[str, list[F64]]
    feet_sets = np.zeros((5, n, 8), dtype=bool)  # stance set, early, late, bottomed, support
    feet_sets[0] = plan.stance[:n]
    contact = None
    status = np.zeros(n, dtype=np.int64)
    active = np.zeros((n, 8), dtype=bool)
    delta = np.zeros((n, 9))
    wall = np.zeros(n)
    messages: list[str] = []
    failure = ''
    done = 0
    for k in range(n):
        try:
            if tau_plan is None:
                ref = reference_at(plan, ik, rates, normals, k, phase)
                t0 = time.perf_counter()
                out = ctl.step(ref, plant.measure()._replace(contact=contact))
                wall[k] = time.perf_counter() - t0
                cmd = PlantCommand(out.tau_ff, out.q_ref, out.qd_ref)
                F07 = out.F07
                status[k], active[k], delta[k] = STATUSES.index(out.status), out.active, out.delta_nu
                feet_sets[:, k] = out.feet.stance, out.feet.early, out.feet.late, out.feet.bottomed, out.feet.support
                if out.message:
                    messages.append(out.message)
            else:
                out = None
                cmd = PlantCommand(tau_plan.tau[k].reshape(24), ik.theta[k][:, ACTUATED_INDEX].reshape(24),
                                   rates.theta_dot[k][:, ACTUATED_INDEX].reshape(24))
                F07 = tau_plan.F07[k]
            sample = plant.step(cmd)
        except ValueError as err:  # ControlError, SimulationError (both ValueErrors): the run stops here
            failure = f'tick {k} (t = {plan.t[k]:.3f} s): {err}'
            break
        for key, value in (('x', sample.x), ('R', sample.R), ('in_contact', sample.in_contact),
                           ('force', sample.contact_force), ('slip', sample.slip), ('F07', F07),
                           ('tau', cmd.tau_ff), ('effort', sample.effort), ('feet', sample.feet)):
            rec[key].append(np.asarray(value))
        contact = debounced(rec['in_contact']) if k >= 1 else None
        done = k + 1
        if on_tick is not None:
            on_tick(k, out)
    sl = slice(0, done)
    run = PlantRun(name=name, t=np.asarray(plan.t[sl]), x_plan=np.asarray(plan.x[sl]), R_plan=np.asarray(plan.R[sl]),
                   x_meas=np.array(rec['x']), R_meas=np.array(rec['R']), stance=np.asarray(plan.stance[sl]),
                   in_contact=np.array(rec['in_contact'], dtype=bool), force=np.array(rec['force']),
                   slip=np.array(rec['slip']), F07=np.array(rec['F07']), tau_cmd=np.array(rec['tau']),
                   effort=np.array(rec['effort']))
    return BalanceRun(run=run, status=status[sl], active=active[sl], delta_nu=delta[sl],
                      feet=np.array(rec['feet']).reshape(done, 8, 3), stance=feet_sets[0, sl], early=feet_sets[1, sl],
                      late=feet_sets[2, sl], bottomed=feet_sets[3, sl], support=feet_sets[4, sl],
                      messages=tuple(messages), wall=wall[sl],
                      failure=failure)


def debounced(reports: Sequence[ArrayLike], ticks: int = CONTACT_DEBOUNCE) -> NDArray[np.bool_]:
    """The contact report the controller gets: a foot is down if the plant reported it down on any
    of the last ``ticks`` ticks (a landing foot's one-tick bounce does not end its stance)."""
    return np.asarray(np.asarray(reports[-ticks:], dtype=bool).any(axis=0), dtype=bool)


def balance_metrics(result: BalanceRun, *, normal: ArrayLike = (0.0, 0.0, 1.0), push_start: float | None = None
                    ) -> dict[str, float]:
    """:func:`~octopod_ros.core.plant.metrics.plant_metrics` of the run, plus the controller's figures.

    Extra keys: ``relaxed_ticks``, ``infeasible_ticks`` (the QP's status), ``active_friction_ticks``
    (ticks with a stance foot at the edge of its cone), ``active_friction_feet`` (foot-ticks),
    ``recovery_time`` (with ``push_start``: :func:`~octopod_ros.core.plant.metrics.recovery_time`
    [s]), ``controller_median`` (wall time of a controller step [s]; not part of the run's bits),
    ``failed`` (1.0 if the run stopped early).
    """
    out = plant_metrics(result.run, normal=normal)
    out['relaxed_ticks'] = float(np.count_nonzero(result.status == STATUSES.index('relaxed')))
    out['infeasible_ticks'] = float(np.count_nonzero(result.status == STATUSES.index('infeasible')))
    out['active_friction_ticks'] = float(np.count_nonzero(result.active.any(axis=1)))
    out['active_friction_feet'] = float(np.count_nonzero(result.active))
    out['controller_median'] = float(np.median(result.wall)) if result.wall.size else 0.0
    out['failed'] = float(bool(result.failure))
    if push_start is not None:
        out['recovery_time'] = recovery_time(result.run, push_start)
    return out

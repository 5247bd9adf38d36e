"""How a plant run ends: completed, fell, left its workspace, or diverged.

The thesis plans a walk that stays statically balanced (Silva Rico 2009, ch. IV: the CG inside
the support polygon at every instant); the plant only executes it. When the drives cannot follow
(a walk squeezed into too short a time, effort limits too small to hold the body, a push too
strong) the MuJoCo robot falls, and a run that goes on after that measures nothing of the walk.
A tick's measured state is judged against the plan of the same tick (docs/decisions/
octopod-plant-outcomes.md):

* **diverged**: a non-finite state, or a module CG faster than ``max_speed`` (the integration
  blew up: a smaller step, ``--internal-rate-hz``, is the parameter to change);
* **fell**: a module's roll or pitch relative to its planned frame beyond ``max_tilt``
  (``orientation_errors`` of :mod:`.metrics`), its CG more than ``max_drop`` below the planned
  height, or fewer than ``min_feet`` feet in contact for ``low_contact_time`` on end;
* **left the workspace**: module 1's CG more than ``max_offset`` from its planned position in
  the horizontal plane (the robot slid or was pushed away while upright);
* **completed**: none of these up to the last tick.

The first tick that meets a criterion ends the run (the checks in the order above).

# code             meaning                                                       unit   shape
# t                tick times                                                    s      (N,)
# x_plan, x_meas   module CG positions, planned / measured, world axes           m      (N, 2, 3)
# R_plan, R_meas   module frames, planned / measured                             —      (N, 2, 3, 3)
# in_contact       feet carrying a normal force                                  —      (N, 8)
# v                module CG velocities, measured                                m/s    (N, 2, 3)
# tilt             max(|roll|, |pitch|) of each module vs its planned frame      rad    (N, 2)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from .metrics import orientation_errors
from .settings import PlantSettings

__all__ = [
    'OUTCOMES',
    'Criteria',
    'FallLimits',
    'Outcome',
    'OutcomeWatch',
    'check_step',
    'criteria',
    'first_outcome',
    'judge',
    'tilts',
]

OUTCOMES = ('completed', 'fell', 'left_workspace', 'diverged')
#: the parameter that changes a diverging integration (its command-line option)
DIVERGED_OPTION = '--internal-rate-hz'


def check_step(internal_rate_hz: float, settings: PlantSettings | None = None) -> None:
    """Refuse a MuJoCo step that cannot resolve the contact and loop constraints (it diverges or
    sinks the feet: a run that could only fall), before anything is built.

    Raises:
        ParameterError: naming ``internal_rate_hz`` and its valid range (>= 2 steps per constraint
            time constant, MuJoCo's bound).
    """
    s = settings or PlantSettings()
    tau = min(s.contact_solref[0], s.loop_solref[0])
    if internal_rate_hz * tau < 2.0:
        step = 1.0 / internal_rate_hz
        msg = (f'internal_rate_hz = {internal_rate_hz:g} Hz is too low: its MuJoCo step of {step:.3g} s '
               f'must be at most half the contact time constant {tau:g} s; valid '
               f'range: internal_rate_hz >= {2.0 / tau:g} Hz (and a whole number of steps per tick)')
        raise ParameterError(msg)


@dataclass(frozen=True)
class FallLimits:
    """Where a run stops counting as a walk (module docstring).

    Raises:
        ParameterError: a bound that is not positive (``min_feet``: 0..8).
    """

    max_tilt: float = 0.6            # [rad] roll or pitch vs the planned frame (about 34 deg)
    max_drop: float = 0.1            # [m] CG below its planned height
    min_feet: int = 3                # feet in contact at least ...
    low_contact_time: float = 0.2    # [s] ... but for this long on end
    max_offset: float = 1.0          # [m] module 1 from its planned position, horizontally
    max_speed: float = 20.0          # [m/s] a module CG faster than this: diverged

    def __post_init__(self) -> None:
        for name in ('max_tilt', 'max_drop', 'low_contact_time', 'max_offset', 'max_speed'):
            if not getattr(self, name) > 0.0:
                msg = f'fall limit {name} = {getattr(self, name)!r}: must be > 0'
                raise ParameterError(msg)
        if not 0 <= self.min_feet <= 8:
            msg = f'fall limit min_feet = {self.min_feet!r}: must be within 0..8'
            raise ParameterError(msg)


class Outcome(NamedTuple):
    """The end of a run: ``kind`` (:data:`OUTCOMES`), the tick index and time, and what was seen."""

    kind: str
    tick: int
    t: float
    module: int                # 1 or 2 (0 for completed)
    tilt: float                # [rad] that module's max(|roll|, |pitch|)
    drop: float                # [m] its CG below plan
    feet: int                  # feet in contact
    message: str

    def values(self) -> dict[str, str]:
        """Key-value pairs for a ``/diagnostics`` status."""
        return {'outcome': self.kind, 't': f'{self.t:.3f}', 'module': str(self.module),
                'tilt_deg': f'{np.degrees(self.tilt):.1f}', 'drop_m': f'{self.drop:.3f}',
                'feet_in_contact': str(self.feet)}


def tilts(R_plan: F64, R_meas: F64) -> F64:
    """(..., 2) max(|roll|, |pitch|) of each module frame vs its planned frame [rad] (batch over
    the leading axes)."""
    err = orientation_errors(R_plan, R_meas)
    return np.asarray(np.max(np.abs(err[..., :2]), axis=-1), dtype=np.float64)


class Criteria(NamedTuple):
    """What the outcome is judged on, per tick (leading axes as the inputs')."""

    finite: NDArray[np.bool_]   # (...,) the measured state is finite
    tilt: F64                   # (..., 2) [rad]
    drop: F64                   # (..., 2) [m] CG below plan
    speed: F64                  # (...,) [m/s] the faster module CG
    feet: NDArray[np.int_]      # (...,) feet in contact
    offset: F64                 # (...,) [m] module 1 from plan, horizontally


def criteria(x_plan: F64, R_plan: F64, x_meas: F64, R_meas: F64, in_contact: NDArray[np.bool_], v: F64) -> Criteria:
    """The per-tick quantities of the module docstring (batch over the leading axes; a
    non-finite state gives ``finite`` False and neutral values elsewhere)."""
    finite = np.asarray(np.isfinite(x_meas).all(axis=(-2, -1)) & np.isfinite(R_meas).all(axis=(-3, -2, -1))
                        & np.isfinite(v).all(axis=(-2, -1)))
    R_safe = np.where(finite[..., None, None, None], R_meas, R_plan)
    x_safe = np.where(finite[..., None, None], x_meas, x_plan)
    speed = np.linalg.norm(np.where(finite[..., None, None], v, 0.0), axis=-1).max(axis=-1)
    return Criteria(finite, tilts(R_plan, R_safe), x_plan[..., 2] - x_safe[..., 2], speed,
                    np.count_nonzero(in_contact, axis=-1),
                    np.linalg.norm(x_safe[..., 0, :2] - x_plan[..., 0, :2], axis=-1))


def first_outcome(t: F64, x_plan: F64, R_plan: F64, x_meas: F64, R_meas: F64, in_contact: NDArray[np.bool_],
                  v: F64, limits: FallLimits | None = None) -> Outcome:
    """The outcome of a whole run on its tick grid ``t`` (N,) (module docstring)."""
    limits = limits or FallLimits()
    c = criteria(x_plan, R_plan, x_meas, R_meas, in_contact, v)
    low_for = 0.0
    for k in range(len(t)):
        dt = float(t[k] - t[k - 1]) if k else 0.0
        low_for = low_for + dt if c.feet[k] < limits.min_feet and k else 0.0
        out = judge(k, float(t[k]), Criteria(*(a[k] for a in c)), low_for, limits)
        if out is not None:
            return out
    return Outcome('completed', len(t) - 1, float(t[-1]) if len(t) else 0.0, 0,
                   float(c.tilt.max(initial=0.0)), float(c.drop.max(initial=0.0)),
                   int(c.feet[-1]) if len(t) else 0, 'completed')


def judge(k: int, t: float, c: Criteria, low_for: float, limits: FallLimits) -> Outcome | None:
    """The outcome that tick ``k`` (at ``t`` [s], criteria ``c`` of that tick, too few feet down
    for ``low_for`` [s] on end) ends the run with, or None."""
    j = int(np.argmax(np.maximum(c.tilt / limits.max_tilt, c.drop / limits.max_drop)))
    tilt, drop, feet = float(c.tilt[j]), float(c.drop[j]), int(c.feet)
    seen = (f'(tilt {np.degrees(tilt):.1f} deg, CG {abs(drop):.3f} m {"below" if drop >= 0 else "above"} plan, '
            f'{feet} of 8 feet in contact)')
    if not c.finite or c.speed > limits.max_speed:
        speed = 'is not finite' if not c.finite else f'moves at {float(c.speed):.1f} m/s (> {limits.max_speed:g})'
        msg = f'diverged at t = {t:.3f} s: the plant state {speed}: raise {DIVERGED_OPTION} (a smaller MuJoCo step)'
        return Outcome('diverged', k, t, 0, tilt, drop, feet, msg)
    low = feet < limits.min_feet and low_for >= limits.low_contact_time - 1e-9
    if tilt > limits.max_tilt or drop > limits.max_drop or low:
        why = (f'tilted {np.degrees(tilt):.1f} deg' if tilt > limits.max_tilt else
               f'sank {drop:.3f} m below its planned height' if drop > limits.max_drop else
               f'stood on {feet} feet for {low_for:.2f} s (< {limits.min_feet})')
        return Outcome('fell', k, t, j + 1, tilt, drop, feet, f'fell at t = {t:.3f} s: module {j + 1} {why} {seen}')
    if c.offset > limits.max_offset:
        msg = (f'left the workspace at t = {t:.3f} s: module 1 is {float(c.offset):.2f} m from its planned position '
               f'(> {limits.max_offset:g} m)')
        return Outcome('left_workspace', k, t, 1, tilt, drop, feet, msg)
    return None


class OutcomeWatch:
    """:func:`first_outcome` tick by tick (the plant node's form): :meth:`update` returns the
    outcome at the first tick that ends the run, then keeps returning it."""

    def __init__(self, limits: FallLimits | None = None) -> None:
        self.limits = limits or FallLimits()
        self.tick, self.low_for = 0, 0.0
        self.t_last: float | None = None
        self.outcome: Outcome | None = None

    def update(self, t: float, x_plan: F64, R_plan: F64, x_meas: F64, R_meas: F64, in_contact: NDArray[np.bool_],
               v: F64) -> Outcome | None:
        """Judge one tick at ``t`` [s] (arrays without the time axis); None while the run goes on."""
        if self.outcome is None:
            c = criteria(x_plan, R_plan, x_meas, R_meas, in_contact, v)
            dt = 0.0 if self.t_last is None else t - self.t_last
            self.low_for = self.low_for + dt if c.feet < self.limits.min_feet and self.t_last is not None else 0.0
            self.outcome = judge(self.tick, t, c, self.low_for, self.limits)
            self.tick, self.t_last = self.tick + 1, t
        return self.outcome

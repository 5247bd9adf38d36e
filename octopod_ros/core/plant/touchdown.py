"""Touchdowns of a plant run against the plan: when each swing foot met the ground, and how high.

A **detected touchdown** is a tick at which a foot carries a normal force after a tick without one
(the plant's ``in_contact``); a **planned touchdown** is the first planned-stance tick after a
swing. Each planned touchdown is paired with the first detected touchdown of that foot in the
window from the swing's middle to the next swing's middle, so an early foot (down before its
swing ends: a bump higher than the plan's surface) and a late one (down after it) are both
found; a planned touchdown without any is *missed*. Heights are the foot tip's signed height
above a ground (``ground.height``): the exact walking surface or the rough ground the plant
stands on.

# code       meaning                                                    unit   shape
# leg        foot (0-based) of each planned touchdown                   —      (E,)
# planned    tick of the planned touchdown                              —      (E,)
# detected   tick of the detected touchdown paired with it (−1: none)   —      (E,)
# height_at_detected  tip height above the ground at ``detected``       m      (E,)
# height_at_planned   tip height above the ground at ``planned``        m      (E,)
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ShapeError
from closed_chain_sim.core.types import F64

from .metrics import FALL_FEET, FALL_TILT, PlantRun, orientation_errors

__all__ = ['Touchdowns', 'terrain_figures', 'touchdowns']

I64 = NDArray[np.int64]


class Touchdowns(NamedTuple):
    """The planned touchdowns of a run and the detected ones paired with them (module docstring)."""

    leg: I64
    planned: I64
    detected: I64
    height_at_detected: F64
    height_at_planned: F64

    @property
    def missed(self) -> NDArray[np.bool_]:
        """Planned touchdowns without a detected one in their window."""
        return self.detected < 0

    @property
    def offset(self) -> I64:
        """detected − planned [ticks]: < 0 early, > 0 late (0 for missed ones)."""
        return np.where(self.detected >= 0, self.detected - self.planned, 0)

    def summary(self, dt: float) -> dict[str, float]:
        """Counts and extremes: touchdowns, missed, early, late, largest |offset| [s], largest
        |height at detection| and at the planned tick [m]."""
        found = ~self.missed
        return {
            'touchdowns': float(self.leg.size),
            'missed': float(np.count_nonzero(self.missed)),
            'early': float(np.count_nonzero(found & (self.offset < 0))),
            'late': float(np.count_nonzero(found & (self.offset > 0))),
            'max_offset': float(np.abs(self.offset).max() * dt) if self.leg.size else 0.0,
            'max_height_at_detected': float(np.abs(self.height_at_detected[found]).max()) if found.any() else 0.0,
            'max_height_at_planned': float(np.abs(self.height_at_planned).max()) if self.leg.size else 0.0,
        }


def _starts(flags: NDArray[np.bool_]) -> list[NDArray[np.int64]]:
    """Per foot, the ticks where ``flags`` turns on (tick 0 excluded)."""
    rising = flags[1:] & ~flags[:-1]
    return [np.flatnonzero(rising[:, i]) + 1 for i in range(flags.shape[1])]


def touchdowns(stance: ArrayLike, in_contact: ArrayLike, feet: ArrayLike, height: Callable[[F64], F64]
               ) -> Touchdowns:
    """Pair every planned touchdown with the foot's detected one (module docstring).

    Args:
        stance: (N, 8) planned stance flags.
        in_contact: (N, 8) measured contact flags.
        feet: (N, 8, 3) measured foot tips [m].
        height: signed height of points (..., 3) above the ground (e.g. ``ground.height``).

    Raises:
        ShapeError: inconsistent shapes.
    """
    st = np.asarray(stance, dtype=bool)
    con = np.asarray(in_contact, dtype=bool)
    p = np.asarray(feet, dtype=np.float64)
    if st.ndim != 2 or st.shape[1] != 8 or con.shape != st.shape or p.shape != (*st.shape, 3):
        msg = (f'touchdowns: expected stance, in_contact (N, 8) and feet (N, 8, 3), got {st.shape}, {con.shape}, '
               f'{p.shape}')
        raise ShapeError(msg)
    n = st.shape[0]
    h = height(p)
    planned_starts, detected_starts, lifts = _starts(st), _starts(con), _starts(~st)
    legs, planned, detected = [], [], []
    for i in range(8):
        for k in planned_starts[i]:
            lift = lifts[i][lifts[i] < k]
            nxt = lifts[i][lifts[i] > k]
            lo = (int(lift[-1]) + k) // 2 if lift.size else 0
            hi = (k + int(nxt[0])) // 2 if nxt.size else n
            cand = detected_starts[i][(detected_starts[i] >= lo) & (detected_starts[i] < hi)]
            legs.append(i)
            planned.append(int(k))
            detected.append(int(cand[0]) if cand.size else -1)
    leg, pl, de = (np.array(a, dtype=np.int64) for a in (legs, planned, detected))
    return Touchdowns(leg=leg, planned=pl, detected=de,
                      height_at_detected=np.where(de >= 0, h[np.maximum(de, 0), leg], np.nan),
                      height_at_planned=h[pl, leg])


def terrain_figures(run: PlantRun, feet: ArrayLike, surface_height: Callable[[F64], F64],
                    ground_height: Callable[[F64], F64] | None = None) -> dict[str, float]:
    """The terrain goals' figures of a run beside :func:`~.metrics.plant_metrics` (docs/terrain.md's table).

    Keys: ``touchdown_error`` (largest |tip height above the exact surface F| at a detected
    touchdown [m]), ``touchdowns``, ``missed``, ``early``, ``late`` (against the plan's gait
    clock, on ``ground_height``: the ground the plant stands on, bumps included; default the
    surface), ``max_offset`` [s], ``max_local_tilt`` (largest roll/pitch of either module relative to
    the plan's module frames, whose z axis is the local surface normal [rad]), ``min_feet`` (fewest
    feet in contact after the first tick) and ``no_fall`` (1.0: local tilt within
    :data:`~.metrics.FALL_TILT` and ≥ :data:`~.metrics.FALL_FEET` feet down on every tick after the first).

    Args:
        run: the recorded run.
        feet: (N, 8, 3) measured foot tips [m].
        surface_height: signed height of points (..., 3) above the plan's surface F = 0 [m].
        ground_height: the same above the plant's ground (None: ``surface_height``).
    """
    p = np.asarray(feet, dtype=np.float64)
    dt = float(np.median(np.diff(run.t)))
    exact = touchdowns(run.stance, run.in_contact, p, surface_height)
    on_ground = exact if ground_height is None else touchdowns(run.stance, run.in_contact, p, ground_height)
    counts = on_ground.summary(dt)
    tilt = np.abs(orientation_errors(run.R_plan, run.R_meas)[..., :2]).max(axis=(-1, -2))
    down = run.in_contact[1:].sum(axis=1)
    found = ~exact.missed
    return {
        'touchdown_error': float(np.abs(exact.height_at_detected[found]).max()) if found.any() else float('nan'),
        'touchdowns': counts['touchdowns'], 'missed': counts['missed'], 'early': counts['early'],
        'late': counts['late'], 'max_offset': counts['max_offset'],
        'max_local_tilt': float(tilt.max()),
        'min_feet': float(down.min()),
        'no_fall': float(bool(tilt.max() <= FALL_TILT and down.min() >= FALL_FEET)),
    }

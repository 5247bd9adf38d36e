"""How a body-velocity command was executed through the plant, measured on the recorded bag
(docs/live.md, "Goals"): the turn of an arc and its radius, a turn in place, a crab, the way to rest
after a zero command, and no fall. Plain numpy on a :class:`~octopod_ros.core.plant.PlantRun`
(``octopod_ros.visuals.plant_figures.load_plant_run`` reads it from the bag).

A *segment* is the stretch of a scripted run from one command's stamp to the next command's
(the command in force, ``(vx, vy, wz)`` in module 1's tangent frame). Everything is measured on the
plant's module-1 frame (``/octopod/module1/measured_pose``), the online planner's tracking point:

* heading ψ = atan2(R[1, 0], R[0, 0]) of the measured module-1 frame, unwrapped (flat ground: the
  yaw about the normal);
* the arc's radius: the least-squares circle (Kåsa fit: x² + y² = 2 a x + 2 b y + c) through the
  measured CG path of the segment;
* in place: the largest horizontal distance of the CG from where the segment started;
* the crab: the displacement in the frame of the segment's start heading (lateral and forward);
* rest: the first tick from which, to the segment's end, the CG speed (over the last
  ``SPEED_TICKS`` ticks) stays below ``REST_SPEED`` and every planned foot is down; the way there
  counted in gait phases begun after the zero command (a step is P phases).

# code        meaning                                              unit   shape
# t           tick times                                           s      (N,)
# x           measured module-1 CG                                 m      (N, 3)
# psi         heading of the measured module-1 frame               rad    (N,)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.types import F64

from .core.plant import PlantRun
from .core.plant.metrics import fall_check

__all__ = ['REST_SPEED', 'SPEED_TICKS', 'Segment', 'arc_radius', 'heading', 'no_fall', 'phases_begun', 'rest_tick',
           'segment_goals']

#: below this CG speed [m/s] the body is at rest (the plant's feet hold it to ~0.1 mm/s)
REST_SPEED = 0.002
#: the CG speed is the displacement over this many ticks (a tick's step of the plant is noisy)
SPEED_TICKS = 10


class Segment(NamedTuple):
    """What one command did: the numbers the goals are judged on (NaN where they do not apply)."""

    start: float  # [s] the command's stamp
    command: tuple[float, float, float]  # (vx, vy, wz)
    turn: float  # heading change from the start to the end of the segment [rad]
    radius: float  # least-squares circle through the CG path [m] (NaN for a straight or no motion)
    drift: float  # largest horizontal CG distance from the start [m]
    forward: float  # CG displacement along the start heading [m]
    lateral: float  # ... to its left [m]
    rest_after: float  # zero command: time to rest [s] (inf: never)
    rest_phases: int  # zero command: gait phases begun before rest (−1: never at rest)
    feet_down_at_rest: int  # zero command: fewest feet in measured contact from rest to the end


def heading(rotations: F64) -> F64:
    """ψ (N,) of module frames (N, 3, 3), unwrapped [rad]."""
    return np.asarray(np.unwrap(np.arctan2(rotations[:, 1, 0], rotations[:, 0, 0])), dtype=np.float64)


def arc_radius(xy: F64) -> float:
    """Radius of the least-squares circle through points xy (N, 2) (Kåsa fit) [m]; NaN for fewer
    than three points or a straight path (radius beyond 1 km)."""
    if xy.shape[0] < 3:
        return float('nan')
    design = np.c_[2.0 * xy, np.ones(xy.shape[0])]
    (a, b, c), *_ = np.linalg.lstsq(design, np.sum(xy**2, axis=1), rcond=None)
    r = float(np.sqrt(c + a * a + b * b))
    return r if r < 1e3 else float('nan')


def phases_begun(stance: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """(N,) True at each tick where a gait phase begins: a set of swing legs differs from the
    previous tick's and is not empty."""
    swing = ~stance
    begun = np.zeros(stance.shape[0], dtype=bool)
    begun[1:] = swing[1:].any(axis=1) & np.any(swing[1:] != swing[:-1], axis=1)
    begun[0] = swing[0].any()
    return begun


def rest_tick(at_rest: NDArray[np.bool_], start: int, end: int) -> int:
    """First tick k of [start, end) with ``at_rest`` from k to ``end`` − 1; −1 if none."""
    if end <= start or not at_rest[end - 1]:
        return -1
    k = end - 1
    while k > start and at_rest[k - 1]:
        k -= 1
    return k


def segment_goals(run: PlantRun, script: list[tuple[float, float, float, float]]) -> list[Segment]:
    """The :class:`Segment` of every command of ``script`` ((t, vx, vy, wz) rows, in time order)."""
    t, x, psi = run.t, run.x_meas[:, 0], heading(run.R_meas[:, 0])
    dt = float(t[1] - t[0])
    speed = np.full(t.size, np.inf)  # CG speed over the last SPEED_TICKS ticks [m/s]
    speed[SPEED_TICKS:] = np.linalg.norm(x[SPEED_TICKS:, :2] - x[:-SPEED_TICKS, :2], axis=1) / (SPEED_TICKS * dt)
    at_rest = (speed < REST_SPEED) & run.stance.all(axis=1)
    begun = phases_begun(run.stance)
    out = []
    for i, (t0, vx, vy, wz) in enumerate(script):
        k0 = int(np.searchsorted(t, t0 - 1e-9))
        k1 = int(np.searchsorted(t, script[i + 1][0] - 1e-9)) if i + 1 < len(script) else t.size
        seg = x[k0:k1]
        rel = seg[:, :2] - seg[0, :2]
        c, s = np.cos(psi[k0]), np.sin(psi[k0])
        moved = float(np.max(np.linalg.norm(rel, axis=1))) if rel.size else 0.0
        rest_after, rest_phases, feet = float('nan'), 0, 0
        if (vx, vy, wz) == (0.0, 0.0, 0.0):
            k = rest_tick(at_rest, k0, k1)
            if k < 0:
                rest_after, rest_phases = float('inf'), -1
            else:
                rest_after, rest_phases = float(t[k] - t0), int(begun[k0:k + 1].sum())
                feet = int(run.in_contact[k:k1].sum(axis=1).min())
        out.append(Segment(
            start=float(t0), command=(vx, vy, wz), turn=float(psi[k1 - 1] - psi[k0]),
            radius=arc_radius(seg[:, :2]) if wz != 0.0 and moved > 0.05 else float('nan'), drift=moved,
            forward=float(rel[-1] @ (c, s)), lateral=float(rel[-1] @ (-s, c)), rest_after=rest_after,
            rest_phases=rest_phases, feet_down_at_rest=feet))
    return out


def no_fall(run: PlantRun) -> bool:
    """No module tilted beyond the fall limit, never fewer than five feet in contact
    (:func:`~octopod_ros.core.plant.metrics.fall_check`)."""
    return fall_check(run)[0]

"""How a body-velocity command was executed through the plant, measured on the recorded bag
(docs/live.md, "Goals"): the turn of an arc and its radius, a turn in place, a crab, the way to rest
after a zero command, and no fall — on the plane and on curved ground. Plain numpy on a
:class:`~octopod_ros.core.plant.PlantRun` (``octopod_ros.visuals.plant_figures.load_plant_run``
reads it from the bag).

A *segment* is the stretch of a scripted run from one command's stamp to the next command's
(the command in force, ``(vx, vy, wz)`` in module 1's tangent frame). Everything is measured on the
plant's module-1 frame (``/octopod/module1/measured_pose``), whose tracking point the online planner
drives: r = x_c1 − h ẑ_c1, on the surface F = 0 (Silva Rico 2009, §4.2.1, D3: the CG is h above r
along the normal):

* the turn ψ: the module frame's rotation about its own z axis (the surface normal), summed tick
  by tick — the z component of the rotation vector of R_kᵀ R_k+1 — what the command's yaw rate wz
  asks for (on the plane, the heading atan2(R[1, 0], R[0, 0]), unwrapped);
* the arc's radius: the least-squares circle through the tracking points of the segment in their
  best-fit plane (Kåsa fit: x² + y² = 2 a x + 2 b y + c); on a sphere of radius ρ a command
  (vx, wz) walks the small circle of geodesic radius vx / wz, whose radius in space is
  ρ sin(atan((vx / wz) / ρ)) (:func:`sphere_circle_radius`); the *turn radius* is the
  tracking point's path length over the turn (vx / wz on any surface);
* in place: the largest distance of the CG from where the segment started;
* the crab: the tracking point's displacement in the module frame of the segment's start (lateral
  along its y axis, forward along its x axis);
* rest: the first tick from which, to the segment's end, the CG speed (over the last
  ``SPEED_TICKS`` ticks) stays below ``REST_SPEED`` and every planned foot is down; the way there
  counted in gait phases begun after the zero command (a step is P phases);
* no fall: both modules' z axes within the fall tilt of the surface normal at their CG (the
  normal of F at the measured CG: the radial direction on a sphere) and at least five feet in
  contact at every tick after the first (:mod:`octopod_ros.core.plant.metrics`).

# code        meaning                                              unit   shape
# t           tick times                                           s      (N,)
# x           measured module-1 CG                                 m      (N, 3)
# r           its tracking point x − h ẑ                           m      (N, 3)
# psi         turn of the measured module-1 frame about its z axis rad    (N,)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from closed_chain_sim.core.types import F64

from .core.params import default_params
from .core.planning.surface import Surface, as_surface
from .core.plant import PlantRun
from .core.plant.metrics import FALL_FEET, FALL_TILT

__all__ = ['REST_SPEED', 'SPEED_TICKS', 'Segment', 'arc_radius', 'fall_tick', 'no_fall', 'phases_begun',
           'rest_tick', 'segment_goals', 'sphere_circle_radius', 'turn']

#: below this CG speed [m/s] the body is at rest (the plant's feet hold it to ~0.1 mm/s)
REST_SPEED = 0.002
#: the CG speed is the displacement over this many ticks (a tick's step of the plant is noisy)
SPEED_TICKS = 10


class Segment(NamedTuple):
    """What one command did: the numbers the goals are judged on (NaN where they do not apply)."""

    start: float  # [s] the command's stamp
    command: tuple[float, float, float]  # (vx, vy, wz)
    turn: float  # heading change from the start to the end of the segment [rad]
    radius: float  # least-squares circle through the tracking point's path [m] (NaN: straight or no motion)
    turn_radius: float  # the tracking point's path length / turn [m] (NaN where radius is)
    drift: float  # largest horizontal CG distance from the start [m]
    forward: float  # CG displacement along the start heading [m]
    lateral: float  # ... to its left [m]
    rest_after: float  # zero command: time to rest [s] (inf: never)
    rest_phases: int  # zero command: gait phases begun before rest (−1: never at rest)
    feet_down_at_rest: int  # zero command: fewest feet in measured contact from rest to the end


def turn(rotations: F64) -> F64:
    """ψ (N,) of module frames (N, 3, 3): their rotation about their own z axis since the first,
    summed over ticks (module docstring) [rad]."""
    rel = np.swapaxes(rotations[:-1], -1, -2) @ rotations[1:]
    steps = Rotation.from_matrix(rel).as_rotvec()[:, 2] if rel.shape[0] else np.zeros(0)
    return np.concatenate([[0.0], np.cumsum(steps)])


def arc_radius(points: F64) -> float:
    """Radius of the least-squares circle through points (N, 2) or (N, 3) (Kåsa fit in their
    best-fit plane) [m]; NaN for fewer than three points or a straight path (radius beyond 1 km)."""
    if points.shape[0] < 3:
        return float('nan')
    centred = points - points.mean(axis=0)
    _, spread, axes = np.linalg.svd(centred, full_matrices=False)
    if spread[1] < 1e-9 * spread[0]:  # on a line
        return float('nan')
    centred = centred @ axes[:2].T  # in the plane of the two principal directions
    design = np.c_[2.0 * centred, np.ones(centred.shape[0])]
    (a, b, c), *_ = np.linalg.lstsq(design, np.sum(centred**2, axis=1), rcond=None)
    r = float(np.sqrt(c + a * a + b * b))
    return r if r < 1e3 else float('nan')


def sphere_circle_radius(turn_radius: float, rho: float) -> float:
    """Radius in space of the small circle of geodesic radius of curvature ``turn_radius`` on a
    sphere of radius ``rho`` (geodesic curvature cot α / ρ = 1 / turn_radius) [m]."""
    return rho * math.sin(math.atan(turn_radius / rho))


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


def segment_goals(run: PlantRun, script: list[tuple[float, float, float, float]],
                  body_height: float = default_params().body_height) -> list[Segment]:
    """The :class:`Segment` of every command of ``script`` ((t, vx, vy, wz) rows, in time order);
    ``body_height`` h of the tracking point below the CG [m]."""
    t, x, frames = run.t, run.x_meas[:, 0], run.R_meas[:, 0]
    r, psi = x - body_height * frames[:, :, 2], turn(frames)
    dt = float(t[1] - t[0])
    speed = np.full(t.size, np.inf)  # CG speed over the last SPEED_TICKS ticks [m/s]
    speed[SPEED_TICKS:] = np.linalg.norm(x[SPEED_TICKS:] - x[:-SPEED_TICKS], axis=1) / (SPEED_TICKS * dt)
    at_rest = (speed < REST_SPEED) & run.stance.all(axis=1)
    begun = phases_begun(run.stance)
    out = []
    for i, (t0, vx, vy, wz) in enumerate(script):
        k0 = int(np.searchsorted(t, t0 - 1e-9))
        k1 = int(np.searchsorted(t, script[i + 1][0] - 1e-9)) if i + 1 < len(script) else t.size
        seg = r[k0:k1]
        moved = float(np.max(np.linalg.norm(x[k0:k1] - x[k0], axis=1))) if k1 > k0 else 0.0
        rest_after, rest_phases, feet = float('nan'), 0, 0
        if (vx, vy, wz) == (0.0, 0.0, 0.0):
            k = rest_tick(at_rest, k0, k1)
            if k < 0:
                rest_after, rest_phases = float('inf'), -1
            else:
                rest_after, rest_phases = float(t[k] - t0), int(begun[k0:k + 1].sum())
                feet = int(run.in_contact[k:k1].sum(axis=1).min())
        turned = float(psi[k1 - 1] - psi[k0])
        curved = wz != 0.0 and moved > 0.05
        path = float(np.sum(np.linalg.norm(np.diff(seg[::SPEED_TICKS], axis=0), axis=1)))
        out.append(Segment(
            start=float(t0), command=(vx, vy, wz), turn=turned, radius=arc_radius(seg) if curved else float('nan'),
            turn_radius=path / abs(turned) if curved else float('nan'), drift=moved,
            forward=float((seg[-1] - seg[0]) @ frames[k0, :, 0]), lateral=float((seg[-1] - seg[0]) @ frames[k0, :, 1]),
            rest_after=rest_after, rest_phases=rest_phases, feet_down_at_rest=feet))
    return out


def fall_tick(run: PlantRun, surface: Surface | str = 'z') -> int:
    """The first tick of a fall (module docstring), −1 if none: a module tilted more than
    :data:`~octopod_ros.core.plant.metrics.FALL_TILT` from the normal of ``surface`` at its CG, or
    fewer than :data:`~octopod_ros.core.plant.metrics.FALL_FEET` feet in contact (the first tick
    does not count for the feet: the plant starts with them unloaded)."""
    normals = as_surface(surface).normal(run.x_meas)  # (N, 2, 3)
    cos = np.clip(np.einsum('nji,nji->nj', run.R_meas[..., :, 2], normals), -1.0, 1.0)
    tilted = np.arccos(cos).max(axis=1) > FALL_TILT
    feet = run.in_contact.sum(axis=1)
    feet[0] = max(int(feet[0]), FALL_FEET)
    bad = tilted | (feet < FALL_FEET)
    return int(np.argmax(bad)) if bad.any() else -1


def no_fall(run: PlantRun, surface: Surface | str = 'z') -> bool:
    """No module tilted beyond the fall limit from the surface normal, never fewer than five feet
    in contact (:func:`fall_tick`)."""
    return fall_tick(run, surface) < 0

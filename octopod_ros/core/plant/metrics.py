"""Figures of merit of a plant run, from its recorded arrays
(docs/decisions/octopod-plant-metrics.md).

:class:`PlantRun` holds one run on its tick grid (``octopod_ros.plant_demo.load_plant_run`` reads
it from a bag); :func:`plant_metrics` computes the numbers the demo prints and the goals are
judged on. Errors are measured − planned; orientation errors are the rotation vector of
``R_planᵀ R_meas`` in the planned module frame: its z component is the heading error, its x and y
components the roll and pitch errors.

# code          meaning                                                     unit  shape
# x_plan/x_meas module CG, planned / measured                               m     (N, 2, 3)
# R_plan/R_meas module frames c_j                                           —     (N, 2, 3, 3)
# stance        planned stance (gait phase)                                 —     (N, 8)
# in_contact    measured contact                                            —     (N, 8)
# force         measured ground → foot force, world axes                    N     (N, 8, 3)
# slip          measured foot slip since touchdown                          m     (N, 8)
# F07           computed foot forces (the dynamics node's distribution)     N     (N, 8, 3)
# tau_cmd       commanded torques τ_ff (torque_command)                     N m   (N, 24)
# effort        torques the drives applied (measured_joint_states effort)   N m   (N, 24)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from closed_chain_sim.core.errors import ShapeError
from closed_chain_sim.core.types import F64

B = NDArray[np.bool_]

__all__ = [
    'FALL_FEET',
    'FALL_TILT',
    'PULL_TOL',
    'RECOVERY_ERROR',
    'PlantRun',
    'contact_losses',
    'fall_check',
    'orientation_errors',
    'plant_metrics',
    'pull_ticks',
    'recovery_time',
    'surface_tilt',
]

PULL_TOL = 1e-7
"""A planned-stance foot whose computed F·n is below −PULL_TOL [N] pulls on the ground (the contact
QP's normal forces sit at 0 to round-off, ~1e-13 N)."""


FALL_TILT = np.radians(10.0)
"""A module tilted more than this from the ground's normal has fallen (the goals' "no fall")."""
FALL_FEET = 5
"""Fewer feet than this in contact is a fall (the goals' "no fall")."""
RECOVERY_ERROR = 0.005
"""A push is recovered from once the module-1 CG error stays below this [m]."""


class PlantRun(NamedTuple):
    """One plant run on its tick grid (fields in the module docstring's table); ``t`` [s] (N,)."""

    name: str
    t: F64
    x_plan: F64
    R_plan: F64
    x_meas: F64
    R_meas: F64
    stance: B
    in_contact: B
    force: F64
    slip: F64
    F07: F64
    tau_cmd: F64
    effort: F64


def orientation_errors(R_plan: F64, R_meas: F64) -> F64:
    """(..., 3) rotation vector of ``R_planᵀ R_meas`` in the planned frame: (roll, pitch, heading) [rad]."""
    rel = np.swapaxes(R_plan, -1, -2) @ R_meas
    rv = Rotation.from_matrix(rel.reshape(-1, 3, 3)).as_rotvec()
    return np.asarray(rv, dtype=np.float64).reshape(*rel.shape[:-2], 3)


def contact_losses(stance: B, in_contact: B, dt: float) -> tuple[int, float, float]:
    """Planned-stance feet without contact: (number of episodes, total and longest duration [s]).

    An episode is a maximal run of ticks in which one foot is planned in stance but carries no
    force; each tick counts ``dt``.
    """
    lost = np.asarray(stance, dtype=bool) & ~np.asarray(in_contact, dtype=bool)
    padded = np.concatenate([np.zeros((1, lost.shape[1]), dtype=bool), lost,
                             np.zeros((1, lost.shape[1]), dtype=bool)]).astype(np.int8)
    edges = np.diff(padded, axis=0)
    starts, ends = np.nonzero(edges.T == 1), np.nonzero(edges.T == -1)
    lengths = ends[1] - starts[1]  # per foot in order: starts and ends pair up
    if lengths.size == 0:
        return 0, 0.0, 0.0
    return int(lengths.size), float(lengths.sum() * dt), float(lengths.max() * dt)


def pull_ticks(run: PlantRun, normal: ArrayLike = (0.0, 0.0, 1.0)) -> NDArray[np.bool_]:
    """(N,) ticks where the computed distribution asks some planned-stance foot to pull (F07·n < −PULL_TOL)."""
    fn = run.F07 @ np.asarray(normal, dtype=np.float64)
    return np.asarray((run.stance & (fn < -PULL_TOL)).any(axis=-1))


def plant_metrics(run: PlantRun, *, feedforward: bool = True, normal: ArrayLike = (0.0, 0.0, 1.0)
                  ) -> dict[str, float]:
    """The numbers of one run (SI units; angles in rad).

    Keys:
        final_error, max_error, rms_error: module-1 CG position error (norm) at the last tick, its
            maximum and RMS over the run [m];
        max_heading_error: largest |heading error| of module 1 [rad];
        max_roll_pitch_error: largest |roll| or |pitch| error of either module [rad];
        max_stance_slip: largest slip of a foot planned in stance and touching [m];
        lost_contact_count, lost_contact_time, lost_contact_longest: planned-stance feet without
            contact: episodes, total and longest duration [s] (:func:`contact_losses`);
        rms_pd, rms_ff, pd_ff_ratio: RMS over ticks and drives of the PD share (applied − τ_ff
            applied) and of the commanded τ_ff, and their ratio;
        pull_ticks: ticks where the computed distribution (minimum-norm or contact QP) asks a
            stance foot to pull (:func:`pull_ticks`);
        no_fall, fall_time: 1.0 if the robot never fell (:func:`fall_check`), else 0.0 and the time
            of the first fall tick [s] (NaN if none);
        max_tilt: largest angle of a module's z axis from the ground's normal [rad];
        min_feet: fewest feet in contact at a tick after the first (see :func:`fall_check`);
        duration: simulated time [s].

    Args:
        run: the recorded run.
        feedforward: whether the drives added τ_ff (False: the PD share is the whole torque).
        normal: the ground's unit normal (the plane's; z for the thesis walk).

    Raises:
        ShapeError: arrays with inconsistent lengths, or fewer than two ticks.
    """
    n = run.t.shape[0]
    if n < 2 or any(np.shape(a)[0] != n for a in run[2:]):
        msg = f'{run.name}: a plant run needs >= 2 ticks and equal lengths, got {[np.shape(a) for a in run[1:]]}'
        raise ShapeError(msg)
    err = np.linalg.norm(run.x_meas[:, 0] - run.x_plan[:, 0], axis=-1)
    ang = orientation_errors(run.R_plan, run.R_meas)
    dt = float(np.median(np.diff(run.t)))
    episodes, lost_time, lost_longest = contact_losses(run.stance, run.in_contact, dt)
    applied_ff = run.tau_cmd if feedforward else np.zeros_like(run.tau_cmd)
    pd = run.effort - applied_ff
    rms_pd = float(np.sqrt(np.mean(pd**2)))
    rms_ff = float(np.sqrt(np.mean(run.tau_cmd**2)))
    touching = run.stance & run.in_contact
    standing, fall = fall_check(run, normal)
    return {
        'duration': float(run.t[-1] - run.t[0]),
        'final_error': float(err[-1]),
        'max_error': float(err.max()),
        'rms_error': float(np.sqrt(np.mean(err**2))),
        'max_heading_error': float(np.abs(ang[:, 0, 2]).max()),
        'max_roll_pitch_error': float(np.abs(ang[..., :2]).max()),
        'max_stance_slip': float(run.slip[touching].max()) if touching.any() else 0.0,
        'lost_contact_count': float(episodes),
        'lost_contact_time': lost_time,
        'lost_contact_longest': lost_longest,
        'rms_pd': rms_pd,
        'rms_ff': rms_ff,
        'pd_ff_ratio': rms_pd / rms_ff if rms_ff > 0.0 else float('inf'),
        'pull_ticks': float(np.count_nonzero(pull_ticks(run, normal))),
        'no_fall': float(standing),
        'fall_time': float('nan') if standing else float(run.t[fall]),
        'max_tilt': float(surface_tilt(run.R_meas, normal).max()),
        'min_feet': float(run.in_contact[1:].sum(axis=1).min()),
    }


def surface_tilt(R_meas: F64, normal: ArrayLike) -> F64:
    """(N, 2) angle between each module's z axis and the ground's unit normal [rad]."""
    n = np.asarray(normal, dtype=np.float64)
    cos = np.clip(np.einsum('...i,i->...', R_meas[..., :, 2], n / np.linalg.norm(n)), -1.0, 1.0)
    return np.asarray(np.arccos(cos), dtype=np.float64)


def fall_check(run: PlantRun, normal: ArrayLike = (0.0, 0.0, 1.0)) -> tuple[bool, int]:
    """(no fall, first tick of a fall or −1): a fall is a module tilted more than :data:`FALL_TILT`
    from the ground's normal (roll and pitch relative to the surface) or fewer than
    :data:`FALL_FEET` feet in contact. The first tick does not count for the feet: the plant starts
    with the feet exactly on the ground, so they carry no force until the first step has loaded them."""
    feet = run.in_contact.sum(axis=1)
    feet[0] = max(int(feet[0]), FALL_FEET)
    bad = (surface_tilt(run.R_meas, normal).max(axis=1) > FALL_TILT) | (feet < FALL_FEET)
    first = int(np.argmax(bad)) if bad.any() else -1
    return first < 0, first


def recovery_time(run: PlantRun, start: float, threshold: float = RECOVERY_ERROR) -> float:
    """Time from ``start`` [s] until the module-1 CG error is below ``threshold`` for good [s]
    (0 if it never leaves it after ``start``; inf if it is above it at the end of the run)."""
    err = np.linalg.norm(run.x_meas[:, 0] - run.x_plan[:, 0], axis=-1)
    after = run.t >= start
    above = after & (err >= threshold)
    if not above.any():
        return 0.0
    last = int(np.flatnonzero(above)[-1])
    if last == run.t.shape[0] - 1:
        return float('inf')
    return float(run.t[last + 1] - start)

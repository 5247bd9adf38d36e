"""Figures of the diamond robot's thesis experiments, drawn from recorded bags (García Gálvez 2008, ch. 5).

The thesis quotes no values of its plots (ch. 5); these figures are redrawn from our runs:

* Fig. 5.1 "Gráficas del perfil quíntico": s, ṡ, s̈ vs t                        -> ``profile.png``
* Figs. 5.3–5.5: θ3, θ̇3, θ̈3 vs t (the other joints were "omitted for space")    -> ``theta3.png``
* Figs. 5.9, 5.10 "Pares τ2 y τ4": case 1 (right → left) and case 2 (left → right)   -> ``torques.png``
* Fig. 5.11 "Seguimiento de la trayectoria": desired vs tracked path, forward dynamics
  (solid line = case 1, dotted line = case 2, as in the thesis)                 -> ``tracking_<run>.png``

World frame: thesis (x, y) ↦ world (x, 0, z = y), so the plane vectors here are (x, z) [m].
Arrays are SI (rad, N·m, m); degrees and millimetres appear on the plots only.

Usage::

    python -m diamond_ros.visuals.figures /tmp/figs_bags/T2_right_to_left_open_loop \
        /tmp/figs_bags/T2_left_to_right_open_loop --out /tmp/figs
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any, NamedTuple

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.runtime.bags.bag_arrays import aligned, by_name, grid, messages_by_stamp
from closed_chain_sim.runtime.bags.bag_arrays import save_figure as _save
from diamond_ros.core import ACTUATED_JOINT_NAMES, JOINT_NAMES
from diamond_ros.topics import (
    JOINT_KINEMATICS,
    JOINT_STATES,
    MEASURED_POSE,
    REFERENCE_POINT,
    TORQUE_COMMAND,
    TRACKING_ERROR,
)

__all__ = ['RunData', 'case_of', 'load_run', 'main', 'summary', 'write_figures']

F64 = NDArray[np.float64]

# The recorded topics read here.
TOPICS = (REFERENCE_POINT, JOINT_STATES, JOINT_KINEMATICS, TORQUE_COMMAND, MEASURED_POSE, TRACKING_ERROR)

CASES = {1: 'right_to_left', 2: 'left_to_right'}
CASE_TITLES = {1: 'Fig. 5.9 — case 1: right → left', 2: 'Fig. 5.10 — case 2: left → right'}


class RunData(NamedTuple):
    """One run on the reference grid (the stamps of ``/diamond/reference_point``), time first.

    A topic the bag lacks gives an empty ``(0, k)`` array (``tau``, ``q_meas``, ``err`` of a
    kinematics-only bag); a tick the topic lacks (a node reported an error) is a NaN row.
    """

    t: F64        # (N,) sim time [s]
    q_ref: F64    # (N, 2) desired tool point (x, z) [m]
    qd_ref: F64   # (N, 2) its velocity [m/s]
    qdd_ref: F64  # (N, 2) its acceleration [m/s²]
    s: F64        # (N,) quintic profile s [1]
    sd: F64       # (N,) ṡ [1/s]
    sdd: F64      # (N,) s̈ [1/s²]
    theta: F64    # (N, 4) θ2, θ3, θ4, θ5 [rad]
    omega: F64    # (N, 4) their rates [rad/s]
    alpha: F64    # (N, 4) their accelerations [rad/s²] (NaN without /diamond/joint_kinematics)
    tau: F64      # (N, 2) commanded τ2, τ4 [N·m]
    q_meas: F64   # (N, 2) tracked tool point (x, z) of the plant [m]
    err: F64      # (N, 2) tracking error measured − reference (x, z) [m]


# --------------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------------


def _xz(v: Any) -> tuple[float, float]:
    """World (x, y, z) -> thesis plane (x, y = z)."""
    return float(v.x), float(v.z)


def load_run(bag_dir: Path | str) -> RunData:
    """Read one diamond run (a rosbag2 directory written by the runner) into arrays.

    Samples are matched by header stamp (integer ns) onto the grid of ``/diamond/reference_point``;
    a later message with the same stamp replaces an earlier one.

    Raises:
        ValueError: the bag has no ``/diamond/reference_point`` messages, or joint names are missing.
        FileNotFoundError, rosbags errors: ``bag_dir`` is not a readable bag (not converted).
    """
    bag_dir = Path(bag_dir)
    per_topic = messages_by_stamp(bag_dir, list(TOPICS))
    t_ns, ref = grid(per_topic, REFERENCE_POINT, bag_dir, 'a diamond run')

    def plane(get: Any) -> F64:
        return np.array([_xz(get(m)) for m in ref], dtype=np.float64).reshape(-1, 2)

    joints = per_topic[JOINT_KINEMATICS] or per_topic[JOINT_STATES]
    theta, omega, alpha = ({t: by_name(m.name, getattr(m, field, []), JOINT_NAMES, where=f'{bag_dir} t = {t} ns',
                                       empty_as_nan=True)
                            for t, m in joints.items()} for field in ('position', 'velocity', 'acceleration'))
    tau = {t: by_name(m.name, m.effort, ACTUATED_JOINT_NAMES, where=f'{bag_dir} {TORQUE_COMMAND} t = {t} ns',
                      empty_as_nan=True)
           for t, m in per_topic[TORQUE_COMMAND].items()}
    return RunData(
        t=t_ns.astype(np.float64) * 1e-9,
        q_ref=plane(lambda m: m.pose.position),
        qd_ref=plane(lambda m: m.velocity.linear),
        qdd_ref=plane(lambda m: m.acceleration.linear),
        s=np.array([m.s for m in ref], dtype=np.float64),
        sd=np.array([m.s_dot for m in ref], dtype=np.float64),
        sdd=np.array([m.s_ddot for m in ref], dtype=np.float64),
        theta=aligned(t_ns, theta, (4,)) if joints else np.full((len(t_ns), 4), np.nan),
        omega=aligned(t_ns, omega, (4,)) if joints else np.full((len(t_ns), 4), np.nan),
        alpha=aligned(t_ns, alpha, (4,)) if joints else np.full((len(t_ns), 4), np.nan),
        tau=aligned(t_ns, tau, (2,)),
        q_meas=aligned(t_ns, {t: _xz(m.pose.position) for t, m in per_topic[MEASURED_POSE].items()}, (2,)),
        err=aligned(t_ns, {t: _xz(m.vector) for t, m in per_topic[TRACKING_ERROR].items()}, (2,)),
    )


# --------------------------------------------------------------------------------------------------
# Numbers
# --------------------------------------------------------------------------------------------------

def _peak(t: F64, values: F64) -> tuple[float | None, float | None]:
    """Largest finite value and its time; (None, None) if there is none."""
    if values.size == 0 or not np.any(np.isfinite(values)):
        return None, None
    i = int(np.nanargmax(values))
    return float(values[i]), float(t[i])


def summary(run: RunData) -> dict[str, float | None]:
    """Peak |τ2|, |τ4| [N·m] and the largest tracking error |e| = ‖measured − reference‖ [m], with times [s].

    Keys: ``tau2_peak``, ``tau2_peak_t``, ``tau4_peak``, ``tau4_peak_t``, ``err_max``, ``err_max_t``,
    ``duration``. A quantity the run lacks (kinematics-only bag) is ``None``; NaN ticks are skipped.
    """
    out: dict[str, float | None] = {'duration': float(run.t[-1] - run.t[0]) if run.t.size else None}
    tau = run.tau if run.tau.size else np.empty((0, 2))
    for k, name in enumerate(('tau2', 'tau4')):
        out[f'{name}_peak'], out[f'{name}_peak_t'] = _peak(run.t, np.abs(tau[:, k]))
    err = np.linalg.norm(run.err, axis=1) if run.err.size else np.empty(0)
    out['err_max'], out['err_max_t'] = _peak(run.t, err)
    return out


def case_of(name: str, run: RunData) -> int | None:
    """Thesis case of a run: 1 right → left, 2 left → right (from the name, else from the path)."""
    for case, direction in CASES.items():
        if direction in name:
            return case
    if run.q_ref.shape[0] >= 2:
        dx = run.q_ref[-1, 0] - run.q_ref[0, 0]
        if dx != 0.0:
            return 1 if dx < 0.0 else 2
    return None


# --------------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------------

_STYLES = ('-', '--', ':', '-.')


def _profile_figure(runs: dict[str, RunData], path: Path) -> Path:
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True, layout='constrained')
    rows = (('s', 's [1]'), ('sd', 'ṡ [1/s]'), ('sdd', 's̈ [1/s²]'))
    for k, (name, run) in enumerate(runs.items()):
        for ax, (field, _) in zip(axes, rows, strict=True):
            ax.plot(run.t, getattr(run, field), _STYLES[k % len(_STYLES)], label=name)
    for ax, (_, label) in zip(axes, rows, strict=True):
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize='small')
    axes[-1].set_xlabel('t [s]')
    fig.suptitle('Fig. 5.1 — quintic profile s(t) and its derivatives')
    return _save(fig, path)


def _theta3_figure(runs: dict[str, RunData], path: Path) -> Path:
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True, layout='constrained')
    rows = (('theta', 'Fig. 5.3', 'θ3 [deg]'), ('omega', 'Fig. 5.4', 'θ̇3 [deg/s]'),
            ('alpha', 'Fig. 5.5', 'θ̈3 [deg/s²]'))
    for k, (name, run) in enumerate(runs.items()):
        for ax, (field, _, _) in zip(axes, rows, strict=True):
            ax.plot(run.t, np.degrees(getattr(run, field)[:, 1]), _STYLES[k % len(_STYLES)], label=name)
    for ax, (_, fig_no, label) in zip(axes, rows, strict=True):
        ax.set_ylabel(label)
        ax.set_title(fig_no, loc='left', fontsize='medium')
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize='small')
    axes[-1].set_xlabel('t [s]')
    fig.suptitle('Figs. 5.3–5.5 — joint θ3: position, angular velocity, angular acceleration')
    return _save(fig, path)


def _torque_figure(runs: dict[str, RunData], path: Path) -> Path:
    by_case: dict[int | None, list[tuple[str, RunData]]] = {}
    for name, run in runs.items():
        by_case.setdefault(case_of(name, run), []).append((name, run))
    cases = [c for c in (1, 2, None) if c in by_case]
    fig, axes = plt.subplots(1, len(cases), figsize=(6.5 * len(cases), 5), sharey=True, squeeze=False,
                             layout='constrained')
    for ax, case in zip(axes[0], cases, strict=True):
        for k, (name, run) in enumerate(by_case[case]):
            color = f'C{2 * k}'
            ax.plot(run.t, run.tau[:, 0], '-', color=color, label=f'τ2  {name}')
            ax.plot(run.t, run.tau[:, 1], '--', color=f'C{2 * k + 1}', label=f'τ4  {name}')
        ax.axhline(0.0, color='0.6', linewidth=0.8)
        ax.set_title('direction unknown' if case is None else CASE_TITLES[case])
        ax.set_xlabel('t [s]')
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize='small')
        ax.yaxis.set_tick_params(labelleft=True)
    axes[0][0].set_ylabel('τ [N·m]')
    fig.suptitle('Figs. 5.9–5.10 — actuator torques τ2 and τ4 (commanded)')
    return _save(fig, path)


def _tracking_figure(name: str, run: RunData, path: Path) -> Path:
    fig, (ax_path, ax_err) = plt.subplots(1, 2, figsize=(13, 5), layout='constrained')
    case = case_of(name, run)
    style = ':' if case == 2 else '-'  # Fig. 5.11: solid line case 1, dotted line case 2
    tracked = 'tracked' if case is None else f"tracked (case {case}, {'dotted' if case == 2 else 'solid'})"
    ax_path.plot(run.q_ref[:, 0], run.q_ref[:, 1], color='0.55', linewidth=4, alpha=0.6, label='desired')
    ax_path.plot(run.q_meas[:, 0], run.q_meas[:, 1], style, color='C3', linewidth=1.8, label=tracked)
    ax_path.plot(*run.q_ref[0], 'o', color='0.3', label='start')
    ax_path.set_aspect('equal', adjustable='datalim')
    ax_path.set_xlabel('x [m]')
    ax_path.set_ylabel('z [m] (thesis y)')
    ax_path.set_title('path in the x–z plane')
    ax_path.grid(True, alpha=0.3)
    ax_path.legend(fontsize='small')
    if run.err.size:
        err_mm = 1e3 * run.err
        ax_err.plot(run.t, np.linalg.norm(err_mm, axis=1), 'k-', label='|e|')
        ax_err.plot(run.t, err_mm[:, 0], '--', color='C0', label='e_x')
        ax_err.plot(run.t, err_mm[:, 1], ':', color='C1', label='e_z')
        ax_err.legend(fontsize='small')
    ax_err.set_xlabel('t [s]')
    ax_err.set_ylabel('tracking error [mm]')
    ax_err.set_title('measured − desired')
    ax_err.grid(True, alpha=0.3)
    peaks = summary(run)
    note = '' if peaks['err_max'] is None else (
        f" — max |e| = {1e3 * peaks['err_max']:.3g} mm at t = {peaks['err_max_t']:.2f} s")
    fig.suptitle(f'Fig. 5.11 — trajectory tracking, {name}{note}')
    return _save(fig, path)


def _safe(name: str) -> str:
    return ''.join(c if c.isalnum() or c in '-_.' else '_' for c in name)


def write_figures(runs: dict[str, RunData], out_dir: Path | str) -> list[Path]:
    """Write the thesis figures of ``runs`` (run name -> data) as PNGs into ``out_dir``.

    ``profile.png`` and ``theta3.png`` overlay every run; ``torques.png`` has one panel per case
    present (runs without torques are left out; no file if none has any); ``tracking_<run>.png`` for
    each run with a measured path. Missing runs just leave their curves or panels out.

    Returns:
        The paths written, in that order (empty for no runs).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if not runs:
        return []
    written = [_profile_figure(runs, out_dir / 'profile.png'), _theta3_figure(runs, out_dir / 'theta3.png')]
    dynamic = {name: run for name, run in runs.items() if run.tau.size}
    if dynamic:
        written.append(_torque_figure(dynamic, out_dir / 'torques.png'))
    for name, run in runs.items():
        if run.q_meas.size:
            written.append(_tracking_figure(name, run, out_dir / f'tracking_{_safe(name)}.png'))
    return written


def _format(peaks: dict[str, float | None]) -> str:
    def num(key: str, scale: float = 1.0, unit: str = '') -> str:
        value, t = peaks[key], peaks.get(f'{key}_t')
        return '-' if value is None else f'{scale * value:.4g} {unit} (t = {t:.2f} s)'

    return (f"|τ2| max {num('tau2_peak', unit='N·m')}, |τ4| max {num('tau4_peak', unit='N·m')}, "
            f"|e| max {num('err_max', 1e3, 'mm')}")


def main(argv: Iterable[str] | None = None) -> int:
    """Command line: ``python -m diamond_ros.visuals.figures BAG [BAG ...] --out DIR``."""
    parser = argparse.ArgumentParser(prog='diamond_figures', description=__doc__.split('\n\n')[0])
    parser.add_argument('bags', nargs='+', type=Path, help='rosbag2 run directories')
    parser.add_argument('--out', type=Path, default=Path('output/diamond/figures'))
    args = parser.parse_args(None if argv is None else list(argv))
    runs = {bag.name: load_run(bag) for bag in args.bags}
    for name, run in runs.items():
        print(f'{name}: {_format(summary(run))}')
    for path in write_figures(runs, args.out):
        print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())

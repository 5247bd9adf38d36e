"""Figures of the octopod walk, drawn from its recorded bag (Silva Rico 2009, Figs. 2.17–2.44, 3.20–3.24).

The thesis quotes no values of its plots; these are redrawn from our runs, over ONE
step (the samples of gait step 0), legs 1–4 solid and legs 5–8 dashed:

* Figs. 2.17–2.26: joint angles θ2, θ19, θ21, θ16, θ15, θ17, θ6, θ12, θ9 of all 8 legs  -> ``angles.png``
* Figs. 2.27–2.35: their angular velocities (θ̇15 ≡ 0, Fig. 2.31)                        -> ``rates.png``
* Figs. 2.36–2.44: their angular accelerations (θ̈15 ≡ 0, Fig. 2.40)                     -> ``accelerations.png``
* Figs. 3.20–3.22 (static) / 3.23, 3.23, 3.24 (dynamic): actuator torques of θ2, θ6, θ19
  (τ1i, τ2i, τ3i)                                                                        -> ``torques.png``
* not a thesis figure: vertical foot forces F07,z of every leg over the whole walk and their sum
  against the weight W (§3.3.2: a lifted leg carries no force)                           -> ``foot_forces.png``

Two walks with different force distributions side by side (``force_distribution.png``):
:mod:`octopod_ros.visuals.distribution`.

Arrays are SI (rad, rad/s, rad/s², N·m, N) with the time axis first; degrees appear on the plots only.
Joint arrays keep the core's IK order (``IK_ORDER``) on their last axis, legs 1..8 on the middle one.

Usage::

    python -m octopod_ros.visuals.figures /tmp/octo_bags/line_plane_10s_dynamic --out /tmp/octo_figs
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

from closed_chain_sim.runtime.bags.bag_arrays import aligned as _aligned
from closed_chain_sim.runtime.bags.bag_arrays import by_name as _by_name
from closed_chain_sim.runtime.bags.bag_arrays import grid, messages_by_stamp
from closed_chain_sim.runtime.bags.bag_arrays import save_figure as _save
from octopod_ros.core.params import ACTUATED, ACTUATED_INDEX, IK_ORDER, N_LEGS, default_params
from octopod_ros.topics import DYNAMICS, GAIT_PHASE, JOINT_KINEMATICS, JOINT_STATES, LEG_NAMES, TORQUE_COMMAND

__all__ = ['WalkData', 'first_step', 'load_walk', 'main', 'mode_of', 'summary', 'write_figures']

F64 = NDArray[np.float64]

# The recorded topics read here.
TOPICS = (GAIT_PHASE, JOINT_STATES, JOINT_KINEMATICS, TORQUE_COMMAND, DYNAMICS)

LEGS = LEG_NAMES
N_Q = len(IK_ORDER)
# (leg, joint) names in the (8, 9) and (8, 3) layouts of the arrays.
_JOINTS = [[f'{leg}_{k}' for k in IK_ORDER] for leg in LEGS]
_ACTUATORS = [[f'{leg}_{k}' for k in ACTUATED] for leg in LEGS]
_F07 = [f'{leg}_F07' for leg in LEGS]
_F12 = 'F12'


class WalkData(NamedTuple):
    """One walk on the grid of ``/octopod/gait_phase`` stamps, time first.

    A topic the bag lacks gives an empty ``(0, …)`` array (``tau``, ``F07``, ``F12`` of a
    kinematics-only bag; ``theta_ddot`` without ``/octopod/joint_kinematics``); a tick the topic
    lacks (a node reported an error) is a NaN row.
    """

    name: str          # run name (the bag directory), e.g. 'line_plane_40s_dynamic'
    t: F64             # (N,) sim time [s]
    theta: F64         # (N, 8, 9) joint angles, IK_ORDER on the last axis [rad]
    theta_dot: F64     # (N, 8, 9) their rates [rad/s]
    theta_ddot: F64    # (N, 8, 9) their accelerations [rad/s²]
    tau: F64           # (N, 8, 3) actuator torques τ1i, τ2i, τ3i of θ2, θ6, θ19 [N·m]
    F07: F64           # (N, 8, 3) ground -> foot force, world axes [N]
    F12: F64           # (N, 3) module 1 -> module 2 force at the spherical joint, world axes [N]
    stance: NDArray[np.bool_]   # (N, 8) True = foot on the ground
    step: NDArray[np.int64]     # (N,) gait step index


# --------------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------------


def _joint_block(msg: Any, field: str, wanted: list[list[str]], *, where: str) -> F64 | None:
    """Field ``field`` of a joint message as a (8, k) array by name; None if the field is empty."""
    values = list(getattr(msg, field, []))
    if not values:
        return None
    flat = _by_name(msg.name, values, [n for row in wanted for n in row], where=where)
    return np.asarray(flat, dtype=np.float64).reshape(len(wanted), len(wanted[0]))


def load_walk(bag_dir: Path | str) -> WalkData:
    """Read one octopod walk (a rosbag2 directory written by the runner) into arrays.

    Samples are matched by header stamp (integer ns) onto the grid of ``/octopod/gait_phase``
    (published at every tick); joints, torques and forces are placed by name, so the order of the
    names in a message does not matter. Joint data come from ``/octopod/joint_kinematics``, else
    from ``/octopod/joint_states`` (then ``theta_ddot`` is empty).

    Raises:
        ValueError: the bag has no ``/octopod/gait_phase`` messages, or names are missing.
        FileNotFoundError, rosbags errors: ``bag_dir`` is not a readable bag (not converted).
    """
    bag_dir = Path(bag_dir)
    per_topic = messages_by_stamp(bag_dir, list(TOPICS))
    t_ns, gait = grid(per_topic, GAIT_PHASE, bag_dir, 'an octopod walk')
    stance = np.array([_by_name(m.leg_name, list(m.stance), LEGS, where=f'{bag_dir} {GAIT_PHASE} t = {t} ns')
                       for t, m in zip(t_ns, gait, strict=True)], dtype=bool).reshape(-1, N_LEGS)
    step = np.array([int(m.step_index) for m in gait], dtype=np.int64)

    joints = per_topic[JOINT_KINEMATICS] or per_topic[JOINT_STATES]
    topic = JOINT_KINEMATICS if per_topic[JOINT_KINEMATICS] else JOINT_STATES
    q: dict[str, dict[int, F64]] = {'position': {}, 'velocity': {}, 'acceleration': {}}
    for t, m in joints.items():
        for field, out in q.items():
            block = _joint_block(m, field, _JOINTS, where=f'{bag_dir} {topic} t = {t} ns')
            if block is not None:
                out[t] = block
    tau = {}
    for t, m in per_topic[TORQUE_COMMAND].items():
        block = _joint_block(m, 'effort', _ACTUATORS, where=f'{bag_dir} {TORQUE_COMMAND} t = {t} ns')
        if block is not None:
            tau[t] = block
    F07, F12 = {}, {}
    for t, m in per_topic[DYNAMICS].items():
        where = f'{bag_dir} {DYNAMICS} t = {t} ns'
        flat = np.asarray(m.reaction_force, dtype=np.float64)
        if flat.size != 3 * len(m.reaction_name):
            msg = f'{where}: {len(m.reaction_name)} reactions but {flat.size} force values (x, y, z each)'
            raise ValueError(msg)
        forces = list(flat.reshape(-1, 3))
        F07[t] = np.asarray(_by_name(m.reaction_name, forces, _F07, where=where), dtype=np.float64)
        F12[t] = np.asarray(_by_name(m.reaction_name, forces, [_F12], where=where)[0], dtype=np.float64)
    joint_shape = (N_LEGS, N_Q)
    return WalkData(
        name=bag_dir.name,
        t=t_ns.astype(np.float64) * 1e-9,
        theta=_aligned(t_ns, q['position'], joint_shape),
        theta_dot=_aligned(t_ns, q['velocity'], joint_shape),
        theta_ddot=_aligned(t_ns, q['acceleration'], joint_shape),
        tau=_aligned(t_ns, tau, (N_LEGS, len(ACTUATED))),
        F07=_aligned(t_ns, F07, (N_LEGS, 3)),
        F12=_aligned(t_ns, F12, (3,)),
        stance=stance,
        step=step,
    )


# --------------------------------------------------------------------------------------------------
# Numbers
# --------------------------------------------------------------------------------------------------

def first_step(walk: WalkData) -> slice:
    """The samples of gait step 0 (one step: every leg swings once), as a slice of the time axis.

    Raises:
        ValueError: the walk has no step-0 samples, or they are not contiguous.
    """
    rows = np.flatnonzero(walk.step == 0)
    if rows.size == 0:
        msg = f'{walk.name}: no samples of step 0 (steps {np.unique(walk.step).tolist()})'
        raise ValueError(msg)
    if rows[-1] - rows[0] + 1 != rows.size:
        msg = f'{walk.name}: the step-0 samples are not contiguous'
        raise ValueError(msg)
    return slice(int(rows[0]), int(rows[-1]) + 1)


def mode_of(walk: WalkData) -> str | None:
    """``'static'`` or ``'dynamic'`` from the run name (the graph's ``<…>_<mode>``), else None."""
    for mode in ('static', 'dynamic'):
        if walk.name.endswith(f'_{mode}') or f'_{mode}_' in walk.name:
            return mode
    return None


def _peak(t: F64, values: F64) -> tuple[float | None, int | None, float | None]:
    """Largest finite value of ``values`` (N, 8), its leg (1-based) and time; Nones if there is none."""
    if values.size == 0 or not np.any(np.isfinite(values)):
        return None, None, None
    i, leg = np.unravel_index(int(np.nanargmax(values)), values.shape)
    return float(values[i, leg]), int(leg) + 1, float(t[i])


def summary(walk: WalkData) -> dict[str, Any]:
    """Peak |τ| per actuator type and the peak foot force, each with its leg (1..8) and time [s].

    Keys: ``tau_<θ>_peak`` [N·m], ``tau_<θ>_peak_leg``, ``tau_<θ>_peak_t`` for θ in theta2,
    theta6, theta19; ``F07_peak`` (largest ‖F07‖ [N]), ``F07_peak_leg``, ``F07_peak_t``;
    ``F07z_peak`` (largest vertical F07,z [N]) with ``_leg`` and ``_t``; ``duration`` [s],
    ``steps`` (count), ``step0_duration`` [s]. A quantity the walk lacks is None; NaN ticks are skipped.
    """
    out: dict[str, Any] = {'duration': float(walk.t[-1] - walk.t[0]) if walk.t.size else None,
                           'steps': int(np.unique(walk.step).size)}
    try:
        s0 = first_step(walk)
        out['step0_duration'] = float(walk.t[s0.stop - 1] - walk.t[s0.start])
    except ValueError:
        out['step0_duration'] = None
    tau = walk.tau if walk.tau.size else np.empty((0, N_LEGS, len(ACTUATED)))
    for j, name in enumerate(ACTUATED):
        out[f'tau_{name}_peak'], out[f'tau_{name}_peak_leg'], out[f'tau_{name}_peak_t'] = _peak(
            walk.t, np.abs(tau[:, :, j]))
    f07 = walk.F07 if walk.F07.size else np.empty((0, N_LEGS, 3))
    out['F07_peak'], out['F07_peak_leg'], out['F07_peak_t'] = _peak(walk.t, np.linalg.norm(f07, axis=-1))
    out['F07z_peak'], out['F07z_peak_leg'], out['F07z_peak_t'] = _peak(walk.t, f07[:, :, 2])
    return out


# --------------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------------

_ZERO = 1e-6  # a joint panel whose |values| stay below this [deg, deg/s, deg/s²] is drawn as ≡ 0
# Panel order of the joint grids: the actuated θ2, θ6, θ19 on the first row, then the passive joints.
_GRID = ('theta2', 'theta6', 'theta19', 'theta21', 'theta16', 'theta15', 'theta17', 'theta12', 'theta9')
_SYMBOL = {k: 'θ' + k.removeprefix('theta') for k in IK_ORDER}
_RATE_FIG = {k: f'2.{27 + i}' for i, k in enumerate(IK_ORDER)}    # Figs. 2.27–2.35 thesis §2.3.1–2.3.9 order
_ACCEL_FIG = {k: f'2.{36 + i}' for i, k in enumerate(IK_ORDER)}   # Figs. 2.36–2.44
_TORQUE_FIG = {'static': ('3.20', '3.21', '3.22'), 'dynamic': ('3.23', '3.23', '3.24')}  # sic: two "3.23"
_TAU_SYMBOL = ('τ1 (θ2)', 'τ2 (θ6)', 'τ3 (θ19)')


def _leg_style(leg: int) -> dict[str, Any]:
    """Legs 1–4 solid, 5–8 dashed; the same colour for leg i and its mirror leg i + 4."""
    return {'color': f'C{leg % 4}', 'linestyle': '-' if leg < 4 else '--', 'linewidth': 1.2,
            'label': f'leg {leg + 1}'}


def _swing_marks(ax: Any, t: F64, stance: NDArray[np.bool_]) -> None:
    """Light vertical lines where a leg lifts off or touches down."""
    if t.size < 2:
        return
    change = np.flatnonzero(np.any(stance[1:] != stance[:-1], axis=1)) + 1
    for i in change:
        ax.axvline(t[i], color='0.75', linewidth=0.6, zorder=0)


def _suffix(walk: WalkData, label: str) -> str:
    return f' — {label or walk.name}'


def _joint_figure(walk: WalkData, values: F64, path: Path, *, title: str, unit: str,
                  numbers: dict[str, str] | None, label: str) -> Path:
    s = first_step(walk)
    t, stance = walk.t[s], walk.stance[s]
    fig, axes = plt.subplots(3, 3, figsize=(15, 10.5), sharex=True, layout='constrained')
    for ax, k in zip(axes.flat, _GRID, strict=True):
        j = IK_ORDER.index(k)
        shown = np.degrees(values[s, :, j])
        for leg in range(N_LEGS):
            ax.plot(t, shown[:, leg], **_leg_style(leg))
        _swing_marks(ax, t, stance)
        peak = float(np.nanmax(np.abs(shown))) if np.any(np.isfinite(shown)) else 0.0
        if peak < _ZERO:  # e.g. θ̇15 ≡ 0 (Fig. 2.31): show a zero line, not autoscaled rounding noise
            ax.set_ylim(-1.0, 1.0)
            ax.text(0.5, 0.9, f'≡ 0 (max |·| = {peak:.1g} {unit})', transform=ax.transAxes, ha='center',
                    fontsize='small')
        kind = 'actuated' if j in ACTUATED_INDEX else 'passive'
        fig_no = f'Fig. {numbers[k]} — ' if numbers else ''
        ax.set_title(f'{fig_no}{_SYMBOL[k]} ({kind})', fontsize='medium')
        ax.set_ylabel(f'{_SYMBOL[k]} [{unit}]')
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel('t [s]')
    axes[0][0].legend(fontsize='x-small', ncol=2)
    fig.suptitle(f'{title}, step 0 (t = {t[0]:.2f}–{t[-1]:.2f} s; legs 1–4 solid, 5–8 dashed; '
                 f'grey: lift-off / touch-down){_suffix(walk, label)}')
    return _save(fig, path)


def _torque_figure(walk: WalkData, path: Path, label: str) -> Path:
    s = first_step(walk)
    t, stance = walk.t[s], walk.stance[s]
    mode = mode_of(walk)
    fig, axes = plt.subplots(3, 1, figsize=(11, 10.5), sharex=True, layout='constrained')
    for j, ax in enumerate(axes):
        for leg in range(N_LEGS):
            ax.plot(t, walk.tau[s, leg, j], **_leg_style(leg))
        _swing_marks(ax, t, stance)
        ax.axhline(0.0, color='0.5', linewidth=0.7)
        fig_no = f'Fig. {_TORQUE_FIG[mode][j]} — ' if mode else ''
        ax.set_title(f'{fig_no}{mode or ""} torque {_TAU_SYMBOL[j]}'.replace('  ', ' '), fontsize='medium')
        ax.set_ylabel(f'{_TAU_SYMBOL[j].split()[0]} [N·m]')
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize='x-small', ncol=4)
    axes[-1].set_xlabel('t [s]')
    figs = {'static': 'Figs. 3.20–3.22 — static', 'dynamic': 'Figs. 3.23–3.24 — dynamic'}.get(
        mode or '', 'Figs. 3.20–3.24 —')
    fig.suptitle(f'{figs} actuator torques, step 0 (legs 1–4 solid, 5–8 dashed){_suffix(walk, label)}')
    return _save(fig, path)


def _foot_force_figure(walk: WalkData, path: Path, label: str) -> Path:
    p = default_params()
    weight = p.total_mass * p.g
    fig, (ax_leg, ax_sum) = plt.subplots(2, 1, figsize=(13, 9), sharex=True, layout='constrained',
                                         height_ratios=(2, 1))
    for leg in range(N_LEGS):
        ax_leg.plot(walk.t, walk.F07[:, leg, 2], **_leg_style(leg))
    steps = np.flatnonzero(np.diff(walk.step) != 0) + 1
    for ax in (ax_leg, ax_sum):
        for i in steps:
            ax.axvline(walk.t[i], color='0.6', linewidth=0.7, linestyle=':', zorder=0)
        ax.grid(True, alpha=0.3)
    ax_leg.set_ylabel('F07,z [N]')
    ax_leg.set_title('vertical ground → foot force per leg (dotted: step boundaries; a lifted leg carries none)',
                     fontsize='medium')
    ax_leg.legend(fontsize='x-small', ncol=8, loc='upper center')
    total = walk.F07[:, :, 2].sum(axis=1)
    ax_sum.plot(walk.t, total, 'k-', linewidth=1.2, label='Σ F07,z')
    ax_sum.axhline(weight, color='C3', linestyle='--', linewidth=1.0, label=f'W = {weight:.2f} N')
    ax_sum.set_ylabel('Σ F07,z [N]')
    ax_sum.set_xlabel('t [s]')
    dev = np.nanmax(np.abs(total - weight)) if np.any(np.isfinite(total)) else np.nan
    ax_sum.set_title(f'sum of the vertical foot forces vs the weight (max |Σ − W| = {dev:.3g} N)',
                     fontsize='medium')
    ax_sum.legend(fontsize='small')
    fig.suptitle(f'Foot forces over the whole walk (not a thesis figure; §3.3.2){_suffix(walk, label)}')
    return _save(fig, path)


def write_figures(walk: WalkData, out_dir: Path | str, *, label: str = '') -> list[Path]:
    """Write the thesis figures of one walk as PNGs into ``out_dir`` (``label``: title suffix,
    default the run name).

    ``angles.png``, ``rates.png`` (one step); ``accelerations.png`` if the bag has
    ``/octopod/joint_kinematics``; ``torques.png`` (one step) and ``foot_forces.png`` (whole walk)
    if it has the dynamics topics.

    Returns:
        The paths written, in that order.

    Raises:
        ValueError: the walk has no step-0 samples (see :func:`first_step`).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    first_step(walk)  # refuse before writing anything
    written = [
        _joint_figure(walk, walk.theta, out_dir / 'angles.png', title='Figs. 2.17–2.26 — joint angles',
                      unit='deg', numbers=None, label=label),
        _joint_figure(walk, walk.theta_dot, out_dir / 'rates.png',
                      title='Figs. 2.27–2.35 — angular velocities', unit='deg/s', numbers=_RATE_FIG, label=label),
    ]
    if walk.theta_ddot.size:
        written.append(_joint_figure(walk, walk.theta_ddot, out_dir / 'accelerations.png',
                                     title='Figs. 2.36–2.44 — angular accelerations', unit='deg/s²',
                                     numbers=_ACCEL_FIG, label=label))
    if walk.tau.size:
        written.append(_torque_figure(walk, out_dir / 'torques.png', label))
    if walk.F07.size:
        written.append(_foot_force_figure(walk, out_dir / 'foot_forces.png', label))
    return written


def format_summary(peaks: dict[str, Any]) -> str:
    """One line of :func:`summary`'s numbers."""
    def num(key: str, unit: str) -> str:
        value = peaks[key]
        if value is None:
            return '-'
        return f"{value:.4g} {unit} (leg {peaks[f'{key}_leg']}, t = {peaks[f'{key}_t']:.2f} s)"

    taus = ', '.join(f"|τ {k}| max {num(f'tau_{k}_peak', 'N·m')}" for k in ACTUATED)
    step0 = '-' if peaks['step0_duration'] is None else f"{peaks['step0_duration']:.2f} s"
    return (f"{taus}; ‖F07‖ max {num('F07_peak', 'N')}; {peaks['steps']} steps, step 0 {step0}")


def main(argv: Iterable[str] | None = None) -> int:
    """Command line: ``python -m octopod_ros.visuals.figures BAG --out DIR [--label TEXT]``."""
    parser = argparse.ArgumentParser(prog='octopod_figures', description=__doc__.split('\n\n')[0])
    parser.add_argument('bag', type=Path, help='rosbag2 run directory of an octopod walk')
    parser.add_argument('--out', type=Path, default=None, help='default: <bag>/../figures_<run name>')
    parser.add_argument('--label', default='', help='title suffix (default: the run name)')
    args = parser.parse_args(None if argv is None else list(argv))
    walk = load_walk(args.bag)
    print(f'{walk.name}: {format_summary(summary(walk))}')
    out = args.out if args.out is not None else args.bag.parent / f'figures_{walk.name}'
    for path in write_figures(walk, out, label=args.label):
        print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""Plant runs of the octopod from their bags: arrays, figures of merit and figures.

:func:`load_plant_run` reads a plant-graph bag into a :class:`~octopod_ros.core.plant.PlantRun`
(every topic matched by header stamp onto the grid of ``/octopod/tracking_error``, joints and
forces placed by name; in a balance-controller run the commanded torques and computed F07 are the
controller's, ``/octopod/joint_command`` and ``/octopod/control_dynamics``), and
:func:`load_control_report` its controller's report (the plan's required μ, the QP's active
friction constraints and status per tick); :func:`~octopod_ros.core.plant.plant_metrics` turns
them into numbers; :func:`write_tracking_comparison` draws the tracking error of several runs side
by side (``tracking_error_all.png``); :func:`write_plant_figures` draws

* ``<run>_cg_path.png``: planned vs measured module-1 CG path (top view and height along x);
* ``<run>_tracking_error.png``: module-1 CG error x, y, z and its norm over time;
* ``<run>_foot_forces.png``: measured contact force vs the computed F07 (x and z; minimum norm or
  contact QP, what the dynamics node published) of legs 1 and 3 over 4 s around the first tick where
  a stance foot is asked to pull (F07,z < 0; the plant cannot pull: those ticks are marked; the
  middle of the run if none), stance shaded.

Usage::

    python -m octopod_ros.visuals.plant_figures output/octopod/line_plane_40s_plant_closed_loop --out /tmp/figs
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import matplotlib

from closed_chain_sim.core.types import F64

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from closed_chain_sim.runtime.bags.bag_arrays import aligned, by_name, grid, messages_by_stamp, save_figure
from octopod_ros.core.params import ACTUATED_JOINT_NAMES, N_LEGS
from octopod_ros.core.plant import PULL_TOL, PlantRun, ground_plane, plant_metrics, pull_ticks
from octopod_ros.topics import (
    CONTACTS,
    CONTROL_DYNAMICS,
    CONTROL_REPORT,
    DYNAMICS,
    GAIT_PHASE,
    JOINT_COMMAND,
    LEG_NAMES,
    MEASURED_JOINT_STATES,
    MEASURED_POSE_TOPICS,
    MODULE_POSE,
    TORQUE_COMMAND,
    TRACKING_ERROR,
)

__all__ = ['FIGURE_LEGS', 'ControlReport', 'load_control_report', 'load_plant_run', 'main', 'write_plant_figures',
           'write_tracking_comparison']


# The recorded topics read here.
POSES = (MODULE_POSE['module1'], MODULE_POSE['module2'])
TOPICS = (*POSES, *MEASURED_POSE_TOPICS, GAIT_PHASE, CONTACTS, DYNAMICS, TORQUE_COMMAND, MEASURED_JOINT_STATES,
          TRACKING_ERROR, CONTROL_DYNAMICS, JOINT_COMMAND, CONTROL_REPORT)
LEGS = LEG_NAMES
FIGURE_LEGS = (1, 3)  # a long leg of module 1 and a short one (1-based)
WINDOW = 4.0  # [s] shown of the foot forces (a whole walk's 30 steps would be unreadable)


def _pose(msg: Any) -> tuple[list[float], F64]:
    p, q = msg.pose.position, msg.pose.orientation
    return [p.x, p.y, p.z], Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()


def load_plant_run(bag_dir: Path | str) -> PlantRun:
    """Read one plant run (a rosbag2 directory of the plant graph) into arrays.

    Raises:
        ValueError: the bag has no ``/octopod/tracking_error`` messages (not a plant run), a tick
            lacks one of the topics, or names are missing.
        FileNotFoundError, rosbags errors: ``bag_dir`` is not a readable bag (not converted).
    """
    bag_dir = Path(bag_dir)
    per_topic = messages_by_stamp(bag_dir, TOPICS)
    t_ns, _ = grid(per_topic, TRACKING_ERROR, bag_dir, 'an octopod plant run')
    balance = bool(per_topic[CONTROL_DYNAMICS])  # the balance controller's run: its torques and F07
    computed_topic, tau_topic = (CONTROL_DYNAMICS, JOINT_COMMAND) if balance else (DYNAMICS, TORQUE_COMMAND)

    def at(topic: str, shape: tuple[int, ...], value: Any) -> F64:
        arr = aligned(t_ns, {t: value(m, f'{bag_dir} {topic} t = {t} ns') for t, m in per_topic[topic].items()},
                      shape)
        if arr.shape[0] != t_ns.size or np.isnan(arr).any():
            msg = f'{bag_dir}: {topic} lacks ticks of the plant run'
            raise ValueError(msg)
        return arr

    def poses(topics: tuple[str, ...]) -> tuple[F64, F64]:
        both = [at(topic, (12,), lambda m, _w: np.r_[(pose := _pose(m))[0], pose[1].ravel()]) for topic in topics]
        flat = np.stack(both, axis=1)
        return flat[..., :3], flat[..., 3:].reshape(-1, 2, 3, 3)

    planned, measured = poses(POSES), poses(MEASURED_POSE_TOPICS)
    stance = at(GAIT_PHASE, (N_LEGS,), lambda m, w: by_name(m.leg_name, list(m.stance), LEGS, where=w))
    contact = {
        'in': at(CONTACTS, (N_LEGS,), lambda m, w: by_name(m.name, list(m.in_contact), LEGS, where=w)),
        'force': at(CONTACTS, (N_LEGS, 3), lambda m, w: by_name(m.name, np.reshape(m.force, (-1, 3)).tolist(), LEGS,
                                                                 where=w)),
        'slip': at(CONTACTS, (N_LEGS,), lambda m, w: by_name(m.name, list(m.slip), LEGS, where=w)),
    }
    computed = at(computed_topic, (N_LEGS, 3), lambda m, w: by_name(
        m.reaction_name, np.reshape(m.reaction_force, (-1, 3)).tolist(), [f'{leg}_F07' for leg in LEGS], where=w))
    tau = at(tau_topic, (24,), lambda m, w: by_name(m.name, list(m.effort), ACTUATED_JOINT_NAMES, where=w))
    effort = at(MEASURED_JOINT_STATES, (24,),
                lambda m, w: by_name(m.name, list(m.effort), ACTUATED_JOINT_NAMES, where=w))
    return PlantRun(name=bag_dir.name, t=np.asarray(t_ns * 1e-9, dtype=np.float64), x_plan=planned[0],
                    R_plan=planned[1], x_meas=measured[0], R_meas=measured[1], stance=stance.astype(bool),
                    in_contact=contact['in'].astype(bool), force=contact['force'], slip=contact['slip'], F07=computed,
                    tau_cmd=tau, effort=effort)


class ControlReport(NamedTuple):
    """The balance controller's report of a run (``/octopod/control_report``), per tick.

    Attributes:
        t: (N,) tick times [s].
        required_mu: (N,) the plan's required μ (least friction of a contact-feasible distribution).
        active: (N,) stance feet at the edge of their cone in the controller's QP.
        status: (N,) 0 ok, 1 relaxed, 2 infeasible.
    """

    t: F64
    required_mu: F64
    active: NDArray[np.int64]
    status: NDArray[np.int64]

    def summary(self) -> str:
        """One line: the plan's largest required μ and where, the active friction constraints, the
        relaxed and infeasible ticks."""
        k = int(np.argmax(self.required_mu))
        return (f'plan needs mu >= {self.required_mu[k]:.3f} at t = {self.t[k]:.2f} s (tick {k}); QP friction '
                f'constraints active on {int(np.count_nonzero(self.active))} ticks '
                f'({int(self.active.sum())} foot-ticks, at most {int(self.active.max())} feet at once); '
                f'{int(np.count_nonzero(self.status == 1))} relaxed, {int(np.count_nonzero(self.status == 2))} '
                'infeasible ticks')


def load_control_report(bag_dir: Path | str) -> ControlReport | None:
    """The controller's report of a plant-run bag, or None if it has none (a baseline run)."""
    # with the tracking error beside it: a topic list naming no topic of the bag would read them all
    per_topic = messages_by_stamp(bag_dir, (CONTROL_REPORT, TRACKING_ERROR))[CONTROL_REPORT]
    if not per_topic:
        return None
    t_ns = np.array(sorted(per_topic), dtype=np.int64)
    xyz = np.array([[per_topic[t].vector.x, per_topic[t].vector.y, per_topic[t].vector.z] for t in t_ns])
    return ControlReport(t=np.asarray(t_ns * 1e-9, dtype=np.float64), required_mu=xyz[:, 0],
                         active=xyz[:, 1].astype(np.int64), status=xyz[:, 2].astype(np.int64))


def write_tracking_comparison(runs: Sequence[tuple[str, PlantRun]], out: Path | str) -> Path:
    """Module-1 CG error |e| over time of several runs in one figure (log scale), each labelled."""
    fig, ax = plt.subplots(figsize=(11, 5))
    for label, run in runs:
        e = np.linalg.norm(run.x_meas[:, 0] - run.x_plan[:, 0], axis=-1) * 1e3
        ax.semilogy(run.t, np.maximum(e, 1e-4), lw=0.9, label=label)
    ax.axhline(5.0, color='k', ls=':', lw=0.8, label='5 mm')
    ax.set_xlabel('t [s]')
    ax.set_ylabel('module-1 CG error |measured - planned| [mm]')
    ax.set_title('tracking error of the plant runs, every controller side by side', fontsize=9)
    ax.grid(alpha=0.3, which='both')
    ax.legend(loc='best', fontsize=7)
    fig.tight_layout()
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_figure(fig, path)


def _cg_path(run: PlantRun) -> Any:
    fig, (top, side) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for ax, j, label in ((top, 1, 'y [m]'), (side, 2, 'z [m]')):
        ax.plot(run.x_plan[:, 0, 0], run.x_plan[:, 0, j], 'k--', lw=1.2, label='planned')
        ax.plot(run.x_meas[:, 0, 0], run.x_meas[:, 0, j], 'C0', lw=1.0, label='measured (plant)')
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    top.set_title(f'{run.name}: module-1 CG path', fontsize=9)
    top.legend(loc='best', fontsize=8)
    side.set_xlabel('x [m]')
    fig.tight_layout()
    return fig


def _tracking_error(run: PlantRun) -> Any:
    e = (run.x_meas[:, 0] - run.x_plan[:, 0]) * 1e3
    fig, ax = plt.subplots(figsize=(9, 4))
    for j, axis in enumerate('xyz'):
        ax.plot(run.t, e[:, j], lw=0.9, label=f'e_{axis}')
    ax.plot(run.t, np.linalg.norm(e, axis=-1), 'k', lw=1.2, label='|e|')
    ax.set_xlabel('t [s]')
    ax.set_ylabel('module-1 CG error [mm]')
    ax.set_title(f'{run.name}: tracking error (measured - planned)', fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(loc='best', fontsize=8, ncol=4)
    fig.tight_layout()
    return fig


def _window(run: PlantRun) -> slice:
    """At most :data:`WINDOW` s of the run around its first pull tick (else its middle)."""
    pull = np.flatnonzero(pull_ticks(run))
    centre = run.t[pull[0]] if pull.size else 0.5 * (run.t[0] + run.t[-1])
    lo = np.searchsorted(run.t, min(max(run.t[0], centre - 0.5 * WINDOW), run.t[-1] - WINDOW))
    hi = np.searchsorted(run.t, run.t[lo] + WINDOW, side='right')
    return slice(int(lo), int(hi))


def _foot_forces(run: PlantRun) -> Any:
    shown = _window(run)
    fields: dict[str, Any] = {f: getattr(run, f)[shown] for f in PlantRun._fields[1:]}
    run = run._replace(**fields)
    fig, axes = plt.subplots(2, len(FIGURE_LEGS), figsize=(11, 6), sharex=True)
    for col, leg in enumerate(FIGURE_LEGS):
        i = leg - 1
        for row, (j, axis) in enumerate(((2, 'z'), (0, 'x'))):
            ax = axes[row, col]
            ax.fill_between(run.t, 0, 1, where=run.stance[:, i], color='0.92', transform=ax.get_xaxis_transform(),
                            label='planned stance')
            ax.plot(run.t, run.F07[:, i, j], 'k--', lw=0.9, label='computed F07 (dynamics or controller node)')
            ax.plot(run.t, run.force[:, i, j], 'C3', lw=0.8, label='measured contact force')
            if j == 2:
                pull = run.stance[:, i] & (run.F07[:, i, 2] < -PULL_TOL)
                ax.plot(run.t[pull], run.F07[pull, i, 2], 'bv', ms=3, label='F07,z < 0 (plant cannot pull)')
            ax.set_ylabel(f'leg {leg}  F_{axis} [N]')
            ax.grid(alpha=0.3)
        axes[0, col].set_title(f'leg {leg}')
        axes[1, col].set_xlabel('t [s]')
    axes[0, 0].legend(loc='upper right', fontsize=7)
    fig.suptitle(f'{run.name}: foot forces, world axes, t = {run.t[0]:.2f}..{run.t[-1]:.2f} s', fontsize=10)
    fig.tight_layout()
    return fig


def write_plant_figures(run: PlantRun, out_dir: Path | str) -> list[Path]:
    """Write the three figures of a run into ``out_dir`` (created); returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [save_figure(draw(run), out / f'{run.name}_{name}.png')
            for name, draw in (('cg_path', _cg_path), ('tracking_error', _tracking_error),
                               ('foot_forces', _foot_forces))]


def main(argv: list[str] | None = None) -> int:
    """Print the figures of merit of plant-run bags and write their figures; exit 2 (one line
    naming the bag) for a directory that is not a readable plant run."""
    parser = argparse.ArgumentParser(prog='octopod_ros.visuals.plant_figures', description=__doc__.split('\n')[0])
    parser.add_argument('bags', nargs='+', help='plant-run bag directories')
    parser.add_argument('--out', default=None, help='figure directory (default: <bag parent>/figures)')
    parser.add_argument('--pd-only', action='store_true', help='the runs had no feedforward')
    parser.add_argument('--surface', default='z', help="the runs' walking surface (a plane), for the ground normal")
    args = parser.parse_args(argv)
    try:
        normal = ground_plane(args.surface).normal
        runs = [load_plant_run(bag) for bag in args.bags]
    except (ValueError, OSError) as err:  # ParameterError is a ValueError
        print(f'{parser.prog}: error: {err}', file=sys.stderr)
        return 2
    for bag, run in zip(args.bags, runs, strict=True):
        print(run.name, plant_metrics(run, feedforward=not args.pd_only, normal=normal))
        for path in write_plant_figures(run, args.out or Path(bag).parent / 'figures'):
            print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())

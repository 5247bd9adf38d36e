"""Figures of the diamond as a pick-and-place robot (the thesis' purpose, García Gálvez 2008, ch. 1, 5).

* ``workspace.png``: the reachable workspace of both IK branches, coloured by the actuation
  Jacobian's inverse condition number 1/κ(J24), the contour of the rectangle's bound, the working
  rectangle and the cycle's path drawn on it;
* ``cycle_torques.png``: τ2, τ4 and θ̇2, θ̇4 over one cycle, time-optimal against the quintic, with
  the bounds τ_max (and the timing's share of it) and ω_max.

Drawn from the library's plan and runs (:mod:`diamond_ros.core.pick_place`); millimetres and
degrees on the plots only.

Usage::

    python -m diamond_ros.visuals.figures_pick --out /tmp/figs [--payload 0.1]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np

from diamond_ros.core import APPENDIX_B, DiamondParams, ik_position, ik_velocity, inverse_dynamics
from diamond_ros.core.pick_place import CyclePlan, PickPlaceConfig, plan_cycles
from diamond_ros.core.workspace import flipped_branch, workspace_map

__all__ = ['cycle_torque_figure', 'main', 'workspace_figure']


def workspace_figure(p: DiamondParams, plan: CyclePlan, path: Path) -> Path:
    """The workspace map of both branches with the working rectangle and the cycle (``workspace.png``)."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    for ax, branch_p, title in ((axes[0], p, f'IK branch {p.branch} (the robot\'s)'),
                                (axes[1], flipped_branch(p), 'both elbows flipped')):
        wmap = workspace_map(branch_p)
        mesh = ax.pcolormesh(wmap.xs * 1e3, wmap.ys * 1e3, wmap.measures.lci, vmin=0.0, vmax=0.75,
                             cmap='viridis', shading='auto')
        ax.contour(wmap.xs * 1e3, wmap.ys * 1e3, np.nan_to_num(wmap.measures.lci), [plan.config.min_lci],
                   colors='w', linewidths=0.8)
        ax.contour(wmap.xs * 1e3, wmap.ys * 1e3, np.nan_to_num(wmap.measures.parallel, nan=1.0), [0.05],
                   colors='r', linewidths=0.8)
        ax.set_title(title)
        ax.set_xlabel('x [mm]')
        ax.set_aspect('equal')
    r = plan.rectangle
    axes[0].add_patch(plt.Rectangle((r.x_min * 1e3, r.y_min * 1e3), r.width * 1e3, r.height * 1e3, fill=False,
                                    ec='orange', lw=1.5, label=f'working rectangle {r.width * 1e3:.0f} × '
                                                               f'{r.height * 1e3:.0f} mm'))
    q = plan.path.points()
    axes[0].plot(q[:, 0] * 1e3, q[:, 1] * 1e3, 'w-', lw=1.5, label=f'{plan.config.shape} cycle, stroke '
                                                                    f'{plan.path.stroke * 1e3:.0f} mm')
    axes[0].legend(loc='upper center', fontsize=8)
    axes[0].set_ylabel('y [mm]')
    fig.colorbar(mesh, ax=axes, label='1/κ(J24)  (white: the rectangle\'s bound; red: 1/κ(A) = 0.05, type II)')
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _one_cycle(p: DiamondParams, plan: CyclePlan) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t, τ (feedforward of the plan, payload while held if known) and θ̇a over the first cycle."""
    t_ns = np.arange(0, plan.cycle_ns + 1, 500_000, dtype=np.int64)  # 0.5 ms
    ref = plan.reference(t_ns)
    held = plan.held(t_ns) & plan.config.payload_known
    tau = inverse_dynamics(p, ref.q, ref.qd, ref.qdd)
    loaded = dataclasses.replace(p, payload_mass=p.payload_mass + plan.config.payload)
    if np.any(held):
        tau[held] = inverse_dynamics(loaded, ref.q[held], ref.qd[held], ref.qdd[held])
    omega = ik_velocity(p, ik_position(p, ref.q), ref.qd)[:, (0, 2)]
    return t_ns * 1e-9, tau, omega


def cycle_torque_figure(p: DiamondParams, plans: dict[str, CyclePlan], path: Path) -> Path:
    """τ2, τ4 and θ̇2, θ̇4 over one cycle for each timing (``cycle_torques.png``)."""
    fig, axes = plt.subplots(2, 2, figsize=(12, 6), sharex=True)
    styles = {'time_optimal': '-', 'quintic': '--'}
    for name, plan in plans.items():
        t, tau, omega = _one_cycle(p, plan)
        for j, joint in enumerate(('2', '4')):
            axes[0, j].plot(t, tau[:, j], styles.get(name, ':'), label=f'{name} ({plan.cycle_ns * 1e-9:.3f} s)')
            axes[1, j].plot(t, omega[:, j], styles.get(name, ':'), label=name)
            axes[0, j].set_title(f'τ{joint}')
            axes[1, j].set_title(f'θ̇{joint}')
    config = next(iter(plans.values())).config
    for j in range(2):
        for bound, style in ((config.tau_max, 'r-'), (config.limits.tau_plan, 'r:')):
            axes[0, j].axhline(bound, color=style[0], ls=style[1:], lw=0.8)
            axes[0, j].axhline(-bound, color=style[0], ls=style[1:], lw=0.8)
        axes[1, j].axhline(config.omega_max, color='r', lw=0.8)
        axes[1, j].axhline(-config.omega_max, color='r', lw=0.8)
    _label_cycle_axes(axes)
    return _save(fig, f'One {config.shape} cycle, payload {config.payload:g} kg: time-optimal vs quintic '
                 f'(τ_max {config.tau_max:g} N·m, dotted: the timing\'s {1 - config.headroom:.0%})', path)


def cycle_series_figure(series: dict[str, tuple[CyclePlan, np.ndarray, np.ndarray, np.ndarray]], path: Path) -> Path:
    """τ2, τ4 applied and θ̇2, θ̇4 measured over the first cycle of recorded runs, per timing
    (``series``: timing -> (plan, t [s], τ (n, 2) [N·m], θ̇ (n, 2) [rad/s]); the demo's bags)."""
    fig, axes = plt.subplots(2, 2, figsize=(12, 6), sharex=True)
    styles = {'time_optimal': '-', 'quintic': '--'}
    for name, (plan, t, tau, omega) in series.items():
        first = t <= plan.cycle_ns * 1e-9
        for j, joint in enumerate(('2', '4')):
            axes[0, j].step(t[first], tau[first, j], styles.get(name, ':'), where='post',
                            label=f'{name} ({plan.cycle_ns * 1e-9:.3f} s)')
            axes[1, j].plot(t[first], omega[first, j], styles.get(name, ':'), label=name)
            axes[0, j].set_title(f'τ{joint} applied (largest in each tick)')
            axes[1, j].set_title(f'θ̇{joint} measured')
    config = next(iter(series.values()))[0].config
    for j in range(2):
        for sign in (1, -1):
            axes[0, j].axhline(sign * config.tau_max, color='r', lw=0.8)
            axes[1, j].axhline(sign * config.omega_max, color='r', lw=0.8)
    _label_cycle_axes(axes)
    return _save(fig, f'One {config.shape} cycle from the bags, payload {config.payload:g} kg: time-optimal vs quintic '
                 f'(red: τ_max {config.tau_max:g} N·m, ω_max {config.omega_max:g} rad/s)', path)


def main(argv: Iterable[str] | None = None) -> int:
    """``python -m diamond_ros.visuals.figures_pick --out DIR``: both figures for the standard cycle."""
    parser = argparse.ArgumentParser(prog='python -m diamond_ros.visuals.figures_pick',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('--out', type=Path, required=True, help='output folder (created)')
    parser.add_argument('--payload', type=float, default=0.1, help='payload [kg] (default: 0.1)')
    parser.add_argument('--shape', default='standard', help='transfer shape (default: standard)')
    args = parser.parse_args(None if argv is None else list(argv))
    args.out.mkdir(parents=True, exist_ok=True)
    p = APPENDIX_B
    plans = {timing: plan_cycles(p, PickPlaceConfig(timing=timing, payload=args.payload, shape=args.shape))
             for timing in ('time_optimal', 'quintic')}
    for written in (workspace_figure(p, plans['time_optimal'], args.out / 'workspace.png'),
                    cycle_torque_figure(p, plans, args.out / 'cycle_torques.png')):
        print(written)
    return 0


if __name__ == '__main__':
    sys.exit(main())


def _label_cycle_axes(axes: Any) -> None:
    """Units of the torque (top) and speed (bottom) rows of a cycle figure, its legend."""
    for j in range(axes.shape[1]):
        axes[0, j].set_ylabel('N·m')
        axes[1, j].set_ylabel('rad/s')
        axes[1, j].set_xlabel('t [s]')
    axes[0, 0].legend(fontsize=8)


def _save(fig: Any, title: str, path: Path) -> Path:
    """Title ``fig``, write it to ``path`` and close it."""
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

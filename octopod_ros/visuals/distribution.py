"""Two octopod walks that differ in their force distribution, side by side, from their bags: the
normal forces of two legs, Σ F·n against the weight, the peak actuator torques, and the ticks
with a pulling foot (``force_distribution.png``; the thesis' minimum norm against the contact QP).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.runtime.bags.bag_arrays import messages_by_stamp
from closed_chain_sim.runtime.bags.bag_arrays import save_figure as _save
from octopod_ros.core.params import N_LEGS, default_params
from octopod_ros.topics import DYNAMICS

from .figures import WalkData

__all__ = ['PULL_TOL', 'ContactCounts', 'contact_counts', 'distribution_figure', 'distribution_of']

F64 = NDArray[np.float64]

PULL_TOL = 1e-7  # a stance foot with F·n below −PULL_TOL [N] pulls on the ground


class ContactCounts(NamedTuple):
    """Contact figures of one walk (plane walks: the normal is world z)."""

    distribution: str      # 'min_norm' or 'contact_qp' (the recorded field; '' if the bag predates it)
    ticks: int             # ticks with forces
    pulling_ticks: int     # ticks with a stance foot F07,z < −PULL_TOL
    min_normal: float      # smallest stance-foot F07,z [N]
    violation_ticks: int   # ticks with a recorded contact_violation > PULL_TOL (friction or normal)
    max_violation: float   # largest recorded contact_violation [N]


def distribution_of(bag_dir: Path | str) -> tuple[str, F64]:
    """(force distribution, per-tick contact violation [N]) as recorded on ``/octopod/dynamics``."""
    msgs = messages_by_stamp(bag_dir, [DYNAMICS])[DYNAMICS]
    names = {str(getattr(m, 'force_distribution', '')) for m in msgs.values()}
    violation = np.array([float(getattr(msgs[t], 'contact_violation', 0.0)) for t in sorted(msgs)])
    return (names.pop() if len(names) == 1 else ','.join(sorted(names))), violation


def contact_counts(walk: WalkData, bag_dir: Path | str) -> ContactCounts:
    """How often the stance feet of ``walk`` pull, and the recorded contact violations."""
    fz = np.where(walk.stance, walk.F07[..., 2], np.inf) if walk.F07.size else np.empty((0, N_LEGS))
    distribution, violation = distribution_of(bag_dir)
    return ContactCounts(
        distribution=distribution, ticks=int(fz.shape[0]),
        pulling_ticks=int((fz < -PULL_TOL).any(axis=1).sum()),
        min_normal=float(np.nanmin(fz)) if fz.size else float('nan'),
        violation_ticks=int((violation > PULL_TOL).sum()),
        max_violation=float(violation.max()) if violation.size else 0.0)


_DIST_STYLE = {'min_norm': {'color': 'C0', 'linestyle': '--', 'linewidth': 1.0},
               'contact_qp': {'color': 'C3', 'linestyle': '-', 'linewidth': 1.1}}


def distribution_figure(walks: list[tuple[WalkData, ContactCounts]], path: Path | str,
                        legs: tuple[int, int] = (1, 5)) -> Path:
    """One figure comparing walks that differ in their force distribution.

    Panels: F07,z (= F·n on the plane) of ``legs`` (1-based; one per module by default), Σ F07,z
    against the weight W, and the largest |τ| over the legs per actuator type; the legend gives
    each walk's count of ticks with a pulling stance foot.
    """
    p = default_params()
    weight = p.total_mass * p.g
    fig, axes = plt.subplots(5, 1, figsize=(13, 15), sharex=True, layout='constrained')
    for walk, counts in walks:
        style = _DIST_STYLE.get(counts.distribution, {'linewidth': 1.0})
        name = counts.distribution or walk.name
        label = f'{name} ({counts.pulling_ticks} ticks with a pulling foot)'
        for ax, leg in zip(axes[:2], legs, strict=True):
            ax.plot(walk.t, np.where(walk.stance[:, leg - 1], walk.F07[:, leg - 1, 2], np.nan), label=label, **style)
        label = name
        axes[2].plot(walk.t, walk.F07[:, :, 2].sum(axis=1), label=label, **style)
        peaks = np.abs(walk.tau).max(axis=1)  # (N, 3): largest |τ1|, |τ2|, |τ3| over the legs
        axes[3].plot(walk.t, peaks[:, 0], label=label, **style)
        axes[4].plot(walk.t, peaks[:, 1:].max(axis=1), label=label, **style)
    for ax, leg in zip(axes[:2], legs, strict=True):
        ax.axhline(0.0, color='k', linewidth=0.8)
        ax.set_ylabel(f'leg {leg} F07,z [N]')
        ax.set_title(f'normal force of leg {leg} while in stance (below 0: the foot pulls on the ground)',
                     fontsize='medium')
    axes[2].axhline(weight, color='k', linestyle=':', linewidth=1.0, label=f'W = {weight:.2f} N')
    axes[2].set_ylabel('Σ F07,z [N]')
    axes[2].set_title('sum of the normal forces against the weight (both equal W + Σ m a_z)', fontsize='medium')
    axes[3].set_ylabel('max |τ1| [N·m]')
    axes[3].set_title('largest hip torque τ1 (θ2) over the legs', fontsize='medium')
    axes[4].set_ylabel('max |τ2|, |τ3| [N·m]')
    axes[4].set_title('largest five-bar torque τ2 (θ6), τ3 (θ19) over the legs', fontsize='medium')
    axes[4].set_xlabel('t [s]')
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize='small', loc='upper right')
    names = ' vs '.join(c.distribution or w.name for w, c in walks)
    fig.suptitle(f'Force distributions side by side: {names} (the thesis is min_norm)')
    return _save(fig, Path(path))

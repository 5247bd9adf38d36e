"""What a robot gives the sweep: its figures of merit, declared once, and the two ways to get them.

A robot registers a :class:`SweepSupport` on its registry entry
(:class:`~closed_chain_sim.runtime.graph.registry.Robot`): the :class:`Figure` columns of its rows, the
library path (``run``: one function of the run spec returning the run's :class:`Outcome`, with the
cores the graph's nodes run), the same figures computed from a graph's bag (``from_bag``), and
optionally a cheap check of a spec beyond its fields' bounds (``check``: e.g. that a free-text
expression parses), run on every combination before anything runs, the key of work runs share
(``share``: runs of one key go to one worker, one after the other, which computes that work once)
and an estimate of a run's cost (``cost``: the longest runs start first). Plain Python: no rclpy.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Generic, TypeVar, cast

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import ClosedChainError
from closed_chain_sim.spec.run import RunSpec

__all__ = ['DESIGN_GROUPS', 'Figure', 'Outcome', 'RunRefused', 'SweepSupport', 'node_core', 'peak', 'rms']

S = TypeVar('S', bound=RunSpec)
CoreT = TypeVar('CoreT')
#: the groups of figures the design table lists, subject by subject (the worst case of each)
DESIGN_GROUPS = ('actuator', 'reaction')


@dataclass(frozen=True)
class Figure:
    """One figure of merit: a float column of the results table.

    Attributes:
        name: the column, e.g. ``'tau_peak_leg1_theta2'``.
        unit: SI unit ('' for a count or a ratio).
        description: one line, for the report.
        group: ``'actuator'`` or ``'reaction'`` (rows of the design table: its worst case over the
            sweep and the run that causes it, per :attr:`subject`), or '' (reported, not tabled).
        subject: the actuator or body the figure is of (a design-table row), e.g. ``'leg1_theta2'``.
        quantity: what it is of the subject (a design-table column), e.g. ``'peak |tau|'``.
    """

    name: str
    unit: str
    description: str
    group: str = ''
    subject: str = ''
    quantity: str = ''


class RunRefused(ClosedChainError, ValueError):  # noqa: N818  (a status, as the rows name it)
    """The run's cores refused its spec when they were built (a plan the planner refuses, a
    trajectory outside the workspace): the row's status is ``refused``, as ``run_graph`` exits 2."""


@dataclass(frozen=True)
class Outcome:
    """What one run gave: its figures (by :attr:`Figure.name`; a figure the run has no value of
    is absent, NaN in the table) and, if it did not finish, why (then the figures are those of
    the part that ran)."""

    figures: Mapping[str, float] = field(default_factory=dict)
    failure: str = ''


@dataclass(frozen=True)
class SweepSupport(Generic[S]):
    """A robot's part of the sweep (on its registry entry).

    Attributes:
        figures: every figure its runs report (the table's figure columns, in this order).
        run: the library path: the run's :class:`Outcome` computed with the cores the graph's
            nodes run, without ROS. Raises :class:`RunRefused` when the cores refuse the spec.
        from_bag: the same figures from the bag of the run's graph (``spec``, bag directory).
        check: raises ParameterError for a spec the cores would refuse that a cheap test finds
            (run on every combination before anything runs); None: the spec's own checks only.
        warm_up: imports what the runs need (called once in each worker as it starts, and before
            each run is timed, a no-op once done), so that a row's wall time is its run's alone;
            None: nothing.
        share: the key of the work a run shares with others (the octopod's plan, IK and required
            friction): the runs of one key are one task of a worker, run one after the other, so
            the library path computes that work once (it keeps the last key's work); None: none.
        cost: a run's cost in any unit common to the robot's runs (e.g. the ticks it simulates):
            the tasks start longest first, so the last to finish are short; None: in index order.
    """

    figures: tuple[Figure, ...]
    run: Callable[[S], Outcome]
    from_bag: Callable[[S, Path], Outcome]
    check: Callable[[S], None] | None = None
    warm_up: Callable[[], None] | None = None
    share: Callable[[S], str] | None = None
    cost: Callable[[S], float] | None = None

    def names(self) -> tuple[str, ...]:
        """The figure columns, in order."""
        return tuple(f.name for f in self.figures)

    @classmethod
    def of_module(cls, figures: tuple[Figure, ...], module: str, check: Callable[[S], None] | None = None, *,
                  share: Callable[[S], str] | None = None, cost: Callable[[S], float] | None = None
                  ) -> SweepSupport[S]:
        """The support whose library path and bag figures are ``library_run(spec)`` and
        ``bag_figures(spec, bag)`` of ``module``, imported when a worker first needs them (its
        ``warm_up``): the robot's registry entry stays light (no node module, no rclpy)."""

        def run(spec: S) -> Outcome:
            return cast('Outcome', importlib.import_module(module).library_run(spec))

        def from_bag(spec: S, bag: Path) -> Outcome:
            return cast('Outcome', importlib.import_module(module).bag_figures(spec, bag))

        def warm_up() -> None:
            importlib.import_module(module)

        return cls(figures, run, from_bag, check, warm_up, share, cost)


def node_core(check_parameters: Callable[[Mapping[str, object]], CoreT], values: Mapping[str, Mapping[str, object]],
              node: str) -> CoreT:
    """The core a node class builds from its parameter values in a run's graph (its
    ``check_parameters``: the validation and the core object of a graph run), for a library path.

    Args:
        check_parameters: the node class's ``check_parameters``.
        values: each node's parameter values in the graph, by node name.
        node: the node's name.

    Raises:
        RunRefused: the node refuses its values (the message is the node's).
    """
    try:
        return check_parameters(values[node])
    except (ClosedChainError, ValueError) as err:
        raise RunRefused(str(err)) from err


def peak(values: ArrayLike, axis: int | tuple[int, ...] = 0) -> np.ndarray:
    """max |values| along ``axis`` over the finite entries (NaN where there is none): a peak
    magnitude over time, e.g. ``peak(tau)`` (N, 8, 3) -> (8, 3)."""
    a = np.abs(np.asarray(values, dtype=np.float64))
    finite = np.isfinite(a)
    out = np.where(finite, a, -np.inf).max(axis=axis, initial=-np.inf)
    return np.where(finite.any(axis=axis), out, np.nan)


def rms(values: ArrayLike) -> float:
    """Root mean square of the finite entries of ``values`` (NaN if there is none)."""
    a = np.asarray(values, dtype=np.float64)
    a = a[np.isfinite(a)]
    return float(np.sqrt(np.mean(a**2))) if a.size else math.nan

"""Run a sweep into its results table: the combinations without a row, as the workers' tasks
(:func:`~.jobs.tasks_of`: the runs that share work together, longest first) on the chosen backend,
each finished row written as it arrives; a sweep stopped (a signal) or killed resumes where it
stopped (:mod:`.table`).
"""

from __future__ import annotations

import os
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from closed_chain_sim.runtime.graph.domains import DEFAULT_DOMAINS
from closed_chain_sim.runtime.nodes.node_main import StopSignals
from closed_chain_sim.spec.files import spec_data

from .backends import pool_rows, ray_rows
from .jobs import Job, tasks_of
from .progress import Progress
from .spec import SweepSpec
from .table import ResultTable, parameter_values

__all__ = ['SweepOptions', 'SweepResult', 'run_sweep', 'table_digest']


@dataclass(frozen=True)
class SweepOptions:
    """How a sweep runs (none of it changes a row but its wall time and bag path).

    Attributes:
        workers: runs at once (the pool's processes, or a local Ray cluster's CPUs).
        ray: '' (the local pool), ``'auto'`` (a local Ray cluster) or a Ray cluster's address.
        graph: run each run's ROS graph (else the library path).
        keep_bags: with ``graph``, the folder the bags are kept in ('': removed after their figures).
        domains: with ``graph``, the ROS domain ids the graphs use, ``range(*domains)``.
        overwrite: start the table afresh.
        retry_failed: run again the runs whose row says ``failed``.
        quiet: no progress output.
    """

    workers: int = field(default_factory=lambda: os.cpu_count() or 1)
    ray: str = ''
    graph: bool = False
    keep_bags: str = ''
    domains: tuple[int, int] = DEFAULT_DOMAINS
    overwrite: bool = False
    retry_failed: bool = False
    quiet: bool = False


@dataclass(frozen=True)
class SweepResult:
    """The state of a sweep's table after a run of the sweep.

    Attributes:
        table: the results table.
        total: combinations of the sweep.
        counts: rows in the table by status.
        ran: runs made by this call.
        signum: the signal that stopped it early, or None.
    """

    table: Path
    total: int
    counts: Counter[str]
    ran: int
    signum: int | None = None

    @property
    def complete(self) -> bool:
        """Every combination has its row."""
        return sum(self.counts.values()) == self.total


def table_digest(sweep: SweepSpec, options: SweepOptions) -> str:
    """What a table's rows are results of: the sweep's runs and the path that computes them."""
    return f'{sweep.digest()}-{"graph" if options.graph else "library"}'


def run_sweep(sweep: SweepSpec, table_path: Path | str, options: SweepOptions | None = None) -> SweepResult:
    """Run every combination of ``sweep`` that has no row in ``table_path`` yet.

    Raises:
        ParameterError: the table holds another sweep (without ``overwrite``), or a backend's
            refusal (Ray not installed, a local Ray cluster outside a loopback-only namespace).
    """
    options = options or SweepOptions()
    entry = sweep.robot
    assert entry.sweep is not None  # a SweepSpec is only made for a robot with sweep support
    meta = {'robot': entry.name, 'digest': table_digest(sweep, options), 'swept': list(sweep.swept),
            'spec': sweep.text, 'combinations': len(sweep.combinations),
            'path': 'graph' if options.graph else 'library'}
    table = ResultTable(table_path, entry.spec, entry.sweep.figures, meta, overwrite=options.overwrite)
    done = table.done()
    retry = {name for name, row in done.items() if options.retry_failed and row.get('status') == 'failed'}
    todo = [c for c in sweep.combinations if c.run_name not in done or c.run_name in retry]
    params = {c.run_name: parameter_values(c.spec) for c in todo}
    bags = str(Path(options.keep_bags).resolve()) if options.keep_bags else ''
    jobs = [Job(c.index, c.run_name, entry.name, spec_data(c.spec), options.graph, bags, options.domains)
            for c in todo]
    tasks = tasks_of(jobs, [c.spec for c in todo], entry.sweep, options.workers)
    progress = Progress(len(sweep.combinations), len(sweep.combinations) - len(todo), quiet=options.quiet)
    ran = 0
    with StopSignals() as stop:
        rows = ray_rows(tasks, options.ray, options.workers, stop) if options.ray else \
            pool_rows(tasks, options.workers, stop)
        try:
            for row in rows:
                row.update(params[str(row['run_name'])])
                table.add(row)
                progress.update(row)
                ran += 1
        finally:
            progress.close()
            table.close()
        signum = stop.signum
    counts = Counter(str(r.get('status')) for r in table.done().values())
    return SweepResult(Path(table_path), len(sweep.combinations), counts, ran, signum)

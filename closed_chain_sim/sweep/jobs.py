"""One run of a sweep, as a worker process runs it: the library path, or the run's ROS graph in a
process of its own with a ROS domain of its own (``--graph``).

A :class:`Job` is plain data (it crosses to a pool worker or a Ray task); a worker's task is a
tuple of jobs (:func:`tasks_of`: the runs that share work, longest tasks first), run one after the
other (:func:`run_task`); :func:`run_job` returns the run's row of results: its status (``ok``;
``refused``: the cores refused the spec, as ``run_graph`` exits 2; ``failed``: it stopped or a
tick failed, with the message), its figures (those of the part that ran, for a failed run), its
wall time and, with ``--keep-bags``, its bag.
"""

from __future__ import annotations

import functools
import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from closed_chain_sim.core.errors import ClosedChainError
from closed_chain_sim.runtime.bags.output import check_output, prepare_output
from closed_chain_sim.runtime.graph.domains import format_domains
from closed_chain_sim.runtime.graph.registry import Robot, robot
from closed_chain_sim.spec.files import SPEC_FILE, spec_from_data, spec_text
from closed_chain_sim.spec.run import RunSpec

from .figures import Outcome, RunRefused, SweepSupport

__all__ = ['STATUSES', 'Job', 'Task', 'entry', 'run_job', 'run_task', 'tasks_of']

#: a row's status
STATUSES = ('ok', 'refused', 'failed')
_EXIT_USAGE, _EXIT_FAILED_TICKS = 2, 3  # run_graph's exit codes (closed_chain_sim.runtime.runner)


@dataclass(frozen=True)
class Job:
    """One run to make.

    Attributes:
        index: the combination's index in the sweep.
        run_name: its run name (the row's key).
        robot: the robot's registry name.
        spec: the run spec as its YAML document (:func:`closed_chain_sim.spec.files.spec_data`).
        graph: run the ROS graph (else the library path).
        bags: with ``graph``, the folder the bag is kept in ('' : a temporary folder, removed).
        domains: with ``graph``, the ROS domain ids it may use, ``range(*domains)``.
    """

    index: int
    run_name: str
    robot: str
    spec: dict[str, object]
    graph: bool = False
    bags: str = ''
    domains: tuple[int, int] = (70, 100)


#: a worker's task: jobs run one after the other in one process (they share work: :func:`tasks_of`)
Task = tuple[Job, ...]


def tasks_of(jobs: Sequence[Job], specs: Sequence[RunSpec], support: SweepSupport[Any], workers: int) -> list[Task]:
    """The workers' tasks of ``jobs`` (``specs``: their run specs, in the same order).

    The jobs of one :attr:`~.figures.SweepSupport.share` key are one task, in index order (the
    worker computes their shared work once), cut into near-equal tasks of at most
    ceil(jobs / (2 workers)) jobs, so that every worker has at least two tasks to balance; the
    tasks are ordered by their total :attr:`~.figures.SweepSupport.cost`, longest first (the last
    to finish are short: the workers end together), ties in index order. Without ``share`` each
    job is a task; without ``cost``, the tasks keep the index order.
    """
    groups: dict[str, list[tuple[Job, RunSpec]]] = {}
    for i, (job, spec) in enumerate(zip(jobs, specs, strict=True)):
        key = support.share(spec) if support.share is not None else str(i)
        groups.setdefault(key, []).append((job, spec))
    largest = max(1, math.ceil(len(jobs) / (2 * max(1, workers))))
    tasks: list[list[tuple[Job, RunSpec]]] = []
    for members in groups.values():
        parts = math.ceil(len(members) / largest)
        tasks += [members[k::parts] for k in range(parts)]
    cost = support.cost

    def order(task: list[tuple[Job, RunSpec]]) -> tuple[float, int]:
        return (-sum(cost(spec) for _, spec in task) if cost is not None else 0.0, task[0][0].index)

    return [tuple(job for job, _ in sorted(task, key=lambda m: m[0].index)) for task in sorted(tasks, key=order)]


def run_task(task: Task) -> list[dict[str, object]]:
    """The rows of ``task``'s jobs, run one after the other in this process (:func:`run_job`)."""
    return [run_job(job) for job in task]


@functools.lru_cache(maxsize=8)
def entry(name: str) -> Robot[Any]:
    """A worker's registry entry of ``name``, looked up once (the entry points' scan costs ~25 ms)."""
    return robot(name)


def run_job(job: Job) -> dict[str, object]:
    """Run ``job`` and return its row: ``index``, ``run_name``, ``status``, ``message``,
    ``wall_time`` [s], ``bag`` and the figures (a figure the run has no value of is NaN).

    A run's own error becomes its row (refused or failed, with the message); an unexpected
    exception too (``failed``, its type named), so one run cannot stop a sweep.
    """
    registered = entry(job.robot)
    sweep: SweepSupport[RunSpec] | None = registered.sweep
    if sweep is None:
        msg = f'robot {job.robot!r} registers no sweep support'
        raise ClosedChainError(msg)
    if sweep.warm_up is not None:
        sweep.warm_up()  # the worker's imports, once: not part of a run's wall time
    start = time.perf_counter()
    spec = spec_from_data(registered.spec, job.spec, where=job.run_name)
    bag = ''
    try:
        if job.graph:
            outcome, bag = _graph_run(job, sweep, spec)
        else:
            outcome = sweep.run(spec)
        status, message = ('failed', outcome.failure) if outcome.failure else ('ok', '')
    except RunRefused as err:
        outcome, status, message = Outcome(), 'refused', str(err)
    except (ClosedChainError, ValueError, RuntimeError, TimeoutError) as err:
        outcome, status, message = Outcome(), 'failed', str(err)
    except Exception as err:  # a defect of one run is that run's row, not the end of the sweep
        outcome, status, message = Outcome(), 'failed', f'internal error: {type(err).__name__}: {err}'
    unknown = sorted(set(outcome.figures) - set(sweep.names()))
    if unknown:
        status, message = 'failed', f'internal error: figures {unknown} are not declared by the robot'
    row: dict[str, object] = {'index': job.index, 'run_name': job.run_name, 'status': status, 'message': message,
                              'wall_time': time.perf_counter() - start, 'bag': bag}
    row.update({name: float(outcome.figures.get(name, math.nan)) for name in sweep.names()})
    return row


def _graph_run(job: Job, sweep: SweepSupport[RunSpec], spec: RunSpec) -> tuple[Outcome, str]:
    """Run the spec's graph with ``run_graph`` in a process of its own (its own session: a Ctrl-C of
    the sweep reaches the sweep alone, and the process dies with this worker) on a leased ROS
    domain, and compute the figures from its bag.

    The bag is recorded in a temporary folder (in ``job.bags`` when kept: a run killed midway
    leaves a ``.partial-*`` folder there, never a torn bag under the run's name) and, when kept,
    moved to ``<job.bags>/<run name>`` once complete (replacing the bag of an earlier try).
    """
    keep = Path(job.bags) if job.bags else None
    if keep is not None:
        keep.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f'.partial-{job.run_name}-', dir=keep) as tmp:
        spec_file = Path(tmp) / SPEC_FILE
        spec_file.write_text(spec_text(spec))
        out = Path(tmp) / 'bags'
        # the run leases a free id of the sweep's range itself (the runtime's lease, as every run)
        env = {**os.environ, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
        env.pop('ROS_STATIC_PEERS', None)
        cmd = [sys.executable, '-m', 'closed_chain_sim.sweep.graph_child', str(os.getpid()), '--from-bag',
               str(spec_file), '--output-dir', str(out), '--domain-pool', format_domains(job.domains)]
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False, start_new_session=True)
        lines = [line for line in (proc.stderr + proc.stdout).splitlines() if line.strip()]
        if proc.returncode == _EXIT_USAGE:
            errors = [line.split('error: ', 1)[-1] for line in lines if line.startswith('run_graph: error:')]
            raise RunRefused(errors[-1] if errors else ' | '.join(lines[-3:]))
        if proc.returncode not in (0, _EXIT_FAILED_TICKS):
            msg = f'run_graph exited {proc.returncode}: ' + ' | '.join(lines[-3:])
            raise RuntimeError(msg)
        bag = out / spec.run_name()
        outcome = sweep.from_bag(spec, bag)
        failure = ''
        if proc.returncode == _EXIT_FAILED_TICKS:
            summary = [line for line in proc.stdout.splitlines() if 'failed tick' in line]
            failure = summary[-1].split('; ', 1)[-1] if summary else 'ticks failed'
        kept = ''
        if keep is not None:
            final = keep / spec.run_name()
            check_output(final, overwrite=True)  # only a complete bag of the same run is replaced
            prepare_output(final)
            os.replace(bag, final)
            kept = str(final)
        return Outcome(outcome.figures, failure), kept

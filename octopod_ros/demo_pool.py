"""One pool of worker processes for every graph run of the octopod demo (docs/decisions/octopod-demo-pool.md).

The demo's graphs (the thesis computation, the baseline plant runs, the balance controller's runs,
the open loop, the scripted-command run, the terrain walks) are independent: each has its own run
spec, bag and ROS domain. :func:`run_pool` runs them all in ``workers`` processes (the machine's
cores), so no core idles while a serial block or a smaller pool finishes, and hands each result to
its report in the order given — a run's lines are printed as soon as it and every run before it are
done, so the output has the same order whatever finishes first.

Each worker runs :func:`~closed_chain_sim.runtime.runner.run_spec` in process (the nodes, the
recorder and the clock in the worker, on a ROS domain leased for the run, as a single run does) and
returns the run's :class:`~closed_chain_sim.runtime.runner.RunResult` with the CPU time the worker
spent on it. Workers are spawned (no fork of a process that holds DDS threads) and die with the
demo (the parent-death signal of :func:`~closed_chain_sim.runtime.nodes.node_main.die_with_parent`).
"""

from __future__ import annotations

import multiprocessing
import os
import resource
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import NamedTuple

from closed_chain_sim.runtime.nodes.node_main import die_with
from closed_chain_sim.runtime.runner import RunResult
from closed_chain_sim.spec.run import with_values

from .runspec import OctopodRun

__all__ = ['LOADED_MACHINE', 'WORKERS', 'InOrder', 'PoolRun', 'loaded_machine', 'pool_line', 'run_pool']

WORKERS = 2  # graphs at once (the machine's cores)
# several graphs at once on a shared machine: a 40 s walk may take longer than the runner's 600 s
# whole-run and 10 s per-tick limits (measured: 627 s at load 12); the limits are not part of the run
LOADED_MACHINE = {'timeout': 3600.0, 'stall_timeout': 120.0}


class PoolRun(NamedTuple):
    """One graph run of the pool: its result (None if the run raised), the worker's CPU time on it
    [s] (user + system, the graph's nodes included), its wall time [s] and the error ('' if none)."""

    spec: OctopodRun
    result: RunResult | None
    cpu: float
    wall: float
    error: str = ''

    @property
    def bag(self) -> Path:
        """The run's bag directory."""
        return self.spec.bag_path() if self.result is None else self.result.bag

    def finished(self) -> RunResult | None:
        """The run's result, or None (and one line saying why) if it stopped without one."""
        if self.result is None:
            print(f'{self.bag.name}: the run stopped: {self.error}', flush=True)
        return self.result


def loaded_machine(spec: OctopodRun) -> OctopodRun:
    """``spec`` with the runner's time limits of :data:`LOADED_MACHINE` (several graphs at once)."""
    return with_values(spec, dict(LOADED_MACHINE))


def _cpu() -> float:
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def run_one(spec: OctopodRun) -> PoolRun:
    """Run one graph in this process (a worker's job): its result, CPU and wall time, or the error
    that stopped it (the bag so far is closed by the runner)."""
    from closed_chain_sim.runtime.runner import run_spec

    cpu0, wall0 = _cpu(), time.perf_counter()
    try:
        result: RunResult | None = run_spec(spec, overwrite=True)  # reruns replace the demo's own bag
        error = ''
    except Exception as err:  # reported with the run it stopped; the other runs go on
        result, error = None, f'{type(err).__name__}: {err}'
    return PoolRun(spec, result, _cpu() - cpu0, time.perf_counter() - wall0, error)


class InOrder:
    """Hands runs to their reports in the order of their index, each as soon as every run before it
    is in (:func:`run_pool`'s reporting, whatever order the runs end in)."""

    def __init__(self, reports: Sequence[Callable[[PoolRun], None]] | None, progress: Callable[[str], None]) -> None:
        self.reports, self.progress = reports, progress
        self.done: dict[int, PoolRun] = {}
        self.reported = 0

    def add(self, i: int, run: PoolRun) -> None:
        """Run ``i`` ended: one progress line, then the reports now due."""
        self.done[i] = run
        self.progress(f'[demo] {run.bag.name}: done, wall {run.wall:.1f} s, CPU {run.cpu:.1f} s'
                      + (f'; {run.error}' if run.error else ''))
        while self.reported in self.done:
            if self.reports is not None:
                self.reports[self.reported](self.done[self.reported])
            self.reported += 1


def run_pool(specs: Sequence[OctopodRun], reports: Sequence[Callable[[PoolRun], None]] | None = None, *,
             workers: int = WORKERS, progress: Callable[[str], None] | None = None,
             run: Callable[[OctopodRun], PoolRun] = run_one) -> list[PoolRun]:
    """Run every spec (started in the order given) in ``workers`` processes, and call ``reports[i]``
    with run i as soon as runs 0..i are all done (so in the order given, :class:`InOrder`); returns
    the runs in that order.

    ``progress`` gets one line per run as it ends (in the order they end: wall and CPU time).
    ``workers`` ≤ 1 runs them one after the other in this process (``run`` is the job: a test
    passes its own).
    """
    order = InOrder(reports, progress or (lambda _line: None))
    if workers <= 1:
        for i, spec in enumerate(specs):
            order.add(i, run(spec))
        return [order.done[i] for i in range(len(specs))]
    context = multiprocessing.get_context('spawn')
    with ProcessPoolExecutor(max_workers=min(workers, max(1, len(specs))), mp_context=context,
                             initializer=die_with, initargs=(os.getpid(),)) as pool:
        futures: dict[Future[PoolRun], int] = {pool.submit(run, spec): i for i, spec in enumerate(specs)}
        pending = set(futures)
        while pending:
            ended, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in sorted(ended, key=futures.__getitem__):
                i = futures[future]
                try:
                    pool_run = future.result()
                except Exception as err:  # a worker that died: the run is reported failed
                    pool_run = PoolRun(specs[i], None, 0.0, 0.0, f'{type(err).__name__}: {err}')
                order.add(i, pool_run)
    return [order.done[i] for i in range(len(specs))]


def pool_line(runs: Sequence[PoolRun], wall: float, workers: int = WORKERS) -> str:
    """One line: runs, their CPU time in all, the pool's wall time, the load average."""
    cpu = sum(r.cpu for r in runs)
    return (f'demo pool: {len(runs)} graph runs in {wall:.1f} s wall ({workers} at once), their CPU time '
            f'{cpu:.1f} s ({cpu / max(workers, 1):.1f} s on {workers} unloaded cores); load average '
            f'{os.getloadavg()[0]:.1f}')

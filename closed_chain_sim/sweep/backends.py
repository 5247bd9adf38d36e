"""Where a sweep's runs execute: a local process pool (the default), or a Ray cluster.

Both run :func:`~closed_chain_sim.sweep.jobs.run_task` in worker processes, one task (the runs
that share work, :func:`~closed_chain_sim.sweep.jobs.tasks_of`) per worker at a time, submitted in
the order given (longest first), and yield each row as its task finishes; nothing is scheduled
beyond what the pool or Ray do. A pool worker imports the robots' cores once, as it starts
(:func:`_init_worker`), before its first task.
Every worker computes with one BLAS/OpenMP thread (:data:`THREAD_ENV`): a worker per core, and
the same bits whatever the backend or the number of workers (docs/decisions/sweep-one-thread-per-worker.md).

Ray on a local cluster (``ray='auto'``) starts Ray's own services on this machine with 127.0.0.1
as the node address, no dashboard and no usage statistics; Ray's API server still asks cloud
metadata addresses (169.254.169.254) at start, whatever these settings, so a local cluster is
started only in a network namespace that has nothing but loopback (:func:`loopback_only`; the
command line enters one itself where the machine allows it, docs/decisions/sweep-ray-loopback.md).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import socket
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.nodes.node_main import StopSignals, die_with

from .jobs import Task, entry, run_task

__all__ = ['THREAD_ENV', 'loopback_only', 'pool_rows', 'ray_rows', 'warm_up', 'worker_env']

#: the environment of every worker: one thread per BLAS/OpenMP pool
THREAD_ENV = {'OPENBLAS_NUM_THREADS': '1', 'OMP_NUM_THREADS': '1', 'MKL_NUM_THREADS': '1'}
#: Ray's settings for a local cluster: no usage statistics, the node on the loopback address
RAY_ENV = {'RAY_USAGE_STATS_ENABLED': '0', 'RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER': '0'}


@contextlib.contextmanager
def worker_env(extra: dict[str, str] | None = None) -> Iterator[None]:
    """:data:`THREAD_ENV` (and ``extra``) in this process's environment while workers start
    (they inherit it before they import numpy); restored after."""
    values = {**THREAD_ENV, **(extra or {})}
    before = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _init_worker(parent: int, pids: multiprocessing.SimpleQueue[int], robots: tuple[str, ...]) -> None:
    """A pool worker: dies with the sweep (parent-death signal), leaves Ctrl-C to the sweep, tells
    the sweep its process id (to be stopped when the sweep is) and imports the cores of
    ``robots`` (their sweep support's ``warm_up``), once."""
    die_with(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    pids.put(os.getpid())
    warm_up(robots)


def warm_up(robots: Sequence[str]) -> None:
    """Import the cores the runs of ``robots`` need (each robot's sweep support's ``warm_up``)."""
    for name in robots:
        support = entry(name).sweep
        if support is not None and support.warm_up is not None:
            support.warm_up()


def _robots(tasks: Sequence[Task]) -> tuple[str, ...]:
    return tuple(sorted({job.robot for task in tasks for job in task}))


def pool_rows(tasks: Sequence[Task], workers: int, stop: StopSignals | None = None) -> Iterator[dict[str, object]]:
    """The rows of ``tasks`` from a pool of ``workers`` processes, each task's as it finishes.

    Stops early when ``stop`` records a signal: what has not started is cancelled, the runs in
    flight are stopped (their rows are not made; a resumed sweep runs them), the workers end.
    """
    if not tasks:
        return
    context = multiprocessing.get_context('spawn')  # a fresh interpreter: no state copied from this one
    pids: multiprocessing.SimpleQueue[int] = context.SimpleQueue()
    with worker_env():
        pool = ProcessPoolExecutor(max_workers=max(1, min(workers, len(tasks))), mp_context=context,
                                   initializer=_init_worker, initargs=(os.getpid(), pids, _robots(tasks)))
        # submitted in order: the pool hands them out first come, first served
        pending: set[Future[list[dict[str, object]]]] = {pool.submit(run_task, task) for task in tasks}
    stopped = False
    try:
        while pending:
            done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for future in done:
                yield from future.result()
            if stop is not None and stop.requested:
                stopped = True
                return
    finally:
        for future in pending:
            future.cancel()
        while stopped and not pids.empty():  # the runs in flight: stopped, not waited for
            with contextlib.suppress(ProcessLookupError):
                os.kill(pids.get(), signal.SIGTERM)
        with contextlib.suppress(BrokenProcessPool):
            pool.shutdown(wait=True, cancel_futures=True)


def loopback_only() -> bool:
    """True if this process's network namespace has no interface but loopback (the kernel's list
    for this namespace; ``/sys/class/net`` shows the namespace sysfs was mounted in)."""
    try:
        names = [name for _, name in socket.if_nameindex()]
    except OSError:
        return False
    return names == ['lo']


def ray_rows(tasks: Sequence[Task], address: str, workers: int, stop: StopSignals | None = None
             ) -> Iterator[dict[str, object]]:
    """The rows of ``tasks`` from Ray tasks (one CPU each), each task's as it finishes.

    Args:
        address: ``'auto'``: start a local cluster of ``workers`` CPUs (loopback only, module
            docstring); else the address of a running cluster (``ray.init(address=...)``).

    Raises:
        ParameterError: Ray is not installed, or ``'auto'`` outside a loopback-only namespace.
    """
    try:
        import ray
    except ImportError as err:
        msg = '--ray: Ray is not installed (pip install ray==2.60.0, requirements-test.txt)'
        raise ParameterError(msg) from err
    if not tasks:
        return
    runtime_env = {'env_vars': dict(THREAD_ENV)}
    if address == 'auto':
        if not loopback_only():
            msg = ("--ray auto: a local Ray cluster's services contact cloud metadata addresses at start; run "
                   'the sweep in a network namespace with only loopback (e.g. unshare -n, scripts/netns.sh), '
                   'or give --ray ADDRESS of a running cluster')
            raise ParameterError(msg)
        with worker_env(RAY_ENV):
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, configure_logging=False,
                     runtime_env=runtime_env)
    else:
        ray.init(address=address, log_to_driver=False, configure_logging=False, runtime_env=runtime_env)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(run_task)
        pending = [remote.remote(task) for task in tasks]
        while pending:
            done, pending = ray.wait(pending, num_returns=1, timeout=0.5)
            for ref in done:
                yield from ray.get(ref)
            if stop is not None and stop.requested:
                for ref in pending:
                    ray.cancel(ref, force=True)
                return
    finally:
        ray.shutdown()

"""The sweep machinery's goals, side by side in one run (docs/decisions/sweep-*.md).

Run:  . scripts/env.sh && nice python bench/bench_sweep.py [--spec SPEC.yaml] [--validate 1000] [--rounds 1]
      [--no-one]

On a 24-run sweep (default: ``sweeps/octopod_actuator_sizing.yaml``, the octopod's dynamics up
slopes 0-0.3 in 30, 40 and 60 s with both force distributions), every worker and this process on
one BLAS thread:

* the serial loop: the library path of each run, one after the other in index order, in this
  process (what a shell loop over ``run_graph`` was, without its start-up per run), imports done
  before timing; the runs of one walk follow each other, so it reuses a walk's plan, IK and
  required friction as a worker does (octopod_ros/library_run.py): the same work as the pool's;
* ``-j 2``: two workers: the speed-up over the serial loop (goal >= 1.8x on 2 cores), the workers'
  start included;
* ``-j 1`` (unless ``--no-one``): the sweep with one worker process: per-run overhead of the
  machinery = (its wall time - the worker's one-time start - the runs as the worker timed them)
  / runs, against the mean run (goal <= 5 %);
* the worker's one-time start (a fresh interpreter importing the robot's cores): a 1-run sweep of
  a short run of the spec's robot, less that run;
* the CPU time of each ``-j 2`` worker (its start and its tasks, sampled from /proc): on 2 free
  cores the pool would take the larger of the two (plus the spawn), so serial CPU time / the
  larger is the speed-up the pool's division of the work allows, whatever the machine's load;
* validation of a ``--validate``-combination spec (goal <= 2 s): in this process (imports done)
  and ``--check`` as a command (a fresh interpreter: imports included).

Each phase also reports its CPU time (this process, or the workers and this process) and what the
rest of the machine took meanwhile (``/proc/stat``'s busy time less ours): the cores left free for
us, ``free = cores - others / wall``. A serial loop can use one of them, a pool of 2 workers two:
the speed-up the free cores allow is min(2, free during -j 2) / min(1, free during the loop), and
the pool's speed-up is also given as a share of it. The phases are measured in interleaved rounds
and the minimum wall time of each is compared (other work on a shared machine only adds time);
the load average is printed with every round. Prints, asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

os.environ.update(OPENBLAS_NUM_THREADS='1', OMP_NUM_THREADS='1', MKL_NUM_THREADS='1')

import yaml

from closed_chain_sim.sweep.run import SweepOptions, run_sweep
from closed_chain_sim.sweep.spec import sweep_from_data

REPO = Path(__file__).resolve().parents[1]
DEFAULT_SPEC = REPO / 'sweeps' / 'octopod_actuator_sizing.yaml'
#: a short run of each robot: the 1-run sweep that measures a worker's start
SHORT_RUN: dict[str, dict[str, object]] = {'diamond': {'graph': 'kinematics', 'duration': 0.1},
                                           'octopod': {'graph': 'kinematics', 'duration': 2.0, 'gamma_f': 0.15}}
CORES = os.cpu_count() or 1
T = TypeVar('T')


def _load() -> str:
    return ' '.join(f'{v:.2f}' for v in os.getloadavg())


def _busy() -> float:
    """The machine's busy CPU time so far [core-s] (/proc/stat: all but idle and iowait)."""
    fields = [int(v) for v in Path('/proc/stat').read_text(encoding='ascii').split('\n', 1)[0].split()[1:]]
    return (sum(fields[:8]) - fields[3] - fields[4]) / os.sysconf('SC_CLK_TCK')


def _ours() -> float:
    """CPU time of this process and its reaped children (the pool's workers) [s]."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


class ChildCPU:
    """The CPU time of each child process of this one [s], sampled by a thread every ``period`` s
    (/proc: ``/proc/self/task/*/children``, each child's utime + stime; the last sample of a child
    before it ends: up to ``period`` short)."""

    def __init__(self, period: float = 0.2) -> None:
        self.period = period
        self.cpu: dict[int, float] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)

    def __enter__(self) -> ChildCPU:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()

    def _sample(self) -> None:
        tick = os.sysconf('SC_CLK_TCK')
        while not self._stop.wait(self.period):
            for children in Path('/proc/self/task').glob('*/children'):
                for pid in children.read_text(encoding='ascii').split():
                    try:
                        stat = Path(f'/proc/{pid}/stat').read_text(encoding='ascii')
                    except OSError:
                        continue
                    fields = stat.rsplit(')', 1)[1].split()
                    self.cpu[int(pid)] = (int(fields[11]) + int(fields[12])) / tick

    def workers(self, n: int) -> list[float]:
        """The ``n`` largest children's CPU times (the pool's workers; the others are helpers)."""
        return sorted(self.cpu.values(), reverse=True)[:n]


@dataclass(frozen=True)
class Phase:
    """One timed phase: its wall time, our CPU time and the rest of the machine's [s]."""

    wall: float
    cpu: float
    others: float

    @property
    def free(self) -> float:
        """The cores the rest of the machine left free, on average over the phase."""
        return max(0.0, CORES - self.others / self.wall)


def _said(phase: Phase) -> str:
    return f'{phase.wall:.1f} s ({phase.cpu:.1f} CPU-s, free cores {phase.free:.2f}; load {_load()})'


def _phase(fn: Callable[[], T]) -> tuple[Phase, T]:
    busy, ours, t0 = _busy(), _ours(), time.perf_counter()
    out = fn()
    wall, cpu = time.perf_counter() - t0, _ours() - ours
    return Phase(wall, cpu, max(0.0, _busy() - busy - cpu)), out


def _sweep_rows(sweep_data: dict[str, object], workers: int, tmp: Path, name: str) -> list[float]:
    """Run the sweep into ``tmp/<name>.parquet``; the rows' wall times."""
    run_sweep(sweep_from_data(sweep_data), tmp / f'{name}.parquet', SweepOptions(workers=workers, quiet=True,
                                                                                 overwrite=True))
    import pyarrow.parquet as pq

    return [float(w) for w in pq.read_table(tmp / f'{name}.parquet').column('wall_time').to_pylist()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--spec', type=Path, default=DEFAULT_SPEC, help='a sweep spec (default: %(default)s)')
    parser.add_argument('--validate', type=int, default=1000, help='combinations of the validation spec')
    parser.add_argument('--rounds', type=int, default=1, help='interleaved rounds (the minimum of each is kept)')
    parser.add_argument('--no-one', action='store_true', help='skip the -j 1 sweep (the per-run overhead)')
    args = parser.parse_args()
    data = yaml.safe_load(args.spec.read_text())
    data = {k: v for k, v in data.items() if k != 'table'}
    sweep = sweep_from_data(data)
    n = len(sweep.combinations)
    support = sweep.robot.sweep
    assert support is not None
    short: dict[str, object] = {'robot': sweep.robot.name, 'base': SHORT_RUN[sweep.robot.name]}
    print(f'load before: {_load()}; {n} runs of {sweep.robot.name}; cores: {CORES}', flush=True)

    if support.warm_up is not None:
        support.warm_up()
    serials: list[Phase] = []
    ones: list[Phase] = []
    twos: list[Phase] = []
    starts: list[float] = []
    machinery: list[float] = []
    worker_cpu: list[list[float]] = []
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir)
        for r in range(args.rounds):  # interleaved rounds; the minimum of each is compared (noise only adds)
            serials.append(_phase(lambda: [support.run(c.spec) for c in sweep.combinations])[0])
            print(f'round {r + 1}: serial {_said(serials[-1])}', flush=True)
            phase, runs = _phase(lambda: _sweep_rows(short, 1, tmp, 'start'))
            starts.append(phase.wall - sum(runs))
            with ChildCPU() as children:
                twos.append(_phase(lambda: _sweep_rows(data, 2, tmp, 'two'))[0])
            worker_cpu.append(children.workers(2))
            print(f'round {r + 1}: worker start {starts[-1]:.1f} s, -j 2 {_said(twos[-1])}, workers '
                  f'{" and ".join(f"{c:.1f}" for c in worker_cpu[-1])} CPU-s', flush=True)
            if not args.no_one:
                phase, runs = _phase(lambda: _sweep_rows(data, 1, tmp, 'one'))
                ones.append(phase)
                machinery.append((phase.wall - starts[-1] - sum(runs)) / n)
                print(f'round {r + 1}: -j 1 {_said(ones[-1])}', flush=True)
    serial, two = min(serials, key=lambda ph: ph.wall), min(twos, key=lambda ph: ph.wall)
    startup = min(starts)
    mean = serial.wall / n
    print(f'serial loop            {serial.wall:7.1f} s  ({mean:.2f} s a run; {serial.cpu / n:.2f} CPU-s a run; free '
          f'cores meanwhile {serial.free:.2f})')
    print(f'worker start           {startup:7.1f} s  (a fresh interpreter importing the cores, once per worker)')
    if ones:
        one = min(ones, key=lambda ph: ph.wall)
        print(f'sweep -j 1             {one.wall:7.1f} s  per-run overhead of the machinery '
              f'{min(machinery) * 1e3:+.0f} ms = {100 * min(machinery) / mean:+.1f} % of a run (goal <= 5 %: the '
              f'wall time less the worker start and the runs as the worker timed them); against the serial loop '
              f'{(one.wall - startup - serial.wall) / n * 1e3:+.0f} ms')
    allowed = min(2.0, two.free) / max(1e-9, min(1.0, serial.free))
    speedup = serial.wall / two.wall
    print(f'sweep -j 2             {two.wall:7.1f} s  speed-up over the serial loop {speedup:.2f}x (goal >= 1.8x), '
          f'{serial.wall / (two.wall - startup):.2f}x without the workers\' start; {two.cpu / n:.2f} CPU-s a run '
          f'(workers and this process); free cores meanwhile {two.free:.2f}: the free cores allow '
          f'{allowed:.2f}x, reached {100 * speedup / allowed:.0f} % of it', flush=True)
    for r, cpus in enumerate(worker_cpu):
        if len(cpus) == 2:
            print(f'-j 2 workers (round {r + 1}) {cpus[0]:7.1f} and {cpus[1]:.1f} CPU-s (start and tasks): on 2 free '
                  f'cores {serials[r].cpu / max(cpus):.2f}x the serial loop\'s {serials[r].cpu:.1f} CPU-s (the '
                  f'division of the work; goal >= 1.8x), balance {min(cpus) / max(cpus):.2f}', flush=True)

    big = {'robot': 'octopod', 'base': {'graph': 'dynamics'},
           'runs': [{'surface': f'z - {0.05 * k}*x', 'curve': ['gamma', '0', f'{0.05 * k}*gamma']} for k in range(5)],
           'grid': {'duration': [10.0 + k for k in range(args.validate // 50)], 'force_distribution':
                    ['min_norm', 'contact_qp'], 'mu': [0.5, 0.8, 1.0, 1.5, 2.0]}}
    t0 = time.perf_counter()
    count = len(sweep_from_data(big).combinations)
    inside = time.perf_counter() - t0
    with tempfile.NamedTemporaryFile('w', suffix='.yaml', delete=False) as f:
        yaml.safe_dump(big, f)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, '-m', 'closed_chain_sim.sweep', f.name, '--check'], capture_output=True,
                          text=True, check=False)
    command = time.perf_counter() - t0
    Path(f.name).unlink()
    print(f'validate {count} combinations: {inside:.2f} s in this process, {command:.2f} s as `--check` '
          f'(a fresh interpreter, imports included; exit {proc.returncode}) (goal <= 2 s)', flush=True)
    print(f'load after: {_load()}')


if __name__ == '__main__':
    main()

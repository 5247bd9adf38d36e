"""The sweep machinery's goals, side by side in one run (docs/decisions/sweep-*.md).

Run:  . scripts/env.sh && nice python bench/bench_sweep.py [--spec SPEC.yaml] [--validate 1000] [--rounds 2]

On a 24-run sweep (default: ``sweeps/octopod_actuator_sizing.yaml``, the octopod's dynamics up
slopes 0-0.3 in 30, 40 and 60 s with both force distributions), every worker and this process on
one BLAS thread:

* the serial loop: the library path of each run, one after the other, in this process (what a
  shell loop over ``run_graph`` was, without its start-up per run), imports done before timing;
* ``-j 1``: the sweep with one worker process: per-run overhead of the machinery = (its wall time
  - the worker's one-time start - the runs as the worker timed them) / runs, against the mean run
  (goal <= 5 %); and the same against the serial loop's runs (the runs' own noise included);
* ``-j 2``: two workers: the speed-up over the serial loop (goal >= 1.8x on 2 cores), the workers'
  start included;
* the worker's one-time start (a fresh interpreter importing the cores): a 1-run sweep of a
  ~10 ms run, less that run;
* validation of a ``--validate``-combination spec (goal <= 2 s): in this process (imports done)
  and ``--check`` as a command (a fresh interpreter: imports included).

The three are measured in interleaved rounds and the minimum of each is compared (other work on a
shared machine only adds time); the load is printed with every round: the figures are only as
good as the free cores. Prints, asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.update(OPENBLAS_NUM_THREADS='1', OMP_NUM_THREADS='1', MKL_NUM_THREADS='1')

import yaml

from closed_chain_sim.sweep.run import SweepOptions, run_sweep
from closed_chain_sim.sweep.spec import sweep_from_data

REPO = Path(__file__).resolve().parents[1]
DEFAULT_SPEC = REPO / 'sweeps' / 'octopod_actuator_sizing.yaml'


def _load() -> str:
    return ' '.join(f'{v:.2f}' for v in os.getloadavg())


def _sweep_wall(sweep_data: dict[str, object], workers: int, tmp: Path, name: str) -> tuple[float, list[float]]:
    sweep = sweep_from_data(sweep_data)
    t0 = time.perf_counter()
    run_sweep(sweep, tmp / f'{name}.parquet', SweepOptions(workers=workers, quiet=True, overwrite=True))
    wall = time.perf_counter() - t0
    import pyarrow.parquet as pq

    return wall, [float(w) for w in pq.read_table(tmp / f'{name}.parquet').column('wall_time').to_pylist()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--spec', type=Path, default=DEFAULT_SPEC, help='a sweep spec (default: %(default)s)')
    parser.add_argument('--validate', type=int, default=1000, help='combinations of the validation spec')
    parser.add_argument('--rounds', type=int, default=2, help='interleaved rounds (the minimum of each is kept)')
    args = parser.parse_args()
    data = yaml.safe_load(args.spec.read_text())
    data = {k: v for k, v in data.items() if k != 'table'}
    sweep = sweep_from_data(data)
    n = len(sweep.combinations)
    support = sweep.robot.sweep
    assert support is not None
    print(f'load before: {_load()}; {n} runs of {sweep.robot.name}; cores: {os.cpu_count()}', flush=True)

    if support.warm_up is not None:
        support.warm_up()
    serials, ones, twos, starts, machinery = [], [], [], [], []
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir)
        for r in range(args.rounds):  # interleaved rounds; the minimum of each is compared (noise only adds)
            t0 = time.perf_counter()
            for c in sweep.combinations:
                support.run(c.spec)
            serials.append(time.perf_counter() - t0)
            wall, runs = _sweep_wall({'robot': 'diamond', 'base': {'graph': 'kinematics', 'duration': 0.1}}, 1, tmp,
                                     'start')
            starts.append(wall - sum(runs))
            wall, runs = _sweep_wall(data, 1, tmp, 'one')
            ones.append(wall)
            machinery.append((wall - starts[-1] - sum(runs)) / n)
            twos.append(_sweep_wall(data, 2, tmp, 'two')[0])
            print(f'round {r + 1}: serial {serials[-1]:.1f} s, -j 1 {ones[-1]:.1f} s, -j 2 {twos[-1]:.1f} s, '
                  f'worker start {starts[-1]:.1f} s; load {_load()}', flush=True)
    serial, one, two, startup = min(serials), min(ones), min(twos), min(starts)
    mean = serial / n
    print(f'serial loop            {serial:7.1f} s  ({mean:.2f} s a run)')
    print(f'worker start           {startup:7.1f} s  (a fresh interpreter importing the cores, once per worker)')
    print(f'sweep -j 1             {one:7.1f} s  per-run overhead of the machinery {min(machinery) * 1e3:+.0f} ms = '
          f'{100 * min(machinery) / mean:+.1f} % of a run (goal <= 5 %: the wall time less the worker start and the '
          f'runs as the worker timed them); against the serial loop {(one - startup - serial) / n * 1e3:+.0f} ms')
    print(f'sweep -j 2             {two:7.1f} s  speed-up over the serial loop {serial / two:.2f}x (goal >= 1.8x), '
          f'{serial / (two - startup):.2f}x without the workers\' start', flush=True)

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

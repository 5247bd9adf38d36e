"""Does a run paced at real time keep up?  (docs/decisions/runtime-clock-pacing.md, live-driven-pace.md)

Goal: paced at rate 1.0, a 60 s cmdvel run with the plant lags the wall clock by ≤ 1 % (0.6 s)
at its end. Runs the graph (default the plant with the driven runs' settings, ``octopod_ros.driven``,
at their tick rate; ``--graph kinematics`` for the lighter one) driven by a constant arc command,
paced at ``--pace``, and prints the clock's last and largest lag beside the budget and the wall
time; before it, the same graph unpaced: its sim/wall speed and its CPU seconds per sim second in
steady state, ``(CPU(T) − CPU(1 s)) / (T − 1 s)`` of two unpaced runs (the start-up cancels; the
CPU of this process and of the node processes with ``--processes``), beside the goal ≤ 0.8 (pacing
keeps up only where the machine gives the graph that much CPU). Prints the load
(``os.getloadavg``): on a shared machine the figures are those of its load.

Usage: ``python bench/bench_live_pacing.py [--graph plant] [--duration 60] [--pace 1] [--rate HZ]
[--baseline 10] [--processes]``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from closed_chain_sim.runtime.runner import RunResult, run_spec
from octopod_ros.driven import DRIVEN
from octopod_ros.live_demo import write_script
from octopod_ros.runspec import OctopodRun

SCRIPT = [(0.0, 0.075, 0.0, 0.1)]
BUDGET = 0.01  # of the run's duration
CPU_GOAL = 0.8  # CPU seconds per sim second: real time with margin on 2 shared cores


def cpu_seconds() -> float:
    """CPU time of this process and its waited-for children [s]."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def timed(run: OctopodRun, overwrite: bool = False) -> tuple[RunResult, float]:
    """The run's result and the CPU seconds it took."""
    c0 = cpu_seconds()
    result = run_spec(run, overwrite=overwrite)
    return result, cpu_seconds() - c0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--graph', default='plant', choices=('kinematics', 'dynamics', 'plant'))
    parser.add_argument('--duration', type=float, default=60.0)
    parser.add_argument('--pace', type=float, default=1.0)
    parser.add_argument('--baseline', type=float, default=10.0, help='sim seconds of the unpaced run (0: none)')
    parser.add_argument('--rate', type=float, default=0.0, help='tick rate [Hz] (0: the graph\'s own: '
                        'the driven runs\' for the plant, else 100)')
    parser.add_argument('--processes', action='store_true', help='one process per robot node')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        script = write_script(Path(tmp) / 'arc.yaml', SCRIPT)
        run: dict[str, object] = {'graph': args.graph, 'drive': 'cmdvel', 'commands': str(script), 'output_dir': tmp,
                                  'processes': args.processes, 'timeout': 3600.0}  # a loaded machine is slow
        if args.graph == 'plant':
            run = {**DRIVEN, **run}  # the driven runs' controller, gait, feedforward, rate (octopod_ros.driven)
        if args.rate > 0:
            run['rate_hz'] = args.rate
        if args.baseline > 1:
            short, c_short = timed(OctopodRun.of(**run, duration=1.0))
            base, c_base = timed(OctopodRun.of(**run, duration=args.baseline), overwrite=True)
            speed = base.sim_duration / (base.wall_time - base.start_time)
            per_sim = (c_base - c_short) / (base.sim_duration - short.sim_duration)
            print(f'unpaced {args.graph} at {1e9 / base.period_ns:g} Hz: {base.sim_duration:g} s of sim in '
                  f'{base.wall_time - base.start_time:.1f} s of wall after start-up: {speed:.2f} sim s per wall s; '
                  f'{per_sim:.3f} CPU s per sim s in steady state (goal <= {CPU_GOAL:g}: '
                  f'{"met" if per_sim <= CPU_GOAL else "NOT met"}; {c_base:.1f} CPU s in all) '
                  f'(load {os.getloadavg()[0]:.2f})', flush=True)
        paced, c_paced = timed(OctopodRun.of(**run, duration=args.duration, pace=args.pace), overwrite=True)
    budget = BUDGET * args.duration
    verdict = 'met' if paced.lag <= budget else 'NOT met'
    print(f'paced {args.graph} at rate {args.pace:g} for {args.duration:g} s: last tick {paced.lag:.3f} s behind the '
          f'wall clock (max {paced.max_lag:.3f} s), budget {budget:.3f} s (1 %): {verdict}; '
          f'wall {paced.wall_time:.1f} s, {c_paced:.1f} CPU s (load {os.getloadavg()[0]:.2f})', flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

"""Does a run paced at real time keep up?  (docs/decisions/runtime-clock-pacing.md)

Goal: paced at rate 1.0, a 60 s cmdvel run with the plant lags the wall clock by ≤ 1 % (0.6 s)
at its end. Runs the graph (default the plant; ``--graph kinematics`` for the lighter one) driven
by the demo's arc script, paced at ``--pace``, and prints the clock's last and largest lag beside
the budget, the wall time, and the same graph's unpaced sim/wall speed (the baseline: pacing can
keep up only where that is ≥ the rate). Prints the load (``os.getloadavg``): on a shared machine
the figures are those of its load.

Usage: ``python bench/bench_live_pacing.py [--graph plant] [--duration 60] [--pace 1] [--rate 100]
[--processes]``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from closed_chain_sim.runtime.runner import run_spec
from octopod_ros.driven import DRIVEN
from octopod_ros.live_demo import write_script
from octopod_ros.runspec import OctopodRun

SCRIPT = [(0.0, 0.075, 0.0, 0.1)]
BUDGET = 0.01  # of the run's duration


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--graph', default='plant', choices=('kinematics', 'dynamics', 'plant'))
    parser.add_argument('--duration', type=float, default=60.0)
    parser.add_argument('--pace', type=float, default=1.0)
    parser.add_argument('--baseline', type=float, default=10.0, help='sim seconds of the unpaced run (0: none)')
    parser.add_argument('--rate', type=float, default=100.0, help='tick rate [Hz]')
    parser.add_argument('--processes', action='store_true', help='one process per robot node')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        script = write_script(Path(tmp) / 'arc.yaml', SCRIPT)
        run = {'graph': args.graph, 'drive': 'cmdvel', 'commands': str(script), 'output_dir': tmp,
               'rate_hz': args.rate, 'processes': args.processes, 'timeout': 3600.0}  # a loaded machine is slow
        if args.graph == 'plant':
            run = {**DRIVEN, **run}  # the driven runs' controller, gait and feedforward (octopod_ros.driven)
        if args.baseline > 0:
            base = run_spec(OctopodRun.of(**run, duration=args.baseline))
            speed = base.sim_duration / (base.wall_time - base.start_time)
            print(f'unpaced {args.graph}: {base.sim_duration:g} s of sim in {base.wall_time - base.start_time:.1f} s '
                  f'of wall after start-up: {speed:.2f} sim s per wall s (load {os.getloadavg()[0]:.2f})', flush=True)
        paced = run_spec(OctopodRun.of(**run, duration=args.duration, pace=args.pace), overwrite=True)
    budget = BUDGET * args.duration
    verdict = 'met' if paced.lag <= budget else 'NOT met'
    print(f'paced {args.graph} at rate {args.pace:g} for {args.duration:g} s: last tick {paced.lag:.3f} s behind the '
          f'wall clock (max {paced.max_lag:.3f} s), budget {budget:.3f} s (1 %): {verdict}; '
          f'wall {paced.wall_time:.1f} s (load {os.getloadavg()[0]:.2f})', flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

"""The demo's scripted-command run: the octopod driven by body-velocity commands through the plant
(the cmdvel drive replaying a command script, as ``python -m closed_chain_sim.live`` would take them
from a viewer; docs/live.md), with the goals measured on its bag (:mod:`octopod_ros.drive_goals`).

:data:`DEMO_SCRIPT` is short enough for the demo's budget (an arc, then a zero command); the goals
run of the tests (:data:`GOALS_SCRIPT`: 20 s of arc, a turn in place, a crab, each followed by a
zero command) is the same call with the other script, on the plane or on the sphere of radius 4 m
(:data:`SPHERE`)::

    python -m octopod_ros.live_demo [--goals] [--sphere] [--output-dir output/octopod]

Every driven run (these, the live command's) takes the settings of :mod:`octopod_ros.driven`.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from closed_chain_sim.runtime.runner import RunResult, run_spec

from .drive_goals import Segment, no_fall, segment_goals
from .driven import DRIVEN, SPHERE
from .nodes.cmdvel import write_script
from .runspec import OctopodRun
from .visuals.plant_figures import load_plant_run

__all__ = ['DEMO_SCRIPT', 'GOALS_SCRIPT', 'GOALS_TIMEOUT', 'format_segment', 'live_demo_job', 'live_demo_run',
           'report_live', 'run_live_demo', 'write_script']

#: (t [s], vx [m/s], vy [m/s], wz [rad/s]): an arc of radius 0.75 m for 3 s, then rest
DEMO_SCRIPT = [(0.0, 0.075, 0.0, 0.1), (3.0, 0.0, 0.0, 0.0)]
#: the goals: 20 s of arc, a turn in place, a crab, each followed by a zero command
GOALS_SCRIPT = [(0.0, 0.075, 0.0, 0.1), (20.0, 0.0, 0.0, 0.0), (24.0, 0.0, 0.0, 0.2), (29.0, 0.0, 0.0, 0.0),
                (32.0, 0.0, 0.05, 0.0), (37.0, 0.0, 0.0, 0.0)]
#: sim time after the last command: enough for a zero command to bring the body to rest (the
#: goals' runs take 1.0–1.8 s; the demo keeps within its wall-time share) [s]
SETTLE = {'goals': 3.0, 'demo': 2.5}
#: wall-time limit of the goals run [s]
GOALS_TIMEOUT = 1800.0


def live_demo_run(script_path: Path, script: list[tuple[float, float, float, float]],
                  output_dir: Path | str | None = None, settle: float = SETTLE['goals'],
                  sphere: bool = False) -> OctopodRun:
    """The plant on flat ground (``sphere``: on :data:`SPHERE`) driven by the command script at
    ``script_path``, ``settle`` seconds past its last command (:data:`DRIVEN`)."""
    ground = SPHERE if sphere else {}
    return OctopodRun.of(**{**DRIVEN, **ground}, duration=script[-1][0] + settle, commands=str(script_path),
                         output_dir=None if output_dir is None else str(output_dir))


def format_segment(s: Segment) -> str:
    """One line of a segment's measured numbers."""
    vx, vy, wz = s.command
    head = f'  t = {s.start:5.1f} s  (vx, vy, wz) = ({vx:g}, {vy:g}, {wz:g}): '
    if s.command == (0.0, 0.0, 0.0):
        rest = 'never at rest' if s.rest_phases < 0 else (f'at rest after {s.rest_after:.2f} s, {s.rest_phases} '
                                                          f'gait phases, >= {s.feet_down_at_rest} feet down')
        return head + f'{rest}; turned {s.turn:+.4f} rad more'
    radius = '' if math.isnan(s.radius) else f', radius {s.radius:.4f} m (turn radius {s.turn_radius:.4f} m)'
    return head + (f'turned {s.turn:+.4f} rad{radius}, moved {s.forward:+.4f} m forward, {s.lateral:+.4f} m left '
                   f'(drift {s.drift * 1e3:.1f} mm)')


def live_demo_job(output_dir: Path | str = 'output/octopod', goals: bool = False, sphere: bool = False
                  ) -> tuple[OctopodRun, list[tuple[float, float, float, float]], Path]:
    """The scripted-command run's spec (``sphere``: on :data:`~octopod_ros.driven.SPHERE`), its
    script and the script file (written now)."""
    script = GOALS_SCRIPT if goals else DEMO_SCRIPT
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = write_script(out / ('drive_goals_commands.yaml' if goals else 'drive_demo_commands.yaml'), script)
    spec = live_demo_run(path, script, output_dir, SETTLE['goals' if goals else 'demo'], sphere)
    if goals:  # 40 s of sim: up to 10 min of wall on a loaded 2-core machine (the runner's default)
        spec = spec.with_values(timeout=GOALS_TIMEOUT)
    return spec, script, path


def report_live(result: RunResult, script: list[tuple[float, float, float, float]], path: Path,
                spec: OctopodRun) -> None:
    """Print the run's summary and its measured goals (from its bag; the surface and body height
    of ``spec``)."""
    print(result.summary(), flush=True)
    run = load_plant_run(result.bag)
    print(f'{result.bag.name}: driven by {len(script)} commands ({path}); no fall: '
          f'{no_fall(run, spec.plan.surface)}', flush=True)
    for segment in segment_goals(run, script, spec.plan.body_height):
        print(format_segment(segment), flush=True)


def run_live_demo(output_dir: Path | str = 'output/octopod', goals: bool = False, sphere: bool = False) -> RunResult:
    """Run the scripted-command plant run, print its summary and its measured goals."""
    spec, script, path = live_demo_job(output_dir, goals, sphere)
    result = run_spec(spec, overwrite=True, progress=lambda line: print(line, flush=True))
    report_live(result, script, path, spec)
    return result


def main(argv: list[str] | None = None) -> int:
    """Command line (module docstring)."""
    parser = argparse.ArgumentParser(prog='python -m octopod_ros.live_demo', description=__doc__.split('\n\n')[0])
    parser.add_argument('--goals', action='store_true', help='the goals script (40 s of sim time) instead of the demo')
    parser.add_argument('--sphere', action='store_true', help='on the sphere of radius 4 m instead of the plane')
    parser.add_argument('--output-dir', default='output/octopod', help='bag directory (default: output/octopod)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    result = run_live_demo(args.output_dir, args.goals, args.sphere)
    return 0 if result.ok else 3


if __name__ == '__main__':
    raise SystemExit(main())

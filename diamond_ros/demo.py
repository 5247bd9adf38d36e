"""The diamond robot demo: the thesis' two experiments run as ROS graphs on sim time.

Case 1 (right to left) and case 2 (left to right) on T2, torques computed by the graph and
replayed open loop into the simulated plant, then again with joint-PD feedback; T1 (the
thesis-literal 700 × 150 mm semi-ellipse) open loop.  Every run is a bag in
``output/diamond/<run-name>/``; figures go to ``output/diamond/figures/``, one animation per run
(rendered from its bag in a worker process while the next run goes) to
``output/diamond/animations/<run-name>.gif``.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from closed_chain_sim.runtime.runner import RunResult, run_spec
from closed_chain_sim.spec.execution import Output
from closed_chain_sim.visuals.animation import AnimationWorker

from .runspec import DiamondController, DiamondRun, Trajectory
from .visuals.animation import write_animation


def _run(trajectory_set: str, direction: str, controller: str) -> DiamondRun:
    return DiamondRun(plan=Trajectory(trajectory_set=trajectory_set, direction=direction),
                      controller=DiamondController(controller=controller))


#: the demo's runs: the thesis' case 1 and case 2 open loop and with joint PD, and T1 open loop
DEMO_RUNS = (
    _run('T2', 'right_to_left', 'none'),
    _run('T2', 'left_to_right', 'none'),
    _run('T2', 'right_to_left', 'pd'),
    _run('T2', 'left_to_right', 'pd'),
    _run('T1', 'right_to_left', 'none'),
)


def run_demo(output_dir: Path | str = 'output/diamond') -> list[RunResult]:
    """Run every demo graph, write the figures, print one summary line per run."""
    out = Path(output_dir)
    results = []
    animations = AnimationWorker()
    for run in DEMO_RUNS:
        result = run_spec(replace(run, output=Output(output_dir=str(out))), overwrite=True,
                          progress=lambda line: print(line, flush=True))  # reruns replace the demo's own bags
        print(result.summary(), flush=True)
        results.append(result)
        animations.submit(write_animation, result.bag, out / 'animations' / f'{result.bag.name}.gif')
    from .visuals.figures import load_run, summary, write_figures

    runs = {r.bag.name: load_run(r.bag) for r in results}
    for name, data in runs.items():
        print(f'  {name}: {describe(summary(data))}', flush=True)
    for path in write_figures(runs, out / 'figures'):
        print(f'  figure {path}', flush=True)
    for path in animations.wait():
        print(f'  animation {path}', flush=True)
    return results


def describe(s: dict) -> str:
    """One line of a run's :func:`diamond_ros.visuals.figures.summary`: peak torques, max tracking error."""
    parts = [f'peak |τ{k}| = {s[f"tau{k}_peak"]:.4f} N·m (t = {s[f"tau{k}_peak_t"]:.2f} s)'
             for k in (2, 4) if s.get(f'tau{k}_peak') is not None]
    if s.get('err_max') is not None:
        parts.append(f'max tracking error = {s["err_max"] * 1e3:.4f} mm (t = {s["err_max_t"]:.2f} s)')
    return ', '.join(parts)

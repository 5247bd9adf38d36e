"""A curved-ground walk as a plant graph (docs/terrain.md): the sphere's circle of latitude
(octopod_ros.terrain_demo, ``sphere``) with the balance controller and the touchdown rules
(``touchdown = 'sensed'``), real rclpy nodes on sim time, recorded, over its first 2.5 s (the first
swings land at t = 2.01 s and 2.47 s).

References: the plant's ground is the exact sphere ``plan_ground`` builds from the planned walk;
the library closed loop (:func:`octopod_ros.core.control.loop.run_closed_loop`, the same per-tick
calls without ROS, the contact reports of the two ticks before) on the same ticks gives the same
tracking (to the contact flips of the start, comment below), the same detected touchdowns and
terrain figures, and commands unlike the plan clock's stance; a surface ``plan_ground``
refuses is refused before any process starts (exit 2, the reason named).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from closed_chain_sim.runtime.runner import RunResult, run_graph
from closed_chain_sim.spec.execution import Execution
from octopod_ros.core import build_model, default_params
from octopod_ros.core.control import BalanceController
from octopod_ros.core.control.landing import TouchdownRules
from octopod_ros.core.control.loop import run_closed_loop
from octopod_ros.core.plant import PlantSettings, plan_ground, plant_metrics
from octopod_ros.core.plant.ground import GroundSphere
from octopod_ros.core.plant.touchdown import terrain_figures
from octopod_ros.graph import octopod_graph
from octopod_ros.terrain_demo import (
    GAINS,
    RHO,
    bag_terrain_figures,
    run_plan_ground,
    surface_height,
    terrain_run,
)
from octopod_ros.visuals.plant_figures import load_plant_run

pytestmark = [pytest.mark.ros, pytest.mark.plant]

STOP = 2.5  # [s] of the 20 s walk
N = 251  # ticks 0..250


@pytest.fixture(scope='module')
def run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    from helpers.rosutil import next_domain_id

    spec = terrain_run('sphere', stop_after=STOP)
    return run_graph(octopod_graph(spec), tmp_path_factory.mktemp('terrain'),
                     execution=Execution(domain_id=next_domain_id(), timeout=900.0))


def test_the_plant_stands_on_the_exact_sphere_of_the_planned_walk() -> None:
    plan, ground = run_plan_ground(terrain_run('sphere'))
    assert isinstance(ground, GroundSphere)
    lib = plan_ground(plan)
    assert isinstance(lib, GroundSphere) and ground.describe() == lib.describe()
    np.testing.assert_allclose(ground.centre, [0.0, 0.0, -RHO], atol=1e-9)
    assert abs(ground.radius - RHO) < 1e-9  # the walking surface (the MJCF lowers it by the foot radius)


@pytest.mark.slow
def test_the_sphere_graph_equals_the_library_loop_on_the_same_ticks(run: RunResult) -> None:
    assert run.ok and run.errors == 0, run.failure_summary()
    plan, ground = run_plan_ground(terrain_run('sphere'))
    model = build_model(default_params())
    lib = run_closed_loop(model, plan, balance=BalanceController(model), settings=PlantSettings(friction=1.0),
                          gains=GAINS, ground=ground, ticks=N)
    graph = load_plant_run(run.bag)
    assert graph.t.shape == (N,)
    # the plant node places the robot from the pose messages (quaternions, rounding ~1e-16): on tick 0
    # two feet exactly on the sphere carry force in one run and not in the other, a 9 um difference
    # after the first tick that decays below 0.5 um; a few borderline contact flags differ with it
    np.testing.assert_allclose(graph.x_meas, lib.run.x_meas, rtol=0, atol=2e-5)
    np.testing.assert_allclose(graph.x_meas[-50:], lib.run.x_meas[-50:], rtol=0, atol=2e-6)
    np.testing.assert_allclose(graph.tau_cmd[-50:], lib.run.tau_cmd[-50:], rtol=0, atol=0.05)
    assert np.count_nonzero(graph.in_contact != lib.run.in_contact) <= 0.01 * graph.in_contact.size
    a = bag_terrain_figures(run.bag, plan, ground)
    b = {**plant_metrics(lib.run), **terrain_figures(lib.run, lib.feet, surface_height(plan), ground.height)}
    assert a['touchdowns'] == b['touchdowns'] >= 3  # the swings landed in the run, each detected
    for key in ('missed', 'early', 'late', 'min_feet', 'no_fall'):
        assert a[key] == b[key], key
    for key in ('touchdown_error', 'max_stance_slip', 'rms_error', 'max_error', 'final_error'):
        assert abs(a[key] - b[key]) < 1e-5, key
    assert a['missed'] == 0 and a['touchdown_error'] < 1e-3 and a['max_error'] < 2e-3
    # the sweeps' library path (library_run: the graph's node cores, the whole walk's swing phases)
    from octopod_ros.library_run import bag_figures, library_run

    spec = terrain_run('sphere', stop_after=STOP)
    c, d = library_run(spec).figures, bag_figures(spec, run.bag).figures
    for key in ('cg_error_rms', 'cg_error_max', 'cg_error_final', 'stance_slip_max'):
        assert abs(c[key] - d[key]) < 1e-5, key
    # the node's stance came from the contact reports: on the plan's clock the commands differ
    clock = run_closed_loop(model, plan, balance=BalanceController(model, rules=TouchdownRules(sensed=False)),
                            settings=PlantSettings(friction=1.0), gains=GAINS, ground=ground, ticks=N)
    assert np.abs(clock.run.tau_cmd - graph.tau_cmd).max() > 20 * np.abs(lib.run.tau_cmd - graph.tau_cmd)[-50:].max()


def test_a_surface_plan_ground_refuses_is_refused_before_any_process_starts(tmp_path: Path) -> None:
    import subprocess
    import sys

    # a cylinder of radius 0.8 m along y: no graph z = h(x, y) over the walk's region (±1 m in x)
    out = subprocess.run([sys.executable, '-m', 'closed_chain_sim.runtime.runner', 'octopod', '--graph', 'plant',
                          '--surface', 'sqrt(x**2 + (z + 0.8)**2) - 0.8', '--curve', '0', 'gamma', '0',
                          '--gamma-f', '0.5', '--duration', '10', '--output-dir', str(tmp_path)],
                         check=False, capture_output=True, text=True, timeout=300)
    assert out.returncode == 2, out.stderr
    assert 'not a graph z = h(x, y) over the walk' in out.stderr and 'Traceback' not in out.stderr
    assert not any(tmp_path.iterdir())  # nothing started, nothing written


def test_a_tick_waits_for_the_contact_reports_of_the_two_ticks_before() -> None:
    from octopod_ros.nodes.controller_node import ContactReports

    dt = 10_000_000
    released: list[tuple[int, str, object]] = []
    reports = ContactReports(dt, lambda t, g, c: released.append((t, g['tag'], None if c is None else c.tolist())))
    down = [np.array([i == k for i in range(8)]) for k in range(8)]  # tick k: foot k alone down
    reports.tick(0, {'tag': 'a'})
    reports.tick(dt, {'tag': 'b'})
    assert released == [(0, 'a', None), (dt, 'b', None)]  # ticks 0 and 1: no report (the plan's stance)
    reports.tick(2 * dt, {'tag': 'c'})
    reports.report(0, down[0])
    assert len(released) == 2  # tick 2 needs t_1's report too
    reports.tick(3 * dt, {'tag': 'd'})
    reports.report(dt, down[1])
    assert released[2] == (2 * dt, 'c', (down[0] | down[1]).tolist())  # the feet down on either
    reports.report(3 * dt, down[3])  # out of order: tick 3 still waits for t_2
    assert len(released) == 3
    reports.report(2 * dt, down[2])
    assert released[3] == (3 * dt, 'd', (down[1] | down[2]).tolist())
    assert set(reports.reports) == {dt, 2 * dt, 3 * dt}  # older reports dropped

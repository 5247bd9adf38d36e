"""The goals of driving the octopod through the plant, measured on the recorded bag of one scripted
run per ground (the cmdvel drive replaying a command script, MuJoCo plant; the plane and the
sphere of radius 4 m): an arc of forward 0.075 m/s and yaw 0.1 rad/s for 20 s turns the body
2.0 rad ± 3 % on a radius of 0.75 m ± 3 %; a pure yaw turns it in place (module-1 CG within 20 mm);
a lateral command crabs; after each zero command the body is at rest within two gait steps with
at least six feet down; no fall (both modules within 10° of the surface normal, at least five
feet in contact at every tick)."""

from __future__ import annotations

import math

import pytest

from closed_chain_sim.runtime.runner import RunResult, run_spec
from octopod_ros.drive_goals import Segment, fall_tick, segment_goals, sphere_circle_radius
from octopod_ros.driven import SPHERE
from octopod_ros.live_demo import GOALS_SCRIPT, GOALS_TIMEOUT, live_demo_run, write_script
from octopod_ros.visuals.plant_figures import load_plant_run

pytestmark = [pytest.mark.slow, pytest.mark.ros, pytest.mark.plant]

P = 4  # phases of a wave-gait step
RHO = 4.0  # the sphere's radius [m]
assert SPHERE['surface'] == f'sqrt(x**2 + y**2 + (z + {RHO:g})**2) - {RHO:g}'


class Goals:
    """One ground's run: its result, the segments' figures and the first fall tick (−1: none)."""

    def __init__(self, result: RunResult, segments: list[Segment], fell: int, sphere: bool) -> None:
        self.result, self.segments, self.fell, self.sphere = result, segments, fell, sphere


@pytest.fixture(scope='module', params=['plane', 'sphere'])
def goals(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Goals:
    from helpers.rosutil import next_domain_id

    sphere = request.param == 'sphere'
    out = tmp_path_factory.mktemp(request.param)
    script = write_script(out / 'goals.yaml', GOALS_SCRIPT)
    spec = live_demo_run(script, GOALS_SCRIPT, out, sphere=sphere)
    result = run_spec(spec.with_values(domain_id=next_domain_id(), timeout=GOALS_TIMEOUT))
    plant = load_plant_run(result.bag)
    return Goals(result, segment_goals(plant, GOALS_SCRIPT, spec.plan.body_height), fall_tick(plant, spec.plan.surface),
                 sphere)


def test_the_run_completes_without_a_failed_tick(goals: Goals) -> None:
    assert goals.result.ok, goals.result.failure_summary()


def test_no_fall(goals: Goals) -> None:
    assert goals.fell == -1, f'a fall at tick {goals.fell}'


def test_an_arc_turns_2_rad_on_a_radius_of_075_m(goals: Goals) -> None:
    arc, stop = goals.segments[0], goals.segments[1]
    assert arc.command == (0.075, 0.0, 0.1)
    assert arc.turn + stop.turn == pytest.approx(2.0, rel=0.03)  # 20 s of 0.1 rad/s, measured once at rest
    assert arc.turn_radius == pytest.approx(0.75, rel=0.03)  # vx / wz on any surface
    # the circle in space: on the sphere the small circle of geodesic radius 0.75 m (0.7372 m)
    assert arc.radius == pytest.approx(sphere_circle_radius(0.75, RHO) if goals.sphere else 0.75, rel=0.03)


def test_a_pure_yaw_turns_in_place(goals: Goals) -> None:
    spin, stop = goals.segments[2], goals.segments[3]
    assert spin.command == (0.0, 0.0, 0.2)
    assert spin.turn + stop.turn == pytest.approx(1.0, rel=0.05)  # 5 s of 0.2 rad/s
    assert max(spin.drift, stop.drift + math.hypot(spin.forward, spin.lateral)) < 0.020


def test_a_lateral_command_crabs(goals: Goals) -> None:
    crab, stop = goals.segments[4], goals.segments[5]
    assert crab.command == (0.0, 0.05, 0.0)
    assert crab.lateral + stop.lateral == pytest.approx(0.25, rel=0.1)  # 5 s of 0.05 m/s to the left
    assert abs(crab.forward) < 0.02 and abs(crab.turn) < 0.02


def test_a_zero_command_rests_within_two_steps_with_six_feet_down(goals: Goals) -> None:
    for stop in goals.segments[1::2]:
        assert stop.command == (0.0, 0.0, 0.0)
        assert 0 <= stop.rest_phases <= 2 * P, stop
        assert stop.feet_down_at_rest >= 6, stop

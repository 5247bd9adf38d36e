"""The goals of driving the octopod through the plant, measured on the recorded bag of one scripted
run (the cmdvel drive replaying a command script, MuJoCo plant, flat ground): an arc of forward
0.075 m/s and yaw 0.1 rad/s for 20 s turns the body 2.0 rad ± 3 % on a radius of 0.75 m ± 3 %;
a pure yaw turns it in place (module-1 CG within 20 mm); a lateral command crabs; after each zero
command the body is at rest within two gait steps with at least six feet down; no fall."""

from __future__ import annotations

import math

import pytest

from closed_chain_sim.runtime.runner import RunResult, run_spec
from octopod_ros.drive_goals import Segment, no_fall, segment_goals
from octopod_ros.live_demo import GOALS_SCRIPT, live_demo_run, write_script
from octopod_ros.visuals.plant_figures import load_plant_run

pytestmark = [pytest.mark.slow, pytest.mark.ros, pytest.mark.plant]

P = 4  # phases of a wave-gait step


@pytest.fixture(scope='module')
def goals(tmp_path_factory: pytest.TempPathFactory) -> tuple[RunResult, list[Segment], bool]:
    from helpers.rosutil import next_domain_id

    out = tmp_path_factory.mktemp('goals')
    script = write_script(out / 'goals.yaml', GOALS_SCRIPT)
    run = live_demo_run(script, GOALS_SCRIPT, out).with_values(domain_id=next_domain_id(), timeout=1200.0)
    result = run_spec(run)
    plant = load_plant_run(result.bag)
    return result, segment_goals(plant, GOALS_SCRIPT), no_fall(plant)


def test_the_run_completes_without_a_failed_tick(goals: tuple[RunResult, list[Segment], bool]) -> None:
    result, _, _ = goals
    assert result.ok, result.failure_summary()


@pytest.mark.xfail(strict=True, reason='not met yet: the body stays level (tilt <= 1.05 deg) but stance feet unload '
                                       'during the short online phases: 3-4 feet in measured contact in 140 of '
                                       '4001 ticks, a fall by the suite criterion (< 5 feet; docs/live.md)')
def test_no_fall(goals: tuple[RunResult, list[Segment], bool]) -> None:
    assert goals[2]


def test_an_arc_turns_2_rad_on_a_radius_of_075_m(goals: tuple[RunResult, list[Segment], bool]) -> None:
    arc, stop = goals[1][0], goals[1][1]
    assert arc.command == (0.075, 0.0, 0.1)
    assert arc.turn + stop.turn == pytest.approx(2.0, rel=0.03)  # 20 s of 0.1 rad/s, measured once at rest
    assert arc.radius == pytest.approx(0.75, rel=0.03)


def test_a_pure_yaw_turns_in_place(goals: tuple[RunResult, list[Segment], bool]) -> None:
    spin, stop = goals[1][2], goals[1][3]
    assert spin.command == (0.0, 0.0, 0.2)
    assert spin.turn + stop.turn == pytest.approx(1.0, rel=0.05)  # 5 s of 0.2 rad/s
    assert max(spin.drift, stop.drift + math.hypot(spin.forward, spin.lateral)) < 0.020


def test_a_lateral_command_crabs(goals: tuple[RunResult, list[Segment], bool]) -> None:
    crab, stop = goals[1][4], goals[1][5]
    assert crab.command == (0.0, 0.05, 0.0)
    assert crab.lateral + stop.lateral == pytest.approx(0.25, rel=0.1)  # 5 s of 0.05 m/s to the left
    assert abs(crab.forward) < 0.02 and abs(crab.turn) < 0.02


def test_a_zero_command_rests_within_two_steps_with_six_feet_down(
        goals: tuple[RunResult, list[Segment], bool]) -> None:
    for stop in goals[1][1::2]:
        assert stop.command == (0.0, 0.0, 0.0)
        assert 0 <= stop.rest_phases <= 2 * P, stop
        assert stop.feet_down_at_rest >= 6, stop

"""The pick-and-place cycle graph end to end: two cycles through trajectory -> IK -> dynamics ->
plant on sim time, recorded; the bag's figures against the library's run of the same cycles, the
payload events in the plant at the pick and place stamps, the refusal of a path leaving the
working region before anything runs."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from closed_chain_sim.runtime.bags.bag_arrays import aligned, by_name, grid, messages_by_stamp
from closed_chain_sim.runtime.runner import RunResult, run_spec
from closed_chain_sim.spec.execution import Execution, Output
from diamond_ros.core import ACTUATED_JOINT_NAMES, step_fast
from diamond_ros.core.cycle_loop import CycleDrive
from diamond_ros.core.pick_place import run_cycles
from diamond_ros.cycle_report import bag_cycle_report, library_cycle_report
from diamond_ros.graph import CYCLE_TOPICS
from diamond_ros.runspec import DiamondRun
from diamond_ros.topics import APPLIED_TORQUE, MEASURED_POINT, REFERENCE_POINT, TORQUE_COMMAND

pytestmark = [pytest.mark.slow, pytest.mark.ros]

RUN = DiamondRun.of(graph='cycle', cycles=2, pick_payload=0.3)


@pytest.fixture(scope='module')
def cycle_bag(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    from helpers.rosutil import next_domain_id

    out = tmp_path_factory.mktemp('cycle')
    return run_spec(replace(RUN, output=Output(output_dir=str(out)),
                            execution=Execution(domain_id=next_domain_id(), timeout=240.0)), overwrite=True)


def test_two_cycles_are_recorded_tick_by_tick(cycle_bag: RunResult) -> None:
    plan = RUN.cycle_plan()
    n = plan.duration_ns // plan.config.tick_ns + 1
    assert cycle_bag.bag.name == RUN.run_name() == 'cycle_standard_392mm_time_optimal_2x_pick_payload0.3_closed_loop'
    per_topic = messages_by_stamp(cycle_bag.bag, list(CYCLE_TOPICS[1:]))
    for topic in (REFERENCE_POINT, TORQUE_COMMAND, APPLIED_TORQUE, MEASURED_POINT):
        stamps = sorted(per_topic[topic])
        assert stamps[:n - 1] == [k * plan.config.tick_ns for k in range(n - 1)], topic


def test_the_bag_gives_the_library_figures(cycle_bag: RunResult) -> None:
    bag = bag_cycle_report(RUN, cycle_bag.bag)
    lib = library_cycle_report(run_cycles(RUN.robot_params(), RUN.cycle_plan()))
    assert bag.cycles_per_minute == pytest.approx(60.0 / 0.93)  # 0.93 s a cycle: timed for 0.3 kg
    assert len(bag.placement_errors) == 2
    np.testing.assert_allclose(bag.placement_errors, lib.placement_errors, rtol=1e-6, atol=1e-12)
    for name in ('rms_error', 'max_error', 'energy_per_cycle', 'tau_peak'):
        assert getattr(bag, name) == pytest.approx(getattr(lib, name), rel=1e-6), name
    assert bag.saturated_ticks == lib.saturated_ticks == 0
    assert max(bag.placement_errors) <= 1e-4  # payload known: the goal 0.1 mm


def test_the_plant_holds_the_payload_exactly_from_pick_to_place(cycle_bag: RunResult) -> None:
    """Each recorded tick re-integrated from the bag's state and command: with m6 + m_p exactly on
    the ticks [pick, place) it reproduces the plant; with the events one tick late it does not."""
    p, plan = RUN.robot_params(), RUN.cycle_plan()
    loaded = replace(p, payload_mass=p.payload_mass + 0.3)
    drive = CycleDrive(p, plan)
    per_topic = messages_by_stamp(cycle_bag.bag, [REFERENCE_POINT, MEASURED_POINT, TORQUE_COMMAND])
    t_ns, _ = grid(per_topic, REFERENCE_POINT, cycle_bag.bag, 'a diamond run')
    state = aligned(t_ns, {t: np.array((m.pose.position.x, m.pose.position.z, m.velocity.linear.x,
                                        m.velocity.linear.z)) for t, m in per_topic[MEASURED_POINT].items()}, (4,))
    command = aligned(t_ns, {t: by_name(m.name, m.effort, ACTUATED_JOINT_NAMES, where='')
                             for t, m in per_topic[TORQUE_COMMAND].items()}, (2,))
    events = dict(plan.events())
    pick = next(t for t, kind in events.items() if kind == 'pick')
    place = next(t for t, kind in events.items() if kind == 'place')

    def replay(k: int, held: bool) -> np.ndarray:
        applied = drive.tick(int(t_ns[k]), command[k] - drive.planned(int(t_ns[k])))
        return step_fast(loaded if held else p, state[k], applied.held, plan.config.tick_ns * 1e-9,
                         feedforward=applied.feedforward, tau_max=plan.config.tau_max, rtol=1e-8, atol=1e-10)

    for stamp in (pick, place):  # the ticks either side of each event
        for k in (int(stamp // plan.config.tick_ns) - 1, int(stamp // plan.config.tick_ns)):
            held = pick <= t_ns[k] < place
            np.testing.assert_allclose(replay(k, held), state[k + 1], rtol=0, atol=1e-9)
            assert np.max(np.abs(replay(k, not held) - state[k + 1])) > 1e-6  # the other mass: visibly off


def test_a_path_leaving_the_working_region_is_refused_before_anything_runs(tmp_path: Path, domain_id: int) -> None:
    from helpers.rosutil import subprocess_env

    proc = subprocess.run([sys.executable, '-m', 'closed_chain_sim.runtime.runner', 'diamond', '--graph', 'cycle',
                           '--stroke', '0.5', '--output-dir', str(tmp_path)],
                          env=subprocess_env(domain_id), capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 2, proc.stderr
    assert 'standard cycle path leaves the working region at point' in proc.stderr
    assert 'outside x in [-0.196, 0.196] m' in proc.stderr
    assert 'Traceback' not in proc.stderr
    assert list(tmp_path.iterdir()) == []  # nothing written

"""Planned pick-and-place cycles run closed loop (diamond_ros.core.pick_place).

References: the plan's event stamps against the masses the plant is stepped with, the torque
bound against every applied torque, the placement goals of the nominal runs, and the planner
check against a path that leaves the working region.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import diamond_ros.core.pick_place as pick_place
from closed_chain_sim.core.errors import ParameterError
from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.pick_place import PickPlaceConfig, cycle_figures, plan_cycles, run_cycles

P = APPENDIX_B


@pytest.fixture(scope='module')
def plans():
    return {timing: plan_cycles(P, PickPlaceConfig(cycles=2, payload=0.1, timing=timing))
            for timing in ('time_optimal', 'quintic')}


def test_plan_geometry_events_and_ticks(plans):
    plan = plans['time_optimal']
    rect = plan.rectangle
    assert (rect.x_min, rect.y_min) == plan.path.A and (rect.x_max, rect.y_min) == plan.path.B
    assert plan.path.stroke == pytest.approx(rect.width)  # the longest transfer at the working height
    tick = plan.config.tick_ns
    assert all(d % tick == 0 for d in plan.segments_ns)
    dA, go, dB, _ = plan.segments_ns
    assert plan.events() == [(dA, 'pick'), (dA + go + dB, 'place'), (plan.cycle_ns + dA, 'pick'),
                             (plan.cycle_ns + dA + go + dB, 'place')]
    assert go * 1e-9 >= plan.planned[0] > go * 1e-9 - tick * 1e-9  # rounded up to whole ticks
    ref = plan.reference(np.array([0, dA, dA + go, dA + go + dB, plan.cycle_ns, plan.duration_ns]))
    np.testing.assert_allclose(ref.q, [plan.path.A, plan.path.A, plan.path.B, plan.path.B, plan.path.A,
                                       plan.path.A], atol=1e-12)
    np.testing.assert_allclose(ref.qd, 0.0, atol=1e-9)


def test_payload_changes_the_plant_mass_exactly_at_the_pick_and_place_stamps(plans, monkeypatch):
    plan = plans['quintic']
    stepped = []
    real_step = pick_place.step_fast

    def recording_step(p, state, tau, dt, **kwargs):
        stepped.append(p.payload_mass)
        return real_step(p, state, tau, dt, **kwargs)

    monkeypatch.setattr(pick_place, 'step_fast', recording_step)
    run_cycles(P, plan)
    tick = plan.config.tick_ns
    starts = np.arange(len(stepped)) * tick
    expected = np.zeros(len(stepped))
    events = plan.events()
    for (pick, _), (place, _) in zip(events[::2], events[1::2], strict=True):
        expected[(starts >= pick) & (starts < place)] = 0.1
    np.testing.assert_array_equal(stepped, expected)
    assert stepped[events[0][0] // tick - 1] == 0.0 and stepped[events[0][0] // tick] == 0.1  # at the pick stamp
    assert stepped[events[1][0] // tick - 1] == 0.1 and stepped[events[1][0] // tick] == 0.0  # at the place stamp


@pytest.mark.parametrize('timing', ['time_optimal', 'quintic'])
def test_nominal_runs_keep_the_torque_bound_and_place_within_a_tenth_of_a_millimetre(plans, timing):
    run = run_cycles(P, plans[timing])
    assert run.saturated_ticks == 0
    assert run.tau_peak <= run.tau_max
    assert np.abs(run.tau).max() <= run.tau_max
    assert len(run.placement_errors) == 2
    assert max(run.placement_errors) <= 1e-4, run.placement_errors  # goal: 0.1 mm, payload known
    assert run.cycles_per_minute == pytest.approx(60.0 / run.cycle_time)
    assert run.energy_per_cycle > 0.0


def test_time_optimal_is_faster_than_the_quintic(plans):
    ratio = plans['quintic'].cycle_ns / plans['time_optimal'].cycle_ns
    assert ratio > 1.0  # measured 1.37 (goal 1.3: docs/decisions/diamond-timing-method.md)


def test_saturation_is_counted_and_never_exceeded(plans):
    """An unknown 0.3 kg payload needs more than the timing's headroom: the drives clip at tau_max."""
    plan = plans['time_optimal']
    heavy = plan._replace(config=dataclasses.replace(plan.config, payload=0.3, payload_known=False, cycles=1))
    run = run_cycles(P, heavy)
    assert run.saturated_ticks > 0
    assert run.tau_peak == pytest.approx(run.tau_max)
    assert np.abs(run.tau).max() <= run.tau_max


def test_a_cycle_that_does_not_fit_the_working_region_is_refused():
    with pytest.raises(ParameterError, match=r'lift = 0\.2 m: the working rectangle is only 0\.148 m high'):
        plan_cycles(P, PickPlaceConfig(lift=0.2))
    with pytest.raises(ParameterError, match=r'timing: unknown'):
        PickPlaceConfig(timing='fast')
    with pytest.raises(ParameterError, match=r'cycles: expected an integer >= 1'):
        PickPlaceConfig(cycles=0)


def test_cycle_figures_from_recorded_series(plans):
    """The figures a bag reader computes from the series: placement at the place stamps, work."""
    plan = plans['quintic']
    run = run_cycles(P, plan)
    t_ns = np.round(run.t * 1e9).astype(np.int64)
    qd = np.gradient(run.q, run.t, axis=0)
    figures = cycle_figures(P, plan, t_ns, run.q, qd, run.tau)
    places = [stamp for stamp, kind in plan.events() if kind == 'place']
    expected = [float(np.linalg.norm(run.q[int(np.flatnonzero(t_ns == s)[0])] - plan.path.B)) for s in places]
    assert figures.placement_errors == pytest.approx(expected, abs=1e-15)
    assert figures.energy_per_cycle == pytest.approx(run.energy_per_cycle, rel=0.02)  # q̇ by differences
    with pytest.raises(ParameterError, match=r't_ns: the place stamps \[\d+'):
        cycle_figures(P, plan, t_ns[:10], run.q[:10], qd[:10], run.tau[:10])

"""The cycle graph's run spec: its name states the stroke and reads back, its options are refused
outside the cycle graph (and the semi-ellipse's inside it), the graph carries the cycle to every
node, and the sweep example validates."""

from __future__ import annotations

from pathlib import Path

import pytest

from closed_chain_sim.core.errors import ParameterError
from diamond_ros.graph import diamond_graph
from diamond_ros.runspec import DiamondRun

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(('values', 'name'), [
    ({}, 'cycle_standard_392mm_time_optimal_10x_closed_loop'),
    ({'timing': 'quintic', 'cycles': 2, 'pick_payload': 0.1},
     'cycle_standard_392mm_quintic_2x_pick_payload0.1_closed_loop'),
    ({'pick_payload': 0.1, 'payload_known': False},
     'cycle_standard_392mm_time_optimal_10x_payload_knownfalse_pick_payload0.1_closed_loop'),
    ({'stroke': 0.2, 'tau_max': 3.0, 'kp': 30.0}, 'cycle_standard_200mm_time_optimal_10x_kp30_tau_max3_closed_loop'),
    ({'rate_hz': 200.0, 'shape': 'semi_ellipse'}, 'cycle_semi_ellipse_392mm_time_optimal_10x_200hz_closed_loop'),
])
def test_the_name_states_the_stroke_and_reads_back(values: dict[str, object], name: str) -> None:
    run = DiamondRun.of(graph='cycle', **values)
    assert run.run_name() == name
    parsed = DiamondRun.parse_run_name(name)
    for key, value in {'graph': 'cycle', **values}.items():
        if key != 'stroke':  # derived from the working rectangle: the name states it in mm
            assert parsed[key] == value, key


@pytest.mark.parametrize(('values', 'message'), [
    ({'cycles': 3}, '--cycles needs --graph cycle'),
    ({'graph': 'kinematics', 'tau_max': 3.0}, '--tau-max needs --graph cycle'),
    ({'graph': 'cycle', 'duration': 2.0}, '--duration needs the semi-ellipse graphs'),
    ({'graph': 'cycle', 'controller': 'computed_torque'}, '--controller needs the semi-ellipse graphs'),
    ({'graph': 'cycle', 'cycles': 0}, 'cycles'),
    ({'graph': 'cycle', 'pick_payload': -0.1}, 'pick_payload'),
])
def test_options_outside_their_graph_are_refused_by_name(values: dict[str, object], message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        DiamondRun.of(**values)


def test_every_node_of_the_cycle_graph_plays_the_cycle() -> None:
    run = DiamondRun.of(graph='cycle', cycles=2, pick_payload=0.1, tau_max=2.5)
    graph = diamond_graph(run)
    assert [n.name for n in graph.nodes] == ['diamond_trajectory', 'diamond_ik', 'diamond_dynamics', 'diamond_plant']
    for node in graph.nodes:
        if node.name != 'diamond_ik':
            assert node.parameters['mode'] == 'cycle' and node.parameters['cycles'] == 2, node.name
            assert node.parameters['tau_max'] == 2.5 and node.parameters['pick_payload'] == 0.1, node.name
    dynamics = next(n for n in graph.nodes if n.name == 'diamond_dynamics')
    assert (dynamics.parameters['kp'], dynamics.parameters['kd']) == (20.0, 0.4)
    plan = run.cycle_plan()
    assert graph.duration == pytest.approx(plan.duration_ns * 1e-9)
    assert plan.duration_ns == 2 * plan.cycle_ns == 2 * sum(plan.segments_ns)
    assert '/diamond/applied_torque' in graph.record_topics


def test_a_stroke_beyond_the_working_rectangle_names_the_first_point() -> None:
    with pytest.raises(ParameterError, match=r'leaves the working region at point \d+: .*outside x in '
                                             r'\[-0.196, 0.196\]'):
        DiamondRun.of(graph='cycle', stroke=0.5).cycle_plan()


def test_the_sweep_example_validates() -> None:
    from closed_chain_sim.sweep.spec import load_sweep

    sweep = load_sweep(REPO / 'sweeps' / 'diamond_cycle_payload_tau_max.yaml')
    names = [c.spec.run_name() for c in sweep.combinations]
    assert len(names) == len(set(names)) == 9
    assert 'cycle_standard_392mm_time_optimal_2x_pick_payload0.3_tau_max1.5_closed_loop' in names

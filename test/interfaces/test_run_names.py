"""Run names encode what was asked: the default runs keep their names, any other choice gives
another bag directory, free-text expressions appear as a stable short hash."""

from __future__ import annotations

import hashlib
import json

import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.runtime.registry import robot
from closed_chain_sim.runtime.robot_graph import name_token, run_name
from diamond_ros.graph import diamond_graph
from octopod_ros.graph import octopod_graph


def _sha8(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def test_default_runs_keep_their_names() -> None:
    assert diamond_graph().run_name == 'T2_right_to_left_open_loop'
    assert diamond_graph('T1', 'left_to_right', controller='pd').run_name == 'T1_left_to_right_closed_loop'
    assert diamond_graph(graph='kinematics').run_name == 'T2_right_to_left'
    assert octopod_graph().run_name == 'line_plane_40s_dynamic'
    assert octopod_graph(duration=10, mode='static').run_name == 'line_plane_10s_static'
    assert octopod_graph(graph='kinematics').run_name == 'line_plane_40s_kinematics'


def test_octopod_expressions_are_named_by_their_hash() -> None:
    surface = 'z - 0.05*sin(2*x)'
    curve = ['gamma', '0.2*sin(gamma)', '0']
    g = octopod_graph(duration=10, surface=surface, curve=curve)
    assert g.run_name == f'curve-{_sha8(json.dumps(curve))}_surface-{_sha8(surface)}_10s_dynamic'
    assert octopod_graph(duration=10, curve='circle', gamma_f=3.14).run_name == 'circle_plane_10s_gamma_f3.14_dynamic'


def test_every_octopod_choice_gives_another_name() -> None:
    base = {'duration': 10.0}
    variants = [{}, {'surface': 'z - 0.1*x'}, {'surface': 'z - 0.2*x'}, {'curve': ['gamma', '0', '0']},
                {'curve': ['gamma', '0.1*gamma', '0']}, {'duration': 20.0}, {'mode': 'static'},
                {'gamma_f': 0.75}, {'body_height': 0.18}, {'stride': 0.08}, {'h_sw': 0.03}, {'beta': 0.1},
                {'L_s': 0.23}, {'rate_hz': 200.0}, {'robot_description': 'config/octopod.yaml'},
                {'graph': 'kinematics'}]
    names = [octopod_graph(**{**base, **v}).run_name for v in variants]
    assert len(set(names)) == len(names), names


def test_every_diamond_choice_gives_another_name() -> None:
    variants = [{}, {'trajectory_set': 'T1'}, {'direction': 'left_to_right'}, {'duration': 5.0},
                {'rate_hz': 200.0}, {'controller': 'pd'}, {'controller': 'pd', 'gains': (10.0, 0.2)},
                {'controller': 'computed_torque'}, {'robot': {'payload_mass': 0.1}},
                {'plant': {'initial_offset': [0.001, 0.0]}}, {'graph': 'kinematics'}]
    names = [diamond_graph(**v).run_name for v in variants]
    assert len(set(names)) == len(names), names
    assert diamond_graph(duration=5.0, controller='pd', gains=(10.0, 0.2)).run_name == (
        'T2_right_to_left_5s_kp10_closed_loop')


def test_custom_octopod_runs_get_distinct_names() -> None:
    """Custom curves and surfaces are named by a hash, not all `curve_surface_10s_dynamic`."""
    octopod = robot('octopod')
    first = octopod.graph(['--duration', '10', '--surface', 'z - 0.05*sin(2*x)', '--curve', 'gamma', '0', '0'])
    second = octopod.graph(['--duration', '10', '--surface', 'z - 0.02*sin(3*y)', '--curve', 'gamma', '0', '0'])
    assert first.run_name != second.run_name
    assert robot('octopod').graph(['--duration', '40']).run_name == 'line_plane_40s_dynamic'


def test_name_tokens() -> None:
    assert [name_token(v) for v in (0.75, 10, 1e-10, True, 'pd', 'a b')] == [
        '0.75', '10', '1e-10', 'true', 'pd', _sha8('a b')]
    assert run_name('a', 'b', extras={'x': 1.0, 'y': 2.0}, defaults={'x': 1.0}, last='z') == 'a_b_y2_z'


def test_a_value_no_node_declares_is_refused() -> None:
    with pytest.raises(ParameterError, match=r"no node of this graph has parameter\(s\) \['initial_offset'\]"):
        diamond_graph(graph='kinematics', robot={'initial_offset': [0.0, 0.0]})
    with pytest.raises(ParameterError, match=r"plant parameters \['rtol'\] need the dynamics graph"):
        diamond_graph(graph='kinematics', plant={'rtol': 1e-9})

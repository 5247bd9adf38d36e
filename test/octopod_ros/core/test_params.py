"""Octopod description: data, mirror rule, YAML, validation.

Thesis: Silva Rico (2009) Table 2.1 and §3.3.2; decisions: docs/decisions/octopod-kinematics-description-tables.md.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core import (
    ACTUATED_INDEX,
    ACTUATED_JOINT_NAMES,
    IK_ORDER,
    JOINT_NAMES,
    LEG_MODULE,
    THETA2,
    THETA6,
    THETA19,
    default_params,
    joint_index,
    joint_name,
    load_params,
    params_from_dict,
    params_to_dict,
    params_to_yaml,
)

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'octopod.yaml'
P = default_params()


def test_config_file_is_the_default_description():
    assert load_params(CONFIG) == P


def test_table_2_1_five_bar_consistency():
    """d8 − d11 = −d22 for every leg (y part of loop 2, thesis eq. 2.39a [D])."""
    g = P.geom
    np.testing.assert_allclose(g.d8 - g.d11, -g.d22, atol=1e-15)
    # Leg plane offset y = d5 − d22 = ∓0.018 (Table 2.1 [D]).
    np.testing.assert_allclose(g.d5 - g.d22, [-0.018, 0.018] * 4, atol=1e-15)


def test_mass_totals_match_spec():
    """docs/decisions/octopod-kinematics-reference-pose.md [D]: long leg 2.652079810189 kg, short 1.707949312708 kg,
    total 44.322180367942 kg."""
    legm = P.geom.m.sum(axis=1)
    np.testing.assert_allclose(legm[[0, 1, 6, 7]], 2.652079810189, atol=1e-12)
    np.testing.assert_allclose(legm[[2, 3, 4, 5]], 1.707949312708, atol=1e-12)
    assert abs(P.total_mass - 44.322180367942) < 1e-11
    assert abs(P.total_mass * P.g - 434.8006) < 1e-4


def test_mirror_rule_body6_and_modules():
    """Only body 6i's y_G and I_xy flip for even legs; modules differ in the sign of I_xz
    (docs/decisions/octopod-kinematics-description-tables.md)."""
    g = P.geom
    for odd, even in ((0, 1), (2, 3), (4, 5), (6, 7)):
        np.testing.assert_array_equal(g.c[even, 3] * [1, -1, 1], g.c[odd, 3])
        flip = np.array([[1, -1, 1], [-1, 1, 1], [1, 1, 1]])
        np.testing.assert_array_equal(g.I_cg[even, 3] * flip, g.I_cg[odd, 3])
        for b in (0, 1, 2, 4):
            np.testing.assert_array_equal(g.c[even, b], g.c[odd, b])
            np.testing.assert_array_equal(g.I_cg[even, b], g.I_cg[odd, b])
    assert g.c[1, 3, 1] == pytest.approx(-0.001727798051)
    I = P.module_inertia()
    np.testing.assert_array_equal(I[1] * [[1, 1, -1], [1, 1, 1], [-1, 1, 1]], I[0])
    assert I[0, 0, 2] == pytest.approx(-0.002103764270)


def test_long_and_short_legs_and_modules():
    """Legs 1, 2, 7, 8 long (d7 = 0.1), 3–6 short; legs 1–4 on module 1 (thesis Table 2.1)."""
    np.testing.assert_array_equal(P.geom.d7, [0.1, 0.1, 0.06, 0.06, 0.06, 0.06, 0.1, 0.1])
    assert LEG_MODULE == (0, 0, 0, 0, 1, 1, 1, 1)
    np.testing.assert_array_equal(P.geom.r_h[:, 0], [0.025, 0.025, -0.155, -0.155, 0.155, 0.155, -0.025, -0.025])
    np.testing.assert_array_equal(P.r_s, [[-0.22, 0, 0], [0.22, 0, 0]])


def test_inertia_reference_flag_parallel_axis():
    """frame_origin: I_CG = I_O − m(|c|² E3 − c cᵀ) (docs/decisions/octopod-kinematics-inertia-reference.md), checked
    for every body entry by hand."""
    po = default_params(inertia_reference='frame_origin')
    for i in range(8):
        for b, body in enumerate(P.legs[i].bodies):
            c = np.array(body.c)
            shift = body.m * (c @ c * np.eye(3) - np.outer(c, c))
            np.testing.assert_allclose(po.geom.I_cg[i, b], np.array(body.I) - shift, atol=1e-18)
            np.testing.assert_allclose(P.geom.I_origin[i, b], np.array(body.I) + shift, atol=1e-18)
            np.testing.assert_array_equal(P.geom.I_cg[i, b], np.array(body.I))


def test_defaults_are_spec_recommendations():
    assert (P.L_s, P.body_height, P.g) == (0.22, 0.20, 9.81)
    assert (P.theta2_root, P.theta19_root, P.theta6_mode) == (1, 1, 1)
    assert P.theta16_policy == 'thesis'
    assert P.inertia_reference == 'cg'


def test_joint_names():
    assert len(JOINT_NAMES) == 72 and len(set(JOINT_NAMES)) == 72
    assert JOINT_NAMES[:9] == tuple(f'leg1_{k}' for k in IK_ORDER)
    assert JOINT_NAMES[9 * 4 + 6] == 'leg5_theta6'
    assert ACTUATED_JOINT_NAMES[:3] == ('leg1_theta2', 'leg1_theta6', 'leg1_theta19')
    assert len(ACTUATED_JOINT_NAMES) == 24
    assert ACTUATED_INDEX == (THETA2, THETA6, THETA19)
    flat = np.array(JOINT_NAMES).reshape(8, 9)[:, list(ACTUATED_INDEX)].ravel()
    assert tuple(flat) == ACTUATED_JOINT_NAMES
    assert joint_index('leg3_theta6') == (2, 6)
    assert joint_name(8, 'theta9') == 'leg8_theta9'
    with pytest.raises(ParameterError, match=r'joint name: unknown .leg9_theta2.'):
        joint_index('leg9_theta2')
    with pytest.raises(ParameterError, match=r'angle: unknown .theta3.'):
        joint_name(1, 'theta3')


@pytest.mark.parametrize('leg', [0, 9, -1, 2.0, True])
def test_leg_index_out_of_range(leg):
    with pytest.raises(ParameterError, match=r'leg: expected an integer 1\.\.8'):
        P.leg(leg)


def test_yaml_round_trip_with_flags(tmp_path):
    p = default_params(theta6_mode=-1, theta16_policy='continuous', inertia_reference='frame_origin', L_s=0.25)
    path = tmp_path / 'o.yaml'
    params_to_yaml(p, path)
    q = load_params(path)
    assert q == p
    assert q.theta6_mode == -1
    np.testing.assert_array_equal(q.geom.I_cg, p.geom.I_cg)


def test_missing_file_is_not_converted(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_params(tmp_path / 'nope.yaml')


def _data():
    return copy.deepcopy(params_to_dict(P))


def test_missing_entry_is_named(tmp_path):
    data = _data()
    del data['legs'][3]['d18']
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ParameterError, match=r'^legs\[3\]\.d18: missing$'):
        load_params(path)


@pytest.mark.parametrize(('edit', 'match'), [
    (lambda d: d['legs'][3].__setitem__('d22', 0.02), r'legs\[3\]\.d22: five-bar closure needs d8 - d11 = -d22'),
    (lambda d: d['legs'][5].__setitem__('d20', -0.1), r'legs\[5\]\.d20: expected a length > 0'),
    (lambda d: d['legs'][0].__setitem__('d7', 'long'), r'legs\[0\]\.d7: expected a number'),
    (lambda d: d['legs'][2]['bodies']['b6'].__setitem__('m', 0.0),
     r'legs\[2\]\.bodies\.b6\.m: expected a finite mass > 0'),
    (lambda d: d['legs'][2]['bodies']['b7']['I'][0].__setitem__(1, 1.0),
     r'legs\[2\]\.bodies\.b7\.I: inertia tensor must be symmetric'),
    (lambda d: d['legs'][2]['bodies'].pop('b5'), r'legs\[2\]\.bodies\.b5: missing'),
    (lambda d: d['modules'][1].__setitem__('c', [0, 0]), r'modules\[1\]\.c: expected 3 components'),
    (lambda d: d['legs'].pop(), r'legs: expected a list of 8 legs, got 7'),
    (lambda d: d.__setitem__('theta6_mode', 0), r"theta6_mode: expected '\+' or '-', got 0"),
    (lambda d: d.__setitem__('theta16_policy', 'nearest'), r"theta16_policy: expected 'thesis' or 'continuous'"),
    (lambda d: d.__setitem__('L_s', -0.2), r'L_s: expected a finite number > 0'),
    (lambda d: d.__setitem__('gravity', 9.8), r'gravity: unknown key'),
])
def test_inconsistent_entries_are_named(edit, match):
    data = _data()
    edit(data)
    with pytest.raises(ParameterError, match=match):
        params_from_dict(data)


def test_overrides_are_validated():
    with pytest.raises(ParameterError, match=r'inertia_reference: expected'):
        default_params(inertia_reference='origin')
    with pytest.raises(ParameterError, match=r'theta2_root: expected \+1 or -1'):
        default_params(theta2_root=2)


def test_geometry_arrays_are_read_only():
    with pytest.raises(ValueError, match='read-only'):
        P.geom.d20[0] = 1.0

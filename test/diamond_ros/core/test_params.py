"""DiamondParams: Appendix-B transcription checks, validation messages, overrides.

Thesis: García Gálvez (2008) Appendix B; decisions: docs/decisions/diamond-appendix-b-parameters.md.
"""

from __future__ import annotations

import dataclasses

import pytest

from closed_chain_sim.core.errors import ParameterError
from diamond_ros.core.params import (
    ACTUATED_JOINT_NAMES,
    APPENDIX_B,
    JOINT_NAMES,
    DiamondParams,
    params_from_dict,
)


def test_appendix_b_internal_relations():
    """Appendix-B observations [D]: doubled right bars, copied auxiliary bars, total mass."""
    p = APPENDIX_B
    assert p.m4 == pytest.approx(2 * p.m2, rel=1e-12)
    assert p.m5 == pytest.approx(2 * p.m3, rel=1e-12)
    assert p.Ig4 == pytest.approx(2 * p.Ig2, rel=1e-12)
    assert p.Ig5 == pytest.approx(2 * p.Ig3, rel=1e-12)
    assert (p.m7, p.Ig7, p.m9, p.Ig9) == (p.m3, p.Ig3, p.m2, p.Ig2)
    total = sum(getattr(p, f'm{k}') for k in range(2, 10))
    assert total == pytest.approx(0.47603, abs=5e-6)
    # reach annulus 0.132 m <= d <= 0.376 m (|x2 − x3| <= d <= x2 + x3 from (T3.8) [D])
    assert p.reach_left == pytest.approx((0.132, 0.376), abs=1e-12)
    assert p.reach_right == pytest.approx((0.132, 0.376), abs=1e-12)


def test_joint_names():
    assert JOINT_NAMES == ('theta2', 'theta3', 'theta4', 'theta5')
    assert set(ACTUATED_JOINT_NAMES) <= set(JOINT_NAMES)


def test_inertia_about_pivot_subtracts_parallel_axis_term():
    cg = APPENDIX_B.centroidal_inertias()
    piv = params_from_dict({'inertia_about': 'pivot'}).centroidal_inertias()
    p = APPENDIX_B
    assert cg[3] == p.Ig3
    assert piv[3] == pytest.approx(p.Ig3 - p.m3 * p.x3g**2, rel=1e-12)
    assert piv[9] == pytest.approx(p.Ig9 - p.m9 * p.x2g**2, rel=1e-12)  # bar 9 copies bar 2's CG
    # docs/decisions/diamond-inertia-about.md: the tabulated value is close to m L²/3 about the pivot -> centroidal ~ m
    # L²/12 order
    assert 0.0 < piv[2] < cg[2]


def test_params_frozen_and_hashable():
    with pytest.raises(dataclasses.FrozenInstanceError):
        APPENDIX_B.x1 = 0.1  # type: ignore[misc]
    assert hash(APPENDIX_B) == hash(DiamondParams())


@pytest.mark.parametrize(('override', 'pattern'), [
    ({'x2': -0.1}, r'x2: expected > 0 m'),
    ({'x3g': 0.3}, r'x3g: expected <= x3'),
    ({'m5': -1.0}, r'm5: expected >= 0'),
    ({'g': float('nan')}, r'g: expected a finite number'),
    ({'m2': 'heavy'}, r'm2: expected a real number'),
    ({'branch': (1, 0, -1, 1)}, r'branch: expected 4 signs'),
    ({'branch': 5}, r'branch: expected 4 signs'),
    ({'inertia_about': 'tip'}, r"inertia_about: expected one of \('cg', 'pivot'\)"),
    ({'F_e': (1.0,)}, r'F_e: expected 2 components'),
    ({'singular_margin': 0.0}, r'singular_margin: expected in \(0, 1\)'),
    ({'payload_mass': -0.1}, r'payload_mass: expected >= 0'),
    ({'inertia_about': 'pivot', 'Ig2': 1e-6}, r'negative centroidal inertia for body 2'),
])
def test_invalid_parameters_name_field_and_bound(override, pattern):
    with pytest.raises(ParameterError, match=pattern):
        params_from_dict(override)


def test_params_from_dict_unknown_key_lists_valid_ones():
    with pytest.raises(ParameterError, match=r"unknown DiamondParams field\(s\) \['x7'\]; valid: x1, x2"):
        params_from_dict({'x7': 0.2})


def test_params_from_dict_coerces_lists_and_ints():
    p = params_from_dict({'branch': [-1, 1, 1, -1], 'F_e': [0, -1], 'payload_mass': 1})
    assert p.branch == (-1, 1, 1, -1)
    assert p.F_e == (0.0, -1.0)
    assert isinstance(p.payload_mass, float)
    assert p.m6_total == pytest.approx(APPENDIX_B.m6 + 1.0)

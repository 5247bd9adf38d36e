"""``A cos θ + B sin θ + C = 0`` and angle wrapping (closed_chain_sim.core.trig)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from closed_chain_sim.core.errors import UnreachableError
from closed_chain_sim.core.trig import RATIO_TOL, first_unreachable, solve_trig, trig_ratio, trig_roots, wrap

angles = st.floats(-math.pi, math.pi)
coefficient = st.floats(0.1, 10.0)


@given(theta=angles, A=coefficient, B=st.floats(-10.0, 10.0), sign=st.sampled_from([1, -1]))
def test_both_roots_satisfy_the_equation(theta: float, A: float, B: float, sign: int) -> None:
    C = -(A * math.cos(theta) + B * math.sin(theta))
    t = float(solve_trig(np.array(A), np.array(B), np.array(C), sign, where='test'))
    assert abs(A * math.cos(t) + B * math.sin(t) + C) < 1e-9 * (1.0 + math.hypot(A, B))


@given(theta=angles, A=coefficient, B=st.floats(-10.0, 10.0))
def test_one_of_the_roots_is_the_angle_itself(theta: float, A: float, B: float) -> None:
    C = -(A * math.cos(theta) + B * math.sin(theta))
    roots = trig_roots(A, B, C, where='test')
    distances = [abs(float(wrap(roots.root(s) - theta))) for s in (1, -1)]
    assert min(distances) < 1e-6
    assert float(roots.margin) >= -RATIO_TOL


def test_roots_in_closed_form() -> None:
    # cos θ = 0.5 (A = 1, B = 0, C = −0.5): θ = ±π/3; with A = −1 (cos θ = −0.5) atan2 gives δ = π
    np.testing.assert_allclose(solve_trig(1.0, 0.0, -0.5, +1, where='t'), math.pi / 3, atol=1e-15)
    np.testing.assert_allclose(solve_trig(1.0, 0.0, -0.5, -1, where='t'), -math.pi / 3, atol=1e-15)
    np.testing.assert_allclose(solve_trig(-1.0, 0.0, -0.5, +1, where='t'), math.pi + math.pi / 3, atol=1e-15)
    roots = trig_roots(0.0, 2.0, -2.0, where='t')  # 2 sin θ = 2: the double root θ = π/2
    np.testing.assert_allclose([roots.root(1), roots.root(-1)], [math.pi / 2] * 2, atol=1e-7)
    np.testing.assert_allclose(roots.margin, 0.0, atol=1e-15)


def test_broadcasting_and_array_signs() -> None:
    A = np.ones((4, 8))
    B = np.zeros(8)
    C = np.full((4, 1), -0.5)
    theta = solve_trig(A, B, C, np.where(np.arange(8) % 2 == 0, 1.0, -1.0), where='t')
    assert theta.shape == (4, 8)
    np.testing.assert_allclose(theta[0, ::2], math.pi / 3, atol=1e-15)
    np.testing.assert_allclose(theta[0, 1::2], -math.pi / 3, atol=1e-15)


def test_unreachable_names_the_first_sample_and_the_ratio() -> None:
    C = np.array([[0.0, -0.5], [-2.5, -3.0]])
    with pytest.raises(UnreachableError, match=r'^T3\.8 theta2: no real solution at index \(1, 0\): '
                                               r'\|C\|/sqrt\(A\^2\+B\^2\) = 2\.5 > 1$') as info:
        solve_trig(np.ones((2, 2)), np.zeros((2, 2)), C, 1, where='T3.8 theta2')
    assert info.value.index == (1, 0)
    assert info.value.ratio == pytest.approx(2.5)
    assert info.value.where == 'T3.8 theta2'
    assert isinstance(info.value, ValueError)


def test_unreachable_where_may_depend_on_the_index_and_carries_the_bound() -> None:
    with pytest.raises(UnreachableError, match=r'^leg 3 theta19: no real solution at index \(0, 2\): '
                                               r'.* = 2 > 1 \(reach exceeded\)$') as info:
        trig_roots(np.ones((1, 8)), 0.0, -2.0 * np.eye(1, 8, 2), where=lambda i: f'leg {i[-1] + 1} theta19',
                   detail='reach exceeded')
    assert info.value.detail == 'reach exceeded'


def test_degenerate_equation_is_unreachable_not_nan() -> None:
    with pytest.raises(UnreachableError, match=r'index \(\)'):
        solve_trig(0.0, 0.0, 0.0, 1, where='A = B = 0')
    assert np.isnan(trig_ratio(0.0, 0.0, 0.0))
    assert first_unreachable(np.array([0.0, np.nan])) == (1,)


def test_tolerance_at_the_workspace_boundary() -> None:
    ratio = np.array([1.0 + 0.5 * RATIO_TOL, -1.0 - 0.5 * RATIO_TOL])
    assert first_unreachable(ratio) is None
    assert first_unreachable(np.array([1.0 + 2.0 * RATIO_TOL])) == (0,)
    # just past |ratio| = 1 but within the slack: the root is the boundary one, arccos(±1)
    np.testing.assert_allclose(solve_trig(1.0, 0.0, -(1.0 + 0.5 * RATIO_TOL), 1, where='t'), 0.0, atol=1e-15)


@given(a=st.floats(-1e6, 1e6))
def test_wrap_range_and_periodicity(a: float) -> None:
    w = float(wrap(a))
    assert -math.pi < w <= math.pi
    assert abs(math.remainder(w - a, 2.0 * math.pi)) < 1e-9 * (1.0 + abs(a))
    assert float(wrap(w)) == w  # idempotent


def test_wrap_end_points() -> None:
    np.testing.assert_array_equal(wrap([math.pi, -math.pi, 0.0, 3 * math.pi]), [math.pi, math.pi, 0.0, math.pi])
    assert wrap(np.zeros((2, 3))).shape == (2, 3)

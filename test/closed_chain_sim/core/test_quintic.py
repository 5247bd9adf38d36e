"""Rest-to-rest quintic time scaling (closed_chain_sim.core.quintic)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.quintic import quintic_profile


def test_end_conditions_and_peak() -> None:
    T = 3.0
    q = quintic_profile(np.array([0.0, T / 2, T]), T)
    np.testing.assert_allclose(q.s, [0.0, 0.5, 1.0], atol=1e-15)
    np.testing.assert_allclose(q.sd[[0, 2]], 0.0, atol=1e-15)
    np.testing.assert_allclose(q.sdd, 0.0, atol=1e-15)  # zero at both ends and at the inflection T/2
    assert q.sd[1] == pytest.approx(1.875 / T)  # peak speed 15/8 per unit time


def test_thesis_example_numbers() -> None:
    """Silva Rico 2009, Appendix B, 3 m in 40 s: s(20) = 1.5 m, ṡ(20) = 0.140625 m/s."""
    q = quintic_profile(np.array([20.0]), 40.0, scale=3.0)
    assert q.s[0] == pytest.approx(1.5, abs=1e-12)
    assert q.sd[0] == pytest.approx(0.140625, abs=1e-12)


@given(t=st.floats(0.05, 2.95), T=st.floats(1.0, 10.0), scale=st.floats(0.1, 5.0))
def test_derivatives_match_central_differences(t: float, T: float, scale: float) -> None:
    t = t / 3.0 * T
    h = 1e-5 * T
    q = quintic_profile(np.array([t - h, t, t + h]), T, scale)
    assert q.sd[1] == pytest.approx((q.s[2] - q.s[0]) / (2 * h), rel=1e-6, abs=1e-9 * scale)
    assert q.sdd[1] == pytest.approx((q.sd[2] - q.sd[0]) / (2 * h), rel=1e-5, abs=1e-7 * scale / T)


@given(t=st.floats(-100.0, 100.0))
def test_held_at_rest_outside_the_interval(t: float) -> None:
    q = quintic_profile(t, 2.0, 4.0)
    assert 0.0 <= float(q.s) <= 4.0
    if not 0.0 < t < 2.0:
        assert float(q.s) in (0.0, 4.0)
        assert float(q.sd) == 0.0
        assert float(q.sdd) == 0.0


def test_shape_follows_t() -> None:
    q = quintic_profile(np.zeros((3, 4)), 1.0)
    assert q.s.shape == q.sd.shape == q.sdd.shape == (3, 4)


@pytest.mark.parametrize('T', [0.0, -1.0, float('nan'), float('inf')])
def test_bad_duration_is_named(T: float) -> None:
    with pytest.raises(ParameterError, match=r'quintic duration T must be > 0 s, got'):
        quintic_profile(0.5, T)

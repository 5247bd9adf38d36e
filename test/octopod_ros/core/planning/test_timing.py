"""Body time laws (``planning/timing.py``): end conditions, derivatives by finite differences, the
thesis' quintic unchanged."""

from __future__ import annotations

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.quintic import quintic_profile
from octopod_ros.core import WalkConfig, plan_walk
from octopod_ros.core.planning.timing import BodyTiming, cruise_profile


def test_cruise_ends_at_rest_and_cruises_at_s_over_tf_minus_ramp() -> None:
    t = np.linspace(0.0, 40.0, 40001)
    q = cruise_profile(t, 40.0, 3.0, 5.0)
    assert q.s[0] == 0.0
    assert q.s[-1] == pytest.approx(3.0, abs=1e-14)
    assert q.sd[0] == q.sd[-1] == 0.0
    assert q.sdd[0] == pytest.approx(0.0, abs=1e-15)
    assert q.sdd[-1] == pytest.approx(0.0, abs=1e-15)
    assert q.sd.max() == pytest.approx(3.0 / 35.0, rel=1e-12)
    cruise = (t > 5.0) & (t < 35.0)
    np.testing.assert_allclose(q.sd[cruise], 3.0 / 35.0, rtol=1e-12)
    assert np.all(np.diff(q.s) >= 0.0)


@pytest.mark.parametrize('t0', [0.3, 4.99, 5.0, 17.0, 35.0, 38.2])
def test_cruise_derivatives_by_central_differences(t0: float) -> None:
    h = 1e-5
    q = cruise_profile(np.array([t0 - h, t0, t0 + h]), 40.0, 3.0, 5.0)
    assert q.sd[1] == pytest.approx((q.s[2] - q.s[0]) / (2 * h), abs=1e-9)
    assert q.sdd[1] == pytest.approx((q.sd[2] - q.sd[0]) / (2 * h), abs=1e-7)


def test_quintic_law_is_the_thesis_plan() -> None:
    """The default timing keeps the thesis plan bit for bit (Appendix B, eqs. B.6–B.8)."""
    cfg = WalkConfig(duration=2.0, gamma_f=0.15)
    plan = plan_walk(cfg)
    q = quintic_profile(plan.t, 2.0, plan.path.S)
    np.testing.assert_array_equal(plan.s, q.s)
    np.testing.assert_array_equal(plan.s_d, q.sd)
    explicit = plan_walk(WalkConfig(duration=2.0, gamma_f=0.15, timing=BodyTiming(law='quintic')))
    np.testing.assert_array_equal(explicit.x, plan.x)


def test_cruise_plan_walks_the_same_path_in_the_same_time() -> None:
    base = plan_walk(WalkConfig(duration=4.0, gamma_f=0.3))
    cruise = plan_walk(WalkConfig(duration=4.0, gamma_f=0.3, timing=BodyTiming(law='cruise', ramp=1.0)))
    assert cruise.t[-1] == base.t[-1]
    np.testing.assert_allclose(cruise.x[-1], base.x[-1], atol=1e-12)
    np.testing.assert_allclose(cruise.x[:, 0, 1:], base.x[:, 0, 1:], atol=1e-12)  # the same straight line
    assert cruise.s_d.max() < base.s_d.max()


@pytest.mark.parametrize(('kwargs', 'match'), [
    ({'law': 'linear'}, r"timing law.*'linear'"),
    ({'ramp': -1.0}, r'timing ramp.*-1\.0'),
    ({'ramp': True}, r'timing ramp.*True'),
])
def test_bad_timing_is_named(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        BodyTiming(**kwargs)  # type: ignore[arg-type]


def test_ramp_longer_than_half_the_walk_is_refused() -> None:
    with pytest.raises(ParameterError, match=r'timing ramp = 30\.0 s.*duration / 2 = 20\.0'):
        plan_walk(WalkConfig(timing=BodyTiming(law='cruise', ramp=30.0)))

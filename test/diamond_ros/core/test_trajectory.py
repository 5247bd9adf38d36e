"""Semi-ellipse trajectory: quintic boundary conditions, derivatives, symmetry, T1/T2 reachability.

Thesis: García Gálvez (2008) §5.2.1; decisions: docs/decisions/diamond-trajectory-sets.md–2.15.
"""

from __future__ import annotations

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError, ShapeError, SingularityError, UnreachableError
from diamond_ros.core.kinematics import inverse_kinematics, wrap_angle
from diamond_ros.core.params import APPENDIX_B, params_from_dict
from diamond_ros.core.trajectory import (
    DIRECTIONS,
    TRAJECTORY_SETS,
    TrajectorySet,
    semi_ellipse,
    trajectory_set,
    validate_trajectory,
)

P = APPENDIX_B


@pytest.mark.parametrize('name', sorted(TRAJECTORY_SETS))
@pytest.mark.parametrize('direction', DIRECTIONS)
def test_quintic_boundary_conditions_and_end_points(name, direction):
    tr = semi_ellipse(name, direction)
    ts = tr.tset
    ends = tr.sample(np.array([0.0, tr.duration]))
    np.testing.assert_allclose(ends.s, [0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(ends.sd, 0.0, atol=1e-15)
    np.testing.assert_allclose(ends.sdd, 0.0, atol=1e-15)
    np.testing.assert_allclose(ends.qd, 0.0, atol=1e-15)
    np.testing.assert_allclose(ends.qdd, 0.0, atol=1e-15)
    right, left = (ts.x_c + ts.a, ts.y_c), (ts.x_c - ts.a, ts.y_c)
    start, end = (right, left) if direction == 'right_to_left' else (left, right)
    np.testing.assert_allclose(ends.q, [start, end], atol=1e-15)
    mid = tr.sample(tr.duration / 2)
    np.testing.assert_allclose(mid.q, (ts.x_c, ts.y_c + ts.sigma * ts.b), atol=1e-15)  # apex
    # rest-to-rest quintic (docs/decisions/diamond-quintic-on-ellipse-angle.md): peak ṡ = 1.875 / T at T/2, peak |s̈| =
    # 5.7735 / T²
    t = tr.time_grid(30001)
    ref = tr.sample(t)
    assert np.max(ref.sd) == pytest.approx(1.875 / ts.T, rel=1e-9)
    assert np.max(np.abs(ref.sdd)) == pytest.approx(5.7735 / ts.T**2, rel=1e-4)
    # held at rest outside [0, T]
    out = tr.sample(np.array([-1.0, ts.T + 1.0]))
    np.testing.assert_allclose(out.q, [start, end], atol=1e-15)
    np.testing.assert_allclose(out.qd, 0.0, atol=0)


@pytest.mark.parametrize('name', sorted(TRAJECTORY_SETS))
def test_points_lie_on_the_semi_ellipse(name):
    tr = semi_ellipse(name)
    ts = tr.tset
    q = tr.sample(tr.time_grid(601)).q
    np.testing.assert_allclose(((q[:, 0] - ts.x_c) / ts.a) ** 2 + ((q[:, 1] - ts.y_c) / ts.b) ** 2, 1.0,
                               atol=1e-12)
    assert np.all(ts.sigma * (q[:, 1] - ts.y_c) >= -1e-15)  # on the σ side of the chord
    assert np.all(np.diff(q[:, 0]) <= 0)  # right to left: x decreases monotonically


@pytest.mark.parametrize('direction', DIRECTIONS)
def test_derivatives_match_finite_differences(direction):
    tr = semi_ellipse('T1', direction)
    t = np.linspace(0.05, 2.95, 59)
    h = 1e-5
    lo, mid, hi = tr.sample(t - h), tr.sample(t), tr.sample(t + h)
    np.testing.assert_allclose((hi.q - lo.q) / (2 * h), mid.qd, rtol=0, atol=1e-8)
    np.testing.assert_allclose((hi.qd - lo.qd) / (2 * h), mid.qdd, rtol=0, atol=1e-7)
    np.testing.assert_allclose((hi.s - lo.s) / (2 * h), mid.sd, rtol=0, atol=1e-9)
    np.testing.assert_allclose((hi.sd - lo.sd) / (2 * h), mid.sdd, rtol=0, atol=1e-9)


@pytest.mark.parametrize('name', sorted(TRAJECTORY_SETS))
def test_time_reversal_symmetry(name):
    """[D] (García Gálvez (2008) §5.3 cases 1, 2): case 2 is the time reversal of case 1: q_LR(t) = q_RL(T − t)."""
    rl, lr = semi_ellipse(name, 'right_to_left'), semi_ellipse(name, 'left_to_right')
    t = rl.time_grid(301)
    a, b = lr.sample(t), rl.sample(rl.duration - t)
    np.testing.assert_allclose(a.q, b.q, atol=1e-15)
    np.testing.assert_allclose(a.qd, -b.qd, atol=1e-14)
    np.testing.assert_allclose(a.qdd, b.qdd, atol=1e-13)


def test_scalar_sample_shapes():
    ref = semi_ellipse('T2').sample(1.0)
    assert ref.q.shape == ref.qd.shape == ref.qdd.shape == (2,)
    assert ref.s.shape == ()
    assert semi_ellipse('T2').at(1.0).q == pytest.approx(ref.q)


@pytest.mark.parametrize('name', sorted(TRAJECTORY_SETS))
def test_unwrapped_angles_are_continuous(name):
    tr = semi_ellipse(name)
    t = tr.time_grid(601)
    ref = tr.sample(t)
    jt = inverse_kinematics(P, ref.q, ref.qd, ref.qdd)
    step = np.max(np.abs(np.diff(jt.theta, axis=0)))
    # the rate bounds the step: |Δθ| <= max|ω| Δt (+ curvature), far below the wrapping jump
    assert step <= 1.05 * np.max(np.abs(jt.omega)) * (t[1] - t[0])
    # the wrapped angles do cross ±180° on these paths (docs/decisions/diamond-angle-unwrapping.md), so unwrapping was
    # needed
    assert np.max(np.abs(np.diff(wrap_angle(jt.theta), axis=0))) > np.pi
    # the unwrapped angles integrate ω (trapezoid) to the net change
    net = np.sum(0.5 * (jt.omega[1:] + jt.omega[:-1]) * np.diff(t)[:, None], axis=0)
    np.testing.assert_allclose(jt.theta[-1] - jt.theta[0], net, atol=2e-4)


def test_t1_and_t2_reachable_with_spec_margins():
    """docs/decisions/diamond-trajectory-sets.md: T1 min |Δ_L| = min |Δ_R| = 0.232, min |sin(θ5−θ3)| = 0.407; T2 margins
    >= 0.848."""
    for direction in DIRECTIONS:
        m1 = validate_trajectory(P, semi_ellipse('T1', direction))
        assert m1.type1_min == pytest.approx(0.232, abs=5e-4)
        assert m1.type2_min == pytest.approx(0.407, abs=5e-4)
        assert m1.t_type1 in (0.0, 3.0)  # the worst points are the chord ends
        m2 = validate_trajectory(P, semi_ellipse('T2', direction))
        assert min(m2.type1_min, m2.type2_min) >= 0.8475
        assert min(m2.type1_min, m2.type2_min) < 0.849


def test_unreachable_trajectory_names_time_and_point():
    tr = semi_ellipse(TrajectorySet(x_c=0.0, y_c=-0.10, a=0.35, b=0.15, sigma=-1, T=3.0))
    with pytest.raises(UnreachableError,
                       match=r'T3\.8 theta2.*\(trajectory at t = 0 s, point \(x, y\) = \(0\.35, -0\.1\) m: '
                       r'd_L = 0\.37936 m outside \[0\.132, 0\.376\] m\)$'):
        validate_trajectory(P, tr)


def test_singular_trajectory_names_time_and_point():
    p = params_from_dict({'singular_margin': 0.3})
    with pytest.raises(SingularityError, match=r'type I singularity margin 0\.23\d+ < singular_margin = 0\.3 '
                                               r'at t = 0 s, point \(x, y\) = \(0\.35, -0\.035\) m'):
        validate_trajectory(p, semi_ellipse('T1'))


def test_unknown_names_raise_parameter_error():
    with pytest.raises(ParameterError, match=r"unknown trajectory set 'T3'; valid: T1, T2"):
        trajectory_set('T3')
    with pytest.raises(ParameterError, match=r"unknown direction 'up'; valid: right_to_left, left_to_right"):
        semi_ellipse('T2', 'up')


@pytest.mark.parametrize(('kwargs', 'pattern'), [
    ({'T': 0.0}, r'T: duration must be > 0 s, got 0\.0'),
    ({'T': -3.0}, r'T: duration must be > 0 s'),
    ({'T': float('inf')}, r'T: expected a finite real number'),
    ({'a': 0.0}, r'a: semi-axis must be > 0 m'),
    ({'b': -0.1}, r'b: semi-axis must be >= 0 m'),
    ({'sigma': 0}, r'sigma: expected -1'),
])
def test_invalid_trajectory_set(kwargs, pattern):
    base = {'x_c': 0.0, 'y_c': -0.3, 'a': 0.1, 'b': 0.05, 'sigma': 1, 'T': 3.0}
    with pytest.raises(ParameterError, match=pattern):
        TrajectorySet(**{**base, **kwargs})


def test_non_finite_time_is_a_shape_error():
    with pytest.raises(ShapeError, match=r't: non-finite'):
        semi_ellipse('T2').sample(np.array([0.0, np.nan]))

"""The balanced gait style and its parts (swing 'bump', foothold centre 'gravity') against finite
differences, the thesis plan and the goals (same path, time and stride; feet ≤ 10 m/s²)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core import GaitParams, WalkConfig, plan_walk
from octopod_ros.core.planning.gait import nominal_feet, swing_bump
from octopod_ros.core.planning.styles import BALANCED_ORDER, GAIT_STYLES, gait_style
from octopod_ros.core.planning.timing import BodyTiming


def _plan(style: str, **kwargs: object) -> object:
    s = gait_style(style)
    return plan_walk(WalkConfig(gait=s.gait, timing=s.timing, **kwargs))  # type: ignore[arg-type]


@pytest.fixture(scope='module')
def balanced() -> object:
    return _plan('balanced')


def test_bump_derivatives() -> None:
    u = np.linspace(0.0, 1.0, 101)
    b, b1, b2 = swing_bump(u)
    h = 1e-6
    bp, bm = swing_bump(u + h)[0], swing_bump(u - h)[0]
    np.testing.assert_allclose(b1, (bp - bm) / (2 * h), atol=1e-7)
    b1p, b1m = swing_bump(u + h)[1], swing_bump(u - h)[1]
    np.testing.assert_allclose(b2, (b1p - b1m) / (2 * h), atol=1e-6)
    assert b[50] == pytest.approx(1.0)
    assert (b[0], b1[0], b2[0], b[-1], b1[-1], b2[-1]) == pytest.approx((0, 0, 0, 0, 0, 0), abs=1e-12)
    assert np.abs(b2).max() == pytest.approx(24.0)


def test_balanced_feet_velocity_and_acceleration_by_finite_differences(balanced: object) -> None:
    """The planned foot velocity and acceleration are the time derivatives of the planned positions."""
    plan = balanced
    # a fine plan over one swing of leg 3 (the first phase of the cruise)
    s = gait_style('balanced')
    fine = plan_walk(WalkConfig(gait=s.gait, timing=s.timing, rate_hz=2000.0))
    dt = 1.0 / 2000.0
    k = np.arange(30000, 32000)  # t = 15.0 .. 16.0 s
    v_fd = (fine.feet_p[k + 1] - fine.feet_p[k - 1]) / (2 * dt)
    a_fd = (fine.feet_v[k + 1] - fine.feet_v[k - 1]) / (2 * dt)
    # away from lift-off and touchdown (the quintic's jerk jumps there)
    inner = (fine.stance[k - 1] == fine.stance[k]) & (fine.stance[k + 1] == fine.stance[k])
    assert (~fine.stance[k] & inner).sum() > 500
    np.testing.assert_allclose(fine.feet_v[k][inner], v_fd[inner], atol=2e-5)
    np.testing.assert_allclose(fine.feet_a[k][inner], a_fd[inner], atol=2e-3)
    assert plan.n == 4001


def test_balanced_walks_the_thesis_path_in_the_same_time_with_the_same_stride(balanced: object) -> None:
    thesis = _plan('thesis')
    plan = balanced
    assert plan.t[-1] == thesis.t[-1] == 40.0
    np.testing.assert_allclose(plan.x[[0, -1]], thesis.x[[0, -1]], atol=1e-12)
    assert plan.gait.stride == thesis.gait.stride == pytest.approx(0.1)
    assert plan.gait.n_steps == thesis.gait.n_steps == 30
    np.testing.assert_allclose(plan.x[:, :, 1:], np.broadcast_to(thesis.x[0, :, 1:], (plan.n, 2, 2)), atol=1e-12)


def test_balanced_feet_accelerate_at_most_10(balanced: object) -> None:
    acc = np.linalg.norm(balanced.feet_a, axis=-1).max()
    assert acc <= 10.0
    assert acc == pytest.approx(8.18, abs=0.02)
    thesis = _plan('thesis')
    assert np.linalg.norm(thesis.feet_a, axis=-1).max() == pytest.approx(35.6, abs=0.1)


def test_balanced_pairs_keep_three_feet_per_module(balanced: object) -> None:
    stance = balanced.stance
    assert np.all(stance[:, :4].sum(axis=1) >= 3)
    assert np.all(stance[:, 4:].sum(axis=1) >= 3)
    first_swing = [tuple(np.flatnonzero(~stance[k]) + 1) for k in np.flatnonzero((~stance).any(axis=1))[:1]]
    assert first_swing[0] == BALANCED_ORDER[0]


def test_gravity_centre_moves_the_footholds_downhill_by_h_tan_alpha() -> None:
    slope = {'surface': 'z - 0.3*x', 'curve': ('gamma', '0', '0.3*gamma'), 'duration': 2.0, 'gamma_f': 0.15}
    gait = GaitParams()
    moved = GaitParams(center='gravity')
    a = plan_walk(WalkConfig(gait=gait, **slope))  # type: ignore[arg-type]
    b = plan_walk(WalkConfig(gait=moved, **slope))  # type: ignore[arg-type]
    shift = nominal_feet(b.path, moved, np.array([0.0]))[0] - nominal_feet(a.path, gait, np.array([0.0]))[0]
    alpha = math.atan(0.3)
    downhill = -np.array([math.cos(alpha), 0.0, math.sin(alpha)])
    np.testing.assert_allclose(shift, np.tile(0.2 * math.tan(alpha) * downhill, (8, 1)), atol=1e-9)
    flat_a, flat_b = plan_walk(WalkConfig(duration=2.0, gamma_f=0.15)), plan_walk(
        WalkConfig(gait=moved, duration=2.0, gamma_f=0.15))
    np.testing.assert_allclose(flat_a.feet_p, flat_b.feet_p, atol=1e-15)


def test_styles_and_bad_values() -> None:
    assert GAIT_STYLES == ('thesis', 'balanced')
    assert gait_style('thesis').gait == GaitParams()
    assert gait_style('thesis').timing == BodyTiming()
    with pytest.raises(ParameterError, match=r"gait style.*'fast'"):
        gait_style('fast')
    with pytest.raises(ParameterError, match=r"gait swing.*'zigzag'"):
        GaitParams(swing='zigzag')  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"gait center.*'hip'"):
        GaitParams(center='hip')  # type: ignore[arg-type]

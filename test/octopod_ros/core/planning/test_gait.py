"""Gait scheduler invariants (Silva Rico (2009): text after Table 2.1 "six of the eight legs", conclusions;
docs/decisions/octopod-planning-*.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core.planning.curve import circle, line, on_height_field
from octopod_ros.core.planning.gait import WAVE_ORDER, GaitParams, feet_motion, schedule, wave_contact
from octopod_ros.core.planning.path import BodyPathParams, build_body_path
from octopod_ros.core.planning.surface import plane, sinusoidal_terrain

T = np.arange(4001) * 0.01  # thesis run at 100 Hz


def _run(surface=None, curve=None, gait=None, gamma_f=3.0):
    path = build_body_path(BodyPathParams(surface=surface or plane(), curve=curve or line(), gamma_f=gamma_f))
    gait = gait or GaitParams()
    sched = schedule(path, gait)
    body = path.motion(T)
    return path, gait, sched, body, feet_motion(sched, gait, body.s, body.s_d, body.s_dd)


@pytest.fixture(scope='module')
def thesis():
    return _run()


@pytest.fixture(scope='module')
def terrain():
    s = sinusoidal_terrain(0.02, 1.5)
    return _run(s, on_height_field(s, 'gamma', '0'))


def test_default_table_is_the_spec_wave():
    table = np.array(wave_contact())
    assert table.shape == (8, 4)
    for k, legs in enumerate(WAVE_ORDER):
        assert set(np.flatnonzero(~table[:, k]) + 1) == set(legs)
    assert WAVE_ORDER == ((3, 5), (1, 7), (4, 6), (2, 8))


@pytest.mark.parametrize('fixture', ['thesis', 'terrain'])
def test_six_feet_down_three_per_module_at_every_tick(fixture, request):
    *_, feet = request.getfixturevalue(fixture)
    assert np.all(feet.stance.sum(axis=1) == 6)
    assert np.all(feet.stance[:, :4].sum(axis=1) == 3)
    assert np.all(feet.stance[:, 4:].sum(axis=1) == 3)


def _lift_offs(stance):
    """(tick, leg) of every stance → swing transition, plus legs already swinging at tick 0."""
    events = [(0, i) for i in np.flatnonzero(~stance[0])]
    rise = np.argwhere(stance[:-1] & ~stance[1:])
    events += [(int(k) + 1, int(i)) for k, i in rise]
    return sorted(events)


@pytest.mark.parametrize('fixture', ['thesis', 'terrain'])
def test_each_leg_swings_once_per_step_in_table_order(fixture, request):
    _, _, sched, _, feet = request.getfixturevalue(fixture)
    events = _lift_offs(feet.stance)
    for i in range(8):
        assert sum(1 for _, leg in events if leg == i) == sched.n_steps
    order1 = [leg + 1 for _, leg in events if leg < 4]
    order2 = [leg + 1 for _, leg in events if leg >= 4]
    assert order1 == [3, 1, 4, 2] * sched.n_steps
    assert order2 == [5, 7, 6, 8] * sched.n_steps
    # both modules lift their pair in the same tick (thesis §3.3.2, text of Figs. 3.20–3.22:
    # "se levanta un par de patas")
    ticks1 = [k for k, leg in events if leg < 4]
    ticks2 = [k for k, leg in events if leg >= 4]
    assert ticks1 == ticks2


@pytest.mark.parametrize('fixture', ['thesis', 'terrain'])
def test_stance_feet_do_not_move_and_lie_on_the_surface(fixture, request):
    path, _, _, _, feet = request.getfixturevalue(fixture)
    both = feet.stance[1:] & feet.stance[:-1]
    dp = np.linalg.norm(feet.p[1:] - feet.p[:-1], axis=-1)
    assert np.max(dp[both]) == 0.0
    assert np.all(feet.v[feet.stance] == 0.0)
    assert np.all(feet.a[feet.stance] == 0.0)
    surf = path.params.surface
    on = np.abs(surf.value(feet.p[feet.stance])) / np.linalg.norm(surf.gradient(feet.p[feet.stance]), axis=-1)
    assert np.max(on) < 1e-12
    # swing feet are never below the surface (height field: z ≥ f(x, y))
    assert np.min(surf.value(feet.p)) > -1e-12


def test_swing_starts_and_ends_at_rest_on_the_surface(terrain):
    path, gait, sched, _, _ = terrain
    surf = path.params.surface
    for leg_events in sched.events:
        for e in leg_events[:: max(1, len(leg_events) // 5)]:
            s = np.array([e.s_a, e.s_b - 1e-12 * e.s_b])
            q = path.motion(np.array([20.0]))  # mid-run speed and acceleration, worst case
            f = feet_motion(sched, gait, s, np.full(2, q.s_d[0]), np.full(2, q.s_dd[0]))
            np.testing.assert_allclose(f.p[0, e.leg], e.p_a, atol=1e-15)
            np.testing.assert_allclose(f.p[1, e.leg], e.p_b, atol=1e-9)
            np.testing.assert_allclose(f.v[:, e.leg], 0.0, atol=1e-8)
            np.testing.assert_allclose(f.a[:, e.leg], 0.0, atol=1e-5)
            for p in (e.p_a, e.p_b):
                assert abs(surf.value(p)) / np.linalg.norm(surf.gradient(p)) < 1e-12


def test_swing_is_a_parabola_of_height_h_sw_tilted_by_beta():
    beta, h_sw = 0.3, 0.05
    _path, gait, sched, _, _ = _run(gait=GaitParams(beta=beta, h_sw=h_sw))
    e = sched.events[0][5]
    s_mid = _arc_at_progress(e, 0.5)
    f = feet_motion(sched, gait, np.array([s_mid]), np.zeros(1), np.zeros(1))
    off = f.p[0, e.leg] - 0.5 * (e.p_a + e.p_b)
    assert np.linalg.norm(off) == pytest.approx(h_sw, abs=1e-12)  # 4 h σ(1−σ) at σ = 1/2
    assert math.acos(off @ np.array([0.0, 0.0, 1.0]) / h_sw) == pytest.approx(beta, abs=1e-12)
    assert off @ (e.p_b - e.p_a) == pytest.approx(0.0, abs=1e-15)  # plane tilted about the chord


def _arc_at_progress(e, sigma):
    # invert the quintic 10u³ − 15u⁴ + 6u⁵ = sigma (monotone) by bisection
    lo, hi = 0.0, 1.0
    for _ in range(60):
        u = 0.5 * (lo + hi)
        lo, hi = (u, hi) if u**3 * (10 - 15 * u + 6 * u * u) < sigma else (lo, u)
    return e.s_a + 0.5 * (lo + hi) * (e.s_b - e.s_a)


def test_foot_velocities_and_accelerations_match_finite_differences():
    s = sinusoidal_terrain(0.02, 1.5)
    path, gait, sched, _, _ = _run(s, on_height_field(s, 'gamma', '0'), GaitParams(beta=0.2))
    rng = np.random.default_rng(5)
    t = np.sort(rng.uniform(1.0, 39.0, 400))
    d = 1e-5

    def at(tt):
        b = path.motion(tt)
        return feet_motion(sched, gait, b.s, b.s_d, b.s_dd)

    f, fp, fm = at(t), at(t + d), at(t - d)
    same = (fp.phase == fm.phase)  # skip samples straddling a phase change (the swing set changes)
    v_fd = (fp.p - fm.p) / (2 * d)
    a_fd = (fp.v - fm.v) / (2 * d)
    err_v = np.max(np.abs(v_fd - f.v)[same]) / np.max(np.abs(f.v))
    err_a = np.max(np.abs(a_fd - f.a)[same]) / np.max(np.abs(f.a))
    assert err_v < 1e-6
    assert err_a < 1e-6
    assert np.count_nonzero(~f.stance[same]) > 100  # the check covered many swing samples


def test_footholds_are_nominal_points_advanced_one_stride():
    _, gait, sched, _body, _ = _run()
    lam = sched.stride
    assert sched.n_steps * lam == pytest.approx(3.0, abs=1e-12)
    assert lam <= gait.stride
    for i in range(8):
        xs = np.array([e.p_b[0] for e in sched.events[i]])
        steps = np.diff(xs)
        s_target = xs - sched.initial[i][0]  # straight line on a plane: foot x = s + nominal x
        interior = steps[s_target[1:] < 3.0 - 1e-9]  # before the targets clip at the path end
        assert len(interior) >= sched.n_steps - 2
        np.testing.assert_allclose(interior, lam, atol=1e-12)
        np.testing.assert_allclose([e.p_b[1] for e in sched.events[i]], gait.footholds[i][1], atol=1e-12)
        np.testing.assert_allclose([e.p_b[2] for e in sched.events[i]], 0.0, atol=1e-15)


def test_custom_contact_table_two_legs_per_module():
    order = ((1, 4, 5, 8), (2, 3, 6, 7))
    gait = GaitParams(contact=wave_contact(order), min_stance_per_module=2, stride=0.08)
    _, _, sched, _, feet = _run(curve=circle(1.2), gait=gait, gamma_f=2.0)
    assert np.all(feet.stance.sum(axis=1) == 4)
    events = _lift_offs(feet.stance)
    assert sum(1 for _, leg in events if leg == 0) == sched.n_steps


@pytest.mark.parametrize(('kwargs', 'message'), [
    ({'contact': ((True,) * 4,) * 8}, 'leg 1 never swings'),
    ({'contact': wave_contact(((1, 2), (3, 4), (5, 6), (7, 8)))}, 'phase 0 keeps 2 feet of module 1 down'),
    ({'contact': wave_contact(((3, 5), (1, 7), (3, 6), (2, 8, 4)))}, 'leg 3 must swing in one contiguous run'),
    ({'contact': ((True, False),) * 7}, 'expected an 8 x P table'),
    ({'stride': 0.0}, 'stride: expected > 0'),
    ({'h_sw': -0.01}, 'h_sw: expected >= 0'),
    ({'beta': 2.0}, 'beta: expected'),
    ({'footholds': ((0.0, 0.0, 0.0),) * 7}, 'footholds: expected 8 x 3'),
])
def test_bad_gait_parameters_are_rejected(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        GaitParams(**kwargs)


def test_bad_leg_number_in_order():
    with pytest.raises(ParameterError, match=r'order\[1\]: leg numbers are 1..8, got 9'):
        wave_contact(((1,), (9,)))

"""The online planner against closed forms: arcs, turns on the spot, crabbing, the sphere's great
circle, the thesis' module-2 rule in steady state, finite differences of its own positions, the
command profile's limits, stopping with all feet down, determinism, and the IK / dynamics cores.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core.dynamics.walk_dynamics import walk_dynamics, walk_joints, walk_kinematics
from octopod_ros.core.model import build_model
from octopod_ros.core.params import default_params
from octopod_ros.core.planning.commands import BodyCommand, CommandLimits, VelocityProfile
from octopod_ros.core.planning.online import OnlineConfig, OnlinePlanner, plan_online
from octopod_ros.core.planning.plan import plan_walk

S = 1_000_000_000  # ns per second
LIM = CommandLimits()
L_S = default_params().L_s
H = default_params().body_height


def ramp_lag(v: float, a_max: float, j_max: float) -> float:
    """Distance lag / v of a jerk-limited rest-to-v ramp (symmetric S-curve: the duration halved) [s]."""
    T = v / a_max + a_max / j_max if v >= a_max**2 / j_max else 2.0 * math.sqrt(v / j_max)
    return 0.5 * T


@pytest.fixture(scope='module')
def arc():
    """20 s of (0.075 m/s, 0.1 rad/s) from rest, then a zero command: the issue's turning goal."""
    return plan_online(None, [BodyCommand(0, 0.075, 0.0, 0.1), BodyCommand(20 * S, 0.0, 0.0, 0.0)], 2401)


def test_constant_command_walks_the_closed_form_arc(arc):
    v, w = 0.075, 0.1
    R = v / w
    x1 = arc.x[:, 0]
    # phase-synchronised profile: the curvature is w/v from the first tick, so the whole path is the
    # arc of radius v/w about (0, R), at the profile's forward distance s (closed form in s)
    s = arc.s
    np.testing.assert_allclose(x1[:, 0], R * np.sin(s / R), atol=1e-10)
    np.testing.assert_allclose(x1[:, 1], R * (1.0 - np.cos(s / R)), atol=1e-10)
    np.testing.assert_allclose(x1[:, 2], H, atol=1e-12)
    heading = np.unwrap(np.arctan2(arc.R[:, 0, 1, 0], arc.R[:, 0, 0, 0]))
    np.testing.assert_allclose(heading, s / R, atol=1e-10)  # heading = tangent of the arc
    # and s itself: v (t − lag) once the ramp is over, the lag of the slower (vx) axis
    k = 20 * 100
    lag = max(ramp_lag(v, LIM.max_accel[0], LIM.max_jerk[0]), ramp_lag(w, LIM.max_accel[2], LIM.max_jerk[2]))
    assert s[k] == pytest.approx(v * (20.0 - lag), abs=1e-12)
    turned = heading[k]
    assert turned == pytest.approx(w * (20.0 - lag), abs=1e-10)
    assert abs(turned / 2.0 - 1.0) < 0.03  # the issue: 2.0 rad ± 3 % (1.9525: the 0.475 s ramp)


def test_module2_follows_the_walked_arc_by_the_sphere_curve_rule(arc):
    R = 0.75
    later = slice(700, 2000)  # once module 2 has left the straight trail it started on
    x2 = arc.x[later, 1]
    np.testing.assert_allclose(np.hypot(x2[:, 0], x2[:, 1] - R), R, atol=1e-9)  # on the walked circle
    np.testing.assert_allclose(np.linalg.norm(x2 - arc.p_s[later], axis=-1), L_S, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(arc.x[:, 0] - arc.p_s, axis=-1), L_S, atol=1e-12)
    np.testing.assert_allclose(arc.beta[later], -2.0 * math.atan(L_S / R), atol=1e-9)  # chord geometry
    # module 2's x axis points at the joint
    ex2 = arc.R[later, 1, :, 0]
    np.testing.assert_allclose(ex2, (arc.p_s[later] - x2) / L_S, atol=1e-12)


def _fd(values, dt):
    return (values[2:] - values[:-2]) / (2.0 * dt)


def _omega_fd(R, dt):
    Rd = _fd(R, dt)
    W = Rd @ np.swapaxes(R[1:-1], -1, -2)
    return 0.5 * np.stack([W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0], W[..., 1, 0] - W[..., 0, 1]], -1)


@pytest.mark.parametrize('where', ['plane', 'sphere'])
def test_velocities_and_accelerations_are_the_derivatives_of_the_positions(where):
    cfg = OnlineConfig() if where == 'plane' else OnlineConfig(surface='sqrt(x**2 + y**2 + (z + 4)**2) - 4')
    cmds = [BodyCommand(0, 0.1, 0.02, 0.15), BodyCommand(3 * S, 0.05, -0.03, -0.2)]
    p = plan_online(cfg, cmds, 601)
    dt = 0.01
    # central differences of a piecewise-cubic motion (constant jerk j between the profile's
    # switches): error ≤ j dt²/6 for the first derivative (1e-5 with the levers of module 2); for
    # the second one the jerk's steps give Δj dt/4 at a few ticks, module 2's trail passage more
    np.testing.assert_allclose(p.v[1:-1], _fd(p.x, dt), atol=2e-5)
    np.testing.assert_allclose(p.omega[1:-1, 0], _omega_fd(p.R, dt)[:, 0], atol=2e-5)
    # module 2 turns faster where it passes a change of the trail's curvature (its third
    # derivative reaches a few rad/s³ there)
    np.testing.assert_allclose(p.omega[1:-1, 1], _omega_fd(p.R, dt)[:, 1], atol=1e-4)
    for name, d in (('a', _fd(p.v, dt) - p.a[1:-1]), ('alpha', _fd(p.omega, dt) - p.alpha[1:-1])):
        err = np.abs(d).reshape(d.shape[0], -1).max(axis=1)
        assert err.max() < 1.5e-2, name
        assert np.percentile(err, 95) < 1e-4 and np.median(err) < 1e-6, name
    assert np.all(p.feet_v[p.stance] == 0.0) and np.all(p.feet_a[p.stance] == 0.0)
    # swing feet, between the ticks: differences over ±10 µs of the gait's own positions
    planner = OnlinePlanner(cfg)
    for c in cmds:
        planner.submit(c)
    checked = 0
    for _ in range(150):
        sample = planner.step()
        swing = ~sample.stance
        if np.any(swing) and 0.2 < sample.progress[swing][0] < 0.8:
            lo, mid, hi = (planner.gait.sample(sample.t_ns + d) for d in (-10_000, 0, 10_000))
            np.testing.assert_allclose(mid.v[swing], (hi.p - lo.p)[swing] / 2e-5, rtol=1e-6, atol=1e-8)
            np.testing.assert_allclose(mid.a[swing], (hi.v - lo.v)[swing] / 2e-5, rtol=1e-5, atol=1e-6)
            checked += 1
    assert checked > 20


def test_a_pure_yaw_turns_on_the_spot_and_a_lateral_command_crabs():
    spin = plan_online(None, [BodyCommand(0, 0.0, 0.0, 0.2)], 1001)
    np.testing.assert_allclose(spin.x[:, 0], np.tile([0.0, 0.0, H], (spin.n, 1)), atol=1e-12)  # CG1 stays put
    heading = np.unwrap(np.arctan2(spin.R[:, 0, 1, 0], spin.R[:, 0, 0, 0]))
    assert heading[-1] == pytest.approx(0.2 * (10.0 - ramp_lag(0.2, LIM.max_accel[2], LIM.max_jerk[2])), abs=1e-9)
    np.testing.assert_array_equal(spin.beta, 0.0)  # no trail laid: module 2 turns with module 1
    assert spin.stance.sum(axis=1).min() == 6 and spin.phase.max() > 8  # it steps while it turns
    crab = plan_online(None, [BodyCommand(0, 0.0, 0.05, 0.0)], 1001)
    y = 0.05 * (10.0 - ramp_lag(0.05, LIM.max_accel[1], LIM.max_jerk[1]))
    np.testing.assert_allclose(crab.x[-1, 0], [0.0, y, H], atol=1e-12)
    np.testing.assert_allclose(crab.R[:, 0], np.tile(np.eye(3), (crab.n, 1, 1)), atol=1e-15)
    np.testing.assert_allclose(crab.x[:, 1, 0], -2.0 * L_S, atol=1e-12)  # module 2 crabs along
    assert crab.stance.sum(axis=1).min() == 6


def test_forward_on_the_sphere_walks_the_great_circle():
    rho = 4.0
    p = plan_online(OnlineConfig(surface=f'sqrt(x**2 + y**2 + (z + {rho})**2) - {rho}'),
                    [BodyCommand(0, 0.1, 0.0, 0.0)], 1001)
    angle = p.s / rho  # geodesic: arc length / radius
    expect = np.stack([(rho + H) * np.sin(angle), np.zeros_like(angle), (rho + H) * np.cos(angle) - rho], -1)
    np.testing.assert_allclose(p.x[:, 0], expect, atol=1e-8)
    # module 1's z axis is the sphere's normal, its x axis the great circle's tangent
    np.testing.assert_allclose(p.R[:, 0, :, 2], np.stack([np.sin(angle), 0 * angle, np.cos(angle)], -1), atol=1e-8)
    # module 2 shares module 1's tangent plane on curved ground (the documented departure): its CG
    # sits above its nominal height by the sag over 2 L_s
    sag = np.linalg.norm(p.x[-1, 1] - [0.0, 0.0, -rho]) - (rho + H)
    assert 0.0 < sag < (2 * L_S) ** 2 / (2 * rho) * 1.05


def test_a_zero_command_brings_it_to_rest_with_all_feet_down(arc):
    stop = 20 * 100
    assert arc.stance.sum(axis=1).min() == 6  # six feet down at every tick
    rest = np.flatnonzero(np.all(arc.twist[stop:] == 0.0, axis=1))[0] + stop
    down = np.flatnonzero(arc.stance[stop:].all(axis=1))[0] + stop
    step_time = 4 * 1.0  # the longest gait step: P phases of phase_max
    assert (rest - stop) * 0.01 < 2 * step_time and (down - stop) * 0.01 < 2 * step_time
    assert np.all(arc.stance[down:]) and np.all(arc.v[rest:] == 0.0) and np.all(arc.feet_v[down:] == 0.0)
    np.testing.assert_array_equal(arc.x[-1], arc.x[down])


def test_profile_respects_speed_acceleration_and_jerk_limits():
    @settings(max_examples=15, deadline=None)
    @given(st.lists(st.tuples(st.integers(0, 400), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-1, 1)),
                    min_size=1, max_size=6))
    def check(stream):
        prof = VelocityProfile(LIM)
        for k_ns, vx, vy, wz in sorted(stream):
            prof.set_target(k_ns * 10_000_000, np.clip([vx, vy, wz], -np.array(LIM.max_speed), LIM.max_speed))
        states = [prof.at(k * 10_000_000) for k in range(700)]
        v = np.array([s.v for s in states])
        a = np.array([s.a for s in states])
        assert np.all(np.abs(v) <= np.array(LIM.max_speed) + 1e-12)
        assert np.all(np.abs(a) <= np.array(LIM.max_accel) + 1e-12)
        jerk = np.diff(a, axis=0) / 0.01
        assert np.all(np.abs(jerk) <= np.array(LIM.max_jerk) * (1 + 1e-9) + 1e-9)
        np.testing.assert_allclose(v[1:-1], _fd(np.array([s.p for s in states]), 0.01), atol=2e-5)  # j dt²/6

    check()


def test_bad_commands_are_clamped_or_refused_with_a_diagnostic_never_a_crash():
    cmds = [BodyCommand(0, 0.05, 0.0, 0.0), BodyCommand(10_000_000, float('nan'), 0.0, 0.0),
            BodyCommand(20_000_000, 1e6, 0.0, -math.inf), BodyCommand(30_000_000, 1e6, -5.0, 3.0)]
    p = plan_online(None, cmds, 101)
    texts = [d for _, d in p.diagnostics]
    assert any('refused: vx=nan is not a finite number' in d for d in texts)
    assert any('refused: wz=-inf is not a finite number' in d for d in texts)
    assert any('clamped: vx=1e+06 to 0.15 (max_speed 0.15); vy=-5 to -0.1 (max_speed 0.1); wz=3 to 0.3' in d
               for d in texts)
    np.testing.assert_array_equal(p.target[2], [0.05, 0.0, 0.0])  # a refused command keeps the target
    # the clamped (0.15, -0.1, 0.3) then scaled down to what the gait can step
    assert any('scaled by' in d and 'the gait steps up to' in d for d in texts)
    np.testing.assert_allclose(p.target[-1] / np.linalg.norm(p.target[-1]), np.array([0.15, -0.1, 0.3]) / 0.35,
                               atol=1e-12)
    assert np.all(np.isfinite(p.x)) and np.all(np.abs(p.twist) <= np.array(LIM.max_speed))
    with pytest.raises(ParameterError, match='max_accel: expected three finite numbers > 0'):
        CommandLimits(max_accel=(0.1, 0.0, 0.1))
    with pytest.raises(ParameterError, match='n_ticks: expected an integer >= 1'):
        plan_online(None, [], 0)


def test_tick_k_depends_only_on_commands_stamped_up_to_t_k_and_reacts_at_the_next_tick():
    base = [BodyCommand(0, 0.1, 0.0, 0.0)]
    late = [*base, BodyCommand(1_503_000_000, 0.0, 0.0, 0.3)]  # between ticks 150 and 151
    a = plan_online(None, base, 200)
    b = plan_online(None, late, 200)
    for name in ('x', 'v', 'a', 'R', 'omega', 'alpha', 'feet_p', 'stance'):
        np.testing.assert_array_equal(getattr(a, name)[:151], getattr(b, name)[:151])  # ticks ≤ 150: identical
    assert b.alpha[151, 0, 2] > 0.0 and a.alpha[151, 0, 2] == 0.0  # tick 151 already turns
    again = plan_online(None, late, 200)
    for name in ('x', 'v', 'a', 'R', 'omega', 'alpha', 'feet_p', 'feet_v', 'feet_a', 'beta'):
        np.testing.assert_array_equal(getattr(b, name), getattr(again, name))  # bit for bit
    # a command that arrives after its tick was planned takes effect at the last planned tick
    planner = OnlinePlanner()
    for _ in range(10):
        planner.step()
    assert planner.submit(BodyCommand(20_000_000, 0.1, 0.0, 0.0)) == 90_000_000
    assert 'arrived late: takes effect at 90000000 ns' in planner.step().diagnostics[0]


def _slice(plan, sl):
    return SimpleNamespace(**{name: getattr(plan, name)[sl] for name in
                              ('x', 'v', 'a', 'R', 'omega', 'alpha', 'feet_p', 'feet_v', 'feet_a', 'stance', 't')})


@pytest.mark.parametrize('name', ['arc', 'spin', 'crab', 'back', 'sphere'])
def test_every_online_sample_feeds_the_ik_and_the_feet_stay_reachable(arc, name):
    P = default_params()
    plans = {
        'spin': lambda: plan_online(None, [BodyCommand(0, 0.0, 0.0, 0.3)], 1201),
        'crab': lambda: plan_online(None, [BodyCommand(0, 0.02, 0.1, 0.0)], 1201),
        'back': lambda: plan_online(None, [BodyCommand(0, 0.1, 0.0, 0.2), BodyCommand(4 * S, -0.15, 0.0, -0.3)], 1201),
        'sphere': lambda: plan_online(OnlineConfig(surface='sqrt(x**2 + y**2 + (z + 4)**2) - 4'),
                                      [BodyCommand(0, 0.075, 0.0, 0.1)], 1201),
    }
    plan = arc if name == 'arc' else plans[name]()
    ik, rates = walk_joints(P, plan)  # raises UnreachableError / BranchJumpError otherwise
    assert np.min(ik.margin) > 0.0
    assert np.all(np.isfinite(rates.theta_ddot))
    assert np.all(plan.stance.sum(axis=1) >= 6)
    swing = ~plan.stance
    thesis = plan_walk()  # no swing asks more than the thesis walk's swings do
    limit = np.max(np.linalg.norm(thesis.feet_a[~thesis.stance], axis=-1))
    assert np.max(np.linalg.norm(plan.feet_a[swing], axis=-1)) < limit


def test_online_samples_feed_the_dynamics_core(arc):
    model = build_model(default_params())
    plan = _slice(arc, slice(0, 2400, 40))
    kin = walk_kinematics(model, plan)
    sol = walk_dynamics(model, plan, static=False, body_kin=kin)
    assert np.all(np.isfinite(sol.tau)) and np.max(sol.residual) < 1e-6
    # global balance, independent of the 309 x 342 system: Σ F07 = Σ m (a_G − g) over the 42 bodies
    a_G = np.concatenate([kin.a_Gm, kin.a_G.reshape(kin.a_G.shape[0], 40, 3)], axis=1)
    g = np.array([0.0, 0.0, -default_params().g])
    np.testing.assert_allclose(np.sum(sol.F07, axis=1), np.einsum('b,nbk->nk', model.m, a_G - g), atol=1e-6)


def test_a_teleop_pad_that_stops_sending_stops_the_robot_after_the_timeout():
    pad = [BodyCommand(k * 100_000_000, 0.075, 0.0, 0.0) for k in range(21)]  # 10 Hz for 2 s, then silence
    p = plan_online(OnlineConfig(command_timeout=0.5), pad, 501)
    due = 2_000_000_000 + 500_000_000
    assert [d for t, d in p.diagnostics if t == due] == [
        'no command for 500000000 ns after 2000000000 ns: target set to zero at 2500000000 ns (command_timeout)']
    k = due // 10_000_000
    np.testing.assert_array_equal(p.target[k - 1], [0.075, 0.0, 0.0])
    np.testing.assert_array_equal(p.target[k], [0.0, 0.0, 0.0])
    assert np.all(p.twist[-1] == 0.0) and np.all(p.stance[-1])
    held = plan_online(None, pad, 501)  # without a timeout the last command holds
    np.testing.assert_array_equal(held.twist[-1], [0.075, 0.0, 0.0])
    with pytest.raises(ParameterError, match='command_timeout: expected None or a finite number > 0 s'):
        OnlineConfig(command_timeout=0.0)


def test_a_walk_from_rest_begins_the_cycle_where_its_swings_are_shortest():
    from octopod_ros.core.planning.online_gait import OnlineGait, OnlineGaitParams, footholds_at
    from octopod_ros.core.planning.surface import plane
    params = OnlineGaitParams()
    x = np.array([[0.0, 0.0, H], [-2.0 * L_S, 0.0, H]])
    R = np.tile(np.eye(3), (2, 1, 1))
    nominal = footholds_at(np.asarray(params.gait.footholds), x, R, plane())
    table = np.asarray(params.gait.table)

    def first_swing(feet: np.ndarray) -> tuple[int, ...]:
        gait = OnlineGait(params, plane(), feet, 10_000_000)
        gait.update(0, True, 0.05, lambda _t: (x, R))  # the body held still: the targets are the nominal feet
        assert gait.swing is not None
        return gait.swing.legs

    natural = tuple(int(i) for i in np.flatnonzero(~table[:, 0]))
    assert first_swing(nominal) == natural  # every foot on its foothold: the table's first column
    # leg 4 stands 0.06 m off its foothold: more than the 3 Δ the last leg of a cycle waits for, so
    # the cycle begins with it (the swing it would make after waiting j phases: 0.06 + j Δ)
    behind = nominal.copy()
    behind[3, 1] -= 0.06
    legs = first_swing(behind)
    assert 3 in legs and legs != natural


def test_the_goals_commands_stay_within_reach_with_the_balanced_gait():
    # the crab after the turn in place: a foot the last steps left 1.5 Δ behind would wait three
    # phases more and leave leg 4's reach (theta19, eq. 2.26) without the start rule
    from octopod_ros.core.planning.online_gait import OnlineGaitParams
    from octopod_ros.core.planning.styles import gait_style
    script = [(0.0, 0.075, 0.0, 0.1), (20.0, 0.0, 0.0, 0.0), (24.0, 0.0, 0.0, 0.2), (29.0, 0.0, 0.0, 0.0),
              (32.0, 0.0, 0.05, 0.0), (37.0, 0.0, 0.0, 0.0)]
    cfg = OnlineConfig(gait=OnlineGaitParams(gait=gait_style('balanced').gait))
    plan = plan_online(cfg, [BodyCommand(round(t * S), vx, vy, wz) for t, vx, vy, wz in script], 4001)
    ik, _ = walk_joints(default_params(), plan)  # raises UnreachableError otherwise
    assert np.min(ik.margin) > 0.0
    assert np.all(plan.stance.sum(axis=1) >= 6)

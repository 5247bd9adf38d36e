"""Octopod IK/FK (Silva Rico (2009) §2.2): reference R1, round trips, closure, invariants, errors.

Reference values: docs/decisions/octopod-kinematics-reference-pose.md [D]; root choices:
docs/decisions/octopod-kinematics-roots.md, octopod-kinematics-spherical-angles.md.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from closed_chain_sim.core.errors import BranchJumpError, ShapeError, UnreachableError
from octopod_ros.core import (
    THETA2,
    THETA6,
    THETA9,
    THETA12,
    THETA15,
    THETA16,
    THETA17,
    THETA19,
    THETA21,
    ModuleState,
    Rx,
    Ry,
    Rz,
    default_params,
    fivebar_side,
    fk_fivebar,
    fk_foot,
    fk_foot_upper,
    foot_link_R,
    leg_ik,
    module_euler,
    module_R,
    module_state,
    wrap,
)
from octopod_ros.core.kinematics.ik import reach_margin

P = default_params()
P_MINUS = default_params(theta6_mode=-1)

# Reference pose R1 (docs/decisions/octopod-kinematics-reference-pose.md [D]): module poses and feet.
R1_X = np.array([[0.0, 0.0, 0.20], [-0.44, 0.0, 0.20]])
R1_FEET = np.array([
    [0.06, 0.37, 0], [0.06, -0.37, 0], [-0.12, 0.28, 0], [-0.12, -0.28, 0],
    [-0.26, 0.28, 0], [-0.26, -0.28, 0], [-0.44, 0.37, 0], [-0.44, -0.37, 0]], dtype=float)
# fmt: off
# leg: θ2, θ19, θ21, θ16, θ15, θ17 (docs/decisions/octopod-kinematics-reference-pose.md [D])
_R1_CHAIN = np.array([
    [+1.498780, -0.219922, +1.738084, -1.518162, 0, -1.498780],
    [-1.498780, -0.219922, +1.738084, -1.518162, 0, +1.498780],
    [+1.468693, +0.340040, +1.111576, -1.451616, 0, -1.468693],
    [-1.468693, +0.340040, +1.111576, -1.451616, 0, +1.468693],
    [+1.528495, +0.337047, +1.127751, -1.464798, 0, -1.528495],
    [-1.528495, +0.337047, +1.127751, -1.464798, 0, +1.528495],
    [+1.541052, -0.220347, +1.744795, -1.524448, 0, -1.541052],
    [-1.541052, -0.220347, +1.744795, -1.524448, 0, +1.541052],
])
# leg: θ6(+), θ9(+), θ12(+), θ6(−), θ9(−), θ12(−)   (theta6_mode = +1, then −1)
_R1_FIVE_BAR = np.array([
    [-1.623934, +1.335579, +1.806517, +0.024531, -1.335579, +2.829209],
    [-1.623934, +1.335579, +1.806517, +0.024531, -1.335579, +2.829209],
    [-1.673458, +2.164062, +0.961012, +0.902544, -2.164062, +2.713135],
    [-1.673458, +2.164062, +0.961012, +0.902544, -2.164062, +2.713135],
    [-1.654612, +2.141594, +0.977815, +0.888285, -2.141594, +2.718107],
    [-1.654612, +2.141594, +0.977815, +0.888285, -2.141594, +2.718107],
    [-1.614457, +1.325663, +1.813242, +0.020966, -1.325663, +2.829145],
    [-1.614457, +1.325663, +1.813242, +0.020966, -1.325663, +2.829145],
])
# fmt: on
R1_TABLE = np.hstack([_R1_CHAIN, _R1_FIVE_BAR])
LOWER = [THETA2, THETA19, THETA21]


def r1_state() -> ModuleState:
    return module_state(R1_X, np.zeros((2, 3)))


def random_config(rng: np.random.Generator, n: int, *, tilt: float = 0.15, p=P):
    """Random module poses and lower-chain angles in the default branches, with FK feet.

    Returns (module_states, theta_lower (n, 8, 3), feet (n, 8, 3)). Legs that are not assemblable
    with margin (|C7| > √(A7² + B7²) in eq. 2.43 for ~30 % of lower-chain samples [D]), or lack positive reach (θ2 "+"),
    are redrawn until every leg qualifies; θ21 ∈ (0, π) gives the θ19 "+" root.
    """
    x_c = np.array([[0.0, 0.0, 0.20], [-0.44, 0.0, 0.20]]) + rng.uniform(-0.03, 0.03, (n, 2, 3))
    euler = rng.uniform(-tilt, tilt, (n, 2, 3))
    ms = module_state(x_c, euler)
    side = np.array([1, -1] * 4, dtype=float)
    theta = np.zeros((n, 8, 9))
    todo = np.ones((n, 8), dtype=bool)
    g = p.geom
    for _ in range(60):
        k = int(todo.sum())
        if k == 0:
            break
        theta[..., THETA2][todo] = (side * np.pi / 2 + rng.uniform(-0.6, 0.6, (n, 8)))[todo]
        theta[..., THETA19][todo] = rng.uniform(-0.5, 0.8, k)
        theta[..., THETA21][todo] = rng.uniform(0.2, np.pi - 0.2, k)
        feet = fk_foot(p, ms, theta)
        q19, q21 = theta[..., THETA19], theta[..., THETA21]
        reach = g.d4 + g.d20 * np.cos(q19) + g.d14 * np.cos(q19 + q21)
        with np.errstate(invalid='ignore'):
            todo = ~(np.all(reach_margin(p, ms, feet) > 1e-6, axis=-1) & (reach > 0.02))
    assert not todo.any()
    return ms, theta[..., LOWER], feet


# ---------------------------------------------------------------------------- reference values
@pytest.mark.parametrize(('p', 'cols'), [(P, [6, 7, 8]), (P_MINUS, [9, 10, 11])])
def test_r1_reference_table(p, cols):
    ik = leg_ik(p, r1_state(), R1_FEET)
    want = R1_TABLE[:, [0, 1, 2, 3, 4, 5, *cols]]
    got = ik.theta[:, [THETA2, THETA19, THETA21, THETA16, THETA15, THETA17, THETA6, THETA9, THETA12]]
    np.testing.assert_allclose(got, want, atol=1e-6)  # printed to 6 places


def test_r1_batch_equals_single_sample():
    ms = r1_state()
    msN = ModuleState(x_c=np.repeat(ms.x_c[None], 3, 0), R=np.repeat(ms.R[None], 3, 0))
    one = leg_ik(P, ms, R1_FEET)
    many = leg_ik(P, msN, np.repeat(R1_FEET[None], 3, 0))
    assert many.theta.shape == (3, 8, 9)
    np.testing.assert_array_equal(many.theta[1], one.theta)


# ---------------------------------------------------------------------------- round trips
@pytest.mark.parametrize('p', [P, P_MINUS], ids=['mode+', 'mode-'])
def test_ik_fk_round_trip(p):
    rng = np.random.default_rng(7)
    ms, lower, feet = random_config(rng, 2000)  # 16 000 legs
    ik = leg_ik(p, ms, feet)
    np.testing.assert_allclose(wrap(ik.theta[..., LOWER] - lower), 0.0, atol=1e-12)
    np.testing.assert_allclose(fk_foot(p, ms, ik.theta), feet, atol=1e-12)
    np.testing.assert_allclose(fk_foot_upper(p, ms, ik.theta), feet, atol=1e-12)
    # Loop closure θ6 + θ9 + θ12 ≡ θ19 + θ21 (rotation part of loop 2, thesis eq. 2.39a [D]).
    t = ik.theta
    closure = wrap(t[..., THETA6] + t[..., THETA9] + t[..., THETA12] - t[..., THETA19] - t[..., THETA21])
    np.testing.assert_allclose(closure, 0.0, atol=1e-12)
    # R_12ᵀ = Rx(θ15) Ry(θ16) Rz(θ17), R_12 = R_cj Rz(θ2) Ry(θ19 + θ21) (eqs. 2.8–2.18 [D]).
    sph = Rx(t[..., THETA15]) @ Ry(t[..., THETA16]) @ Rz(t[..., THETA17])
    np.testing.assert_allclose(sph, np.swapaxes(ik.R_12, -1, -2), atol=1e-12)
    np.testing.assert_allclose(foot_link_R(ms, t), ik.R_12, atol=1e-14)
    assert np.all(np.cos(t[..., THETA16]) >= 0.0)  # thesis policy cθ16 ≥ 0
    # Five-bar FK from the actuated angles reproduces the passive ones.
    fb = fk_fivebar(p, t[..., THETA6], t[..., THETA19], fivebar_side(p, t))
    np.testing.assert_allclose(wrap(fb.theta21 - t[..., THETA21]), 0.0, atol=1e-11)
    np.testing.assert_allclose(wrap(fb.theta9 - t[..., THETA9]), 0.0, atol=1e-11)
    np.testing.assert_allclose(wrap(fb.theta12 - t[..., THETA12]), 0.0, atol=1e-11)


def test_theta6_modes_are_the_two_assembly_modes():
    """"+" mode ⇔ J12_x J9_z − J12_z J9_x > 0 about J6 in the leg plane (docs/decisions/octopod-kinematics-roots.md
    [D])."""
    rng = np.random.default_rng(11)
    ms, _, feet = random_config(rng, 1500)
    for p, sign in ((P, 1.0), (P_MINUS, -1.0)):
        t = leg_ik(p, ms, feet).theta
        g = p.geom
        j9 = g.d7[:, None] * np.stack([np.cos(t[..., THETA6]), -np.sin(t[..., THETA6])], -1)
        sig = t[..., THETA19] + t[..., THETA21]
        j21 = np.stack([g.d20 * np.cos(t[..., THETA19]), -g.d18 - g.d20 * np.sin(t[..., THETA19])], -1)
        j12 = j21 - g.d13[:, None] * np.stack([np.cos(sig), -np.sin(sig)], -1)
        cross = j12[..., 0] * j9[..., 1] - j12[..., 1] * j9[..., 0]
        assert np.all(sign * cross > 0)
        # |J12 − J9| = d10: the coupler closes.
        np.testing.assert_allclose(np.linalg.norm(j12 - j9, axis=-1), np.broadcast_to(g.d10, cross.shape),
                                   atol=1e-12)


def test_module_euler_inverts_module_R():
    rng = np.random.default_rng(3)
    e = rng.uniform([-np.pi, -1.5, -np.pi], [np.pi, 1.5, np.pi], (500, 3))
    np.testing.assert_allclose(module_euler(module_R(e[:, 0], e[:, 1], e[:, 2])), e, atol=1e-12)
    np.testing.assert_allclose(module_R(0.3, -0.2, 0.5), Rx(0.3) @ Ry(-0.2) @ Rz(0.5), atol=1e-15)


# ---------------------------------------------------------------------------- flat plane
def test_flat_plane_invariants():
    """Level modules, feet on the plane z = 0: θ15 ≡ 0, θ16 = −(θ19+θ21), θ17 = −θ2 [D] (thesis Figs. 2.20–2.22)."""
    rng = np.random.default_rng(5)
    n = 400
    x_c = np.array([[0.0, 0.0, 0.20], [-0.44, 0.0, 0.20]]) + np.concatenate(
        [rng.uniform(-0.02, 0.02, (n, 2, 2)), np.zeros((n, 2, 1))], -1)
    ms = module_state(x_c, np.zeros((n, 2, 3)))
    feet = R1_FEET + np.concatenate([rng.uniform(-0.02, 0.02, (n, 8, 2)), np.zeros((n, 8, 1))], -1)
    t = leg_ik(P, ms, feet).theta
    sig = t[..., THETA19] + t[..., THETA21]
    low = np.abs(sig) < np.pi / 2  # foot link less than vertical
    assert 0 < low.sum() < low.size  # both sides of the gimbal lock occur
    # |σ| < π/2: θ15 = 0, θ16 = −σ, θ17 = −θ2; beyond it the cθ16 ≥ 0 branch gives θ15 = π,
    # θ16 = σ − π, θ17 = π − θ2 (the thesis' "jumps", §2.2.4, Fig. 2.20;
    # docs/decisions/octopod-kinematics-spherical-angles.md).
    np.testing.assert_allclose(np.where(low, t[..., THETA15], np.abs(t[..., THETA15]) - np.pi), 0.0, atol=1e-15)
    np.testing.assert_allclose(t[..., THETA16], np.where(low, -sig, sig - np.pi), atol=1e-12)
    np.testing.assert_allclose(wrap(t[..., THETA17] + t[..., THETA2] - np.where(low, 0.0, np.pi)), 0.0,
                               atol=1e-12)


# ---------------------------------------------------------------------------- continuity
def test_trajectory_unwraps_through_pi():
    """Module yaw turning past π: θ2 crosses ±π; with trajectory=True the series is continuous."""
    n = 200
    phi = np.linspace(0.0, 2.0 * np.pi, n)
    x_c = np.broadcast_to(R1_X, (n, 2, 3))
    euler = np.zeros((n, 2, 3))
    euler[:, :, 2] = phi[:, None]
    ms = module_state(x_c, euler)
    # Feet fixed in the module frames (relative to the module CG), so the legs keep their shape.
    rel = R1_FEET - R1_X[[0, 0, 0, 0, 1, 1, 1, 1]]
    feet = x_c[:, [0, 0, 0, 0, 1, 1, 1, 1]] + np.einsum('nkij,kj->nki', ms.R[:, [0, 0, 0, 0, 1, 1, 1, 1]], rel)
    wrapped = leg_ik(P, ms, feet).theta
    assert np.max(np.abs(np.diff(wrapped[..., THETA17], axis=0))) > np.pi  # it does wrap
    t = leg_ik(P, ms, feet, trajectory=True).theta
    assert np.max(np.abs(np.diff(t, axis=0))) < 0.1
    np.testing.assert_allclose(wrap(t - wrapped), 0.0, atol=1e-12)


def _gimbal_crossing(n: int = 101):
    """Leg 1 foot moving inward under a level module so that θ19 + θ21 crosses π/2 (θ16 = −90°)."""
    ms1 = r1_state()
    feet = np.repeat(R1_FEET[None], n, 0)
    feet[:, 0, 1] = np.linspace(0.37, 0.25, n)
    ms = ModuleState(x_c=np.repeat(ms1.x_c[None], n, 0), R=np.repeat(ms1.R[None], n, 0))
    return ms, feet


def test_theta16_policies_at_gimbal_lock():
    ms, feet = _gimbal_crossing()
    thesis = leg_ik(P, ms, feet, trajectory=True)
    t = thesis.theta[:, 0]
    sig = t[:, THETA19] + t[:, THETA21]
    assert sig.min() < np.pi / 2 < sig.max()
    assert np.all(np.cos(t[:, THETA16]) >= 0)
    assert np.max(np.abs(np.diff(t[:, THETA15]))) > 3.0  # the thesis' jump of θ15 (Fig. 2.21)
    cont = leg_ik(default_params(theta16_policy='continuous'), ms, feet, trajectory=True)
    tc = cont.theta[:, 0]
    assert np.max(np.abs(np.diff(tc[:, [THETA15, THETA16, THETA17]], axis=0))) < 0.05
    assert set(np.unique(cont.c16_sign[:, 0])) == {-1.0, 1.0}
    # Both represent the same rotation R_12ᵀ.
    np.testing.assert_allclose(Rx(tc[:, THETA15]) @ Ry(tc[:, THETA16]) @ Rz(tc[:, THETA17]),
                               np.swapaxes(cont.R_12[:, 0], -1, -2), atol=1e-12)


def test_switching_assembly_mode_midway_raises():
    previous = leg_ik(P_MINUS, r1_state(), R1_FEET).theta
    with pytest.raises(BranchJumpError, match=r'leg 1 theta6: sample 0 lies closer to the other root'):
        leg_ik(P, r1_state(), R1_FEET, previous=previous)
    same = leg_ik(P, r1_state(), R1_FEET, previous=leg_ik(P, r1_state(), R1_FEET).theta)
    np.testing.assert_allclose(same.theta, leg_ik(P, r1_state(), R1_FEET).theta, atol=1e-15)


def test_previous_unwraps_next_to_it():
    ik = leg_ik(P, r1_state(), R1_FEET)
    prev = ik.theta + 2.0 * np.pi * np.array([1, -1] * 4)[:, None]
    np.testing.assert_allclose(leg_ik(P, r1_state(), R1_FEET, previous=prev).theta, prev, atol=1e-12)


# ---------------------------------------------------------------------------- errors
def test_unreachable_foot_names_leg_angle_and_bound():
    feet = R1_FEET.copy()
    feet[2] = [-0.12, 0.90, 0.0]  # leg 3 far outside its reach
    with pytest.raises(UnreachableError, match=r'leg 3 theta19 \(eq\. 2\.26\).*distance from joint 19') as err:
        leg_ik(P, r1_state(), feet)
    assert err.value.index == (2,)
    assert abs(err.value.ratio) > 1


def test_unreachable_theta2_in_batch_names_sample():
    ms = r1_state()
    feet = np.repeat(R1_FEET[None], 4, 0)
    feet[3, 5] = [-0.44 + 0.155 + 0.001, -0.115, 0.0]  # leg 6 foot next to its own hip axis
    msN = ModuleState(x_c=np.repeat(ms.x_c[None], 4, 0), R=np.repeat(ms.R[None], 4, 0))
    with pytest.raises(UnreachableError, match=r'leg 6 theta2 \(eq\. 2\.21\) sample \(3,\).*lateral offset'):
        leg_ik(P, msN, feet)


def test_unassemblable_five_bar_is_reported():
    feet = R1_FEET.copy()
    feet[0] = [0.21, 0.37, -0.10]  # leg 1 foot far out and low: lower chain reaches, five-bar fails
    m = reach_margin(P, r1_state(), feet)
    assert m[0, 0] > 0 and m[0, 1] > 0 and m[0, 2] < 0
    with pytest.raises(UnreachableError, match=r'leg 1 theta6 \(eq\. 2\.43\).*five-bar cannot be assembled'):
        leg_ik(P, r1_state(), feet)


@pytest.mark.parametrize(('feet', 'match'), [
    (np.zeros((7, 3)), re.escape('feet: expected (..., 8, 3), got (7, 3)')),
    (np.zeros((8, 2)), re.escape('feet: expected (..., 8, 3), got (8, 2)')),
    (np.where(np.arange(24).reshape(8, 3) == 7, np.nan, R1_FEET), r'feet: non-finite value .*nan.* at index \(2, 1\)'),
    (np.repeat(R1_FEET[None], 2, 0), r'module_states: leading shape \(\) / \(\) does not match'),
])
def test_bad_feet(feet, match):
    with pytest.raises(ShapeError, match=match):
        leg_ik(P, r1_state(), feet)


def test_bad_module_states():
    ms = r1_state()
    with pytest.raises(ShapeError, match=r'module_states\.R: not a rotation matrix'):
        leg_ik(P, ModuleState(x_c=ms.x_c, R=ms.R * 1.1), R1_FEET)
    with pytest.raises(ShapeError, match=re.escape('module_states.x_c: expected (..., 2, 3), got (3,)')):
        leg_ik(P, ModuleState(x_c=np.zeros(3), R=ms.R), R1_FEET)
    with pytest.raises(ShapeError, match=r'module_states\.x_c: non-finite'):
        leg_ik(P, ModuleState(x_c=np.full((2, 3), np.nan), R=ms.R), R1_FEET)
    with pytest.raises(ShapeError, match=r'trajectory=True needs a leading time axis'):
        leg_ik(P, ms, R1_FEET, trajectory=True)
    with pytest.raises(ShapeError, match=re.escape('previous: expected (8, 9), got (8, 3)')):
        leg_ik(P, ms, R1_FEET, previous=np.zeros((8, 3)))


def test_fk_fivebar_unassemblable():
    th6 = np.full(8, -1.6)
    th19 = np.full(8, -0.22)
    th6[2], th19[2] = -np.pi / 2, np.pi / 2  # leg 3: upper arm up, lower arm down: J9–J21 > d10 + d13
    with pytest.raises(UnreachableError, match=r'leg 3 theta12 \(five-bar FK.*do not intersect'):
        fk_fivebar(P, th6, th19, 1.0)

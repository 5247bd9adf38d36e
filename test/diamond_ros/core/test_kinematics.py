"""Diamond kinematics (García Gálvez (2008) §3.3) against reference values, loop closure, FK, finite differences.

Reference values: docs/decisions/diamond-reference-values.md [D].
"""

from __future__ import annotations

import numpy as np
import pytest

from closed_chain_sim.core.errors import BranchJumpError, ShapeError, SingularityError, UnreachableError
from diamond_ros.core.kinematics import (
    check_configuration,
    forward_kinematics,
    ik_acceleration,
    ik_acceleration_thesis,
    ik_position,
    ik_velocity,
    ik_velocity_thesis,
    inverse_kinematics,
    joint_points,
    reach_slack,
    singularity_margins,
    unwrap_along_time,
)
from diamond_ros.core.params import APPENDIX_B, params_from_dict

P = APPENDIX_B


def _e(t):
    return np.stack((np.cos(t), np.sin(t)), -1)


def random_reachable(n, rng, margin=0.02):
    """Uniform points of the box [-0.35, 0.35] x [-0.41, 0.01] inside the workspace by > margin m."""
    out = np.empty((0, 2))
    while len(out) < n:
        q = np.column_stack((rng.uniform(-0.35, 0.35, 4 * n), rng.uniform(-0.41, 0.01, 4 * n)))
        sl, sr = reach_slack(P, q)
        out = np.vstack((out, q[(sl > margin) & (sr > margin)]))
    return out[:n]


def geometric_ik(p, q):
    """Independent law-of-cosines form of (T3.8)–(T3.24) (diamond mode, docs/decisions/diamond-assembly-branch.md),
    wrapped to (-pi, pi]."""
    x, y = q[..., 0], q[..., 1]
    uL, uR, v = x + p.x1 - p.x6, x - p.x1 + p.x6, y + p.y6 + p.yp
    dL, dR = np.hypot(uL, v), np.hypot(uR, v)
    phL, phR = np.arctan2(v, uL), np.arctan2(v, uR)
    aL = np.arccos((p.x2**2 + dL**2 - p.x3**2) / (2 * p.x2 * dL))
    bL = np.arccos((p.x3**2 + dL**2 - p.x2**2) / (2 * p.x3 * dL))
    aR = np.arccos((p.x4**2 + dR**2 - p.x5**2) / (2 * p.x4 * dR))
    bR = np.arccos((p.x5**2 + dR**2 - p.x4**2) / (2 * p.x5 * dR))
    th = np.stack((phL - aL, phL + bL, phR + aR, phR - bR), -1)
    return np.angle(np.exp(1j * th))


# --------------------------------------------------------------------------------------------
# reference values (docs/decisions/diamond-reference-values.md [D])
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(('q', 'theta_deg', 'atol'), [  # docs/decisions/diamond-reference-values.md [D]
    ((0.0, -0.25), (-176.7841, -55.0359, -3.2159, -124.9641), 1e-4),   # printed to 4 places
    ((0.1, -0.30), (-124.7589, -40.4437, -7.0562, -100.1648), 1e-4),
    ((-0.15, -0.20), (135.25, -98.97, -54.13, -164.91), 5e-3),          # printed to 2 places
    ((0.0, -0.35), (-135.09, -64.30, -44.91, -115.70), 5e-3),
])
def test_ik_matches_spec_reference(q, theta_deg, atol):
    ik = ik_position(P, np.array(q))
    np.testing.assert_allclose(np.degrees(ik.theta), theta_deg, atol=atol)
    # and to 1e-10 deg against the independent geometric form
    np.testing.assert_allclose(np.degrees(ik.theta), np.degrees(geometric_ik(P, np.array(q))), atol=1e-10)


@pytest.mark.parametrize(('q', 'N3', 'N5'), [  # docs/decisions/diamond-reference-values.md [D], printed to 5 places
    ((0.0, -0.25), [[5.52376, -7.89929], [4.62247, 0.25972]], [[5.52376, 7.89929], [4.62247, -0.25972]]),
    ((0.1, -0.30), [[6.26890, -5.34350], [2.25568, 3.25047]], [[1.44869, 8.07996], [3.91295, -0.48434]]),
])
def test_jacobians_match_spec_reference(q, N3, N5):
    ik = ik_position(P, np.array(q))
    np.testing.assert_allclose(ik.N3, N3, atol=6e-6)
    np.testing.assert_allclose(ik.N5, N5, atol=6e-6)
    np.testing.assert_allclose(ik.J24, [N3[0], N5[0]], atol=6e-6)  # J24 = [b2ᵀ; b4ᵀ] (T4.142)
    np.testing.assert_allclose(ik.N3 @ ik.J23, np.eye(2), atol=1e-12)
    np.testing.assert_allclose(ik.N5 @ ik.J45, np.eye(2), atol=1e-12)


def test_j24_reference_at_origin_line():
    ik = ik_position(P, np.array([0.0, -0.25]))
    # docs/decisions/diamond-reference-values.md [D]
    np.testing.assert_allclose(ik.J24, [[5.52376, -7.89929], [5.52376, 7.89929]], atol=6e-6)


# --------------------------------------------------------------------------------------------
# loop closure, branches, FK
# --------------------------------------------------------------------------------------------
def loop_residuals(p, q, theta):
    th2, th3, th4, th5 = (theta[..., k] for k in range(4))
    R6, R6p, Rp = np.array([p.x6, -p.y6]), np.array([-p.x6, -p.y6]), np.array([0.0, -p.yp])
    left = np.array([-p.x1, 0.0]) + p.x2 * _e(th2) + p.x3 * _e(th3) + R6 + Rp - q       # (T3.3)
    right = np.array([p.x1, 0.0]) + p.x4 * _e(th4) + p.x5 * _e(th5) + R6p + Rp - q      # (T3.14)
    return left, right


def test_loop_closure_at_1000_random_points():
    rng = np.random.default_rng(7)
    q = random_reachable(1000, rng, margin=0.0)
    ik = ik_position(P, q)
    left, right = loop_residuals(P, q, ik.theta)
    assert np.max(np.abs(left)) < 1e-12
    assert np.max(np.abs(right)) < 1e-12
    assert np.all(np.abs(ik.theta) <= np.pi)
    np.testing.assert_allclose(ik.theta, geometric_ik(P, q), atol=1e-9)


@pytest.mark.parametrize(('branch', 'closes'), [
    ((1, -1, -1, 1), True), ((-1, 1, 1, -1), True), ((1, -1, 1, -1), True), ((-1, 1, -1, 1), True),
    ((1, 1, -1, 1), False), ((1, -1, -1, -1), False),
])
def test_only_opposite_sign_pairs_close_the_loops(branch, closes):
    """docs/decisions/diamond-assembly-branch.md: patterns where θ2, θ3 (or θ4, θ5) carry the same sign do not close."""
    p = params_from_dict({'branch': branch})
    q = random_reachable(200, np.random.default_rng(7), margin=0.01)
    left, right = loop_residuals(p, q, ik_position(p, q).theta)
    worst = max(np.max(np.abs(left)), np.max(np.abs(right)))
    assert (worst < 1e-12) == closes, worst


def test_ik_fk_round_trip():
    rng = np.random.default_rng(7)
    q = random_reachable(1000, rng, margin=0.0)
    ik = ik_position(P, q)
    s53 = np.sin(ik.theta[:, 3] - ik.theta[:, 1])
    keep = s53 < -1e-3  # diamond-mode closure (docs/decisions/diamond-assembly-branch.md), away from type II
    assert keep.mean() > 0.95
    q_fk = forward_kinematics(P, ik.theta[keep, 0], ik.theta[keep, 2])
    np.testing.assert_allclose(q_fk, q[keep], atol=1e-12, rtol=0)
    # scalar call and the other closure
    q1 = forward_kinematics(P, ik.theta[0, 0], ik.theta[0, 2])
    assert q1.shape == (2,)
    q_other = forward_kinematics(P, ik.theta[keep, 0], ik.theta[keep, 2], assembly=+1)
    assert np.min(np.hypot(*(q_other - q[keep]).T)) > 1e-6


def test_fk_unreachable_names_distance():
    # with x5 = 0.4 m the circles (E_L, x3), (E_R − (2 x6, 0), x5) need 0.146 <= d <= 0.654 m;
    # θ2 = θ4 gives d = 2 x1 − 2 x6 = 0.0475 m
    p = params_from_dict({'x5': 0.4})
    with pytest.raises(UnreachableError, match=r'index \(1,\).*elbow distance 0\.0475 m outside \[0\.146, 0\.654\] m'):
        forward_kinematics(p, np.array([-2.0, -1.0]), np.array([-0.2, -1.0]))


# --------------------------------------------------------------------------------------------
# velocities, accelerations vs finite differences and the thesis V/H formulas
# --------------------------------------------------------------------------------------------
def test_velocity_and_acceleration_match_finite_differences():
    rng = np.random.default_rng(7)
    q0 = random_reachable(200, rng, margin=0.02)
    qd = rng.uniform(-0.5, 0.5, q0.shape)
    qdd = rng.uniform(-3.0, 3.0, q0.shape)
    jerk = rng.uniform(-5.0, 5.0, q0.shape)

    def path(t):  # a smooth path with q(0)=q0, q̇(0)=qd, q̈(0)=qdd
        return q0 + qd * t + 0.5 * qdd * t**2 + jerk * t**3 / 6.0

    h = 1e-4
    th = np.unwrap(np.stack([ik_position(P, path(k * h)).theta for k in (-2, -1, 0, 1, 2)]), axis=0)
    # central differences with one Richardson step (error O(h⁴))
    w1, w2 = (th[3] - th[1]) / (2 * h), (th[4] - th[0]) / (4 * h)
    a1, a2 = (th[3] - 2 * th[2] + th[1]) / h**2, (th[4] - 2 * th[2] + th[0]) / (4 * h**2)
    fd_omega, fd_alpha = (4 * w1 - w2) / 3, (4 * a1 - a2) / 3
    ik = ik_position(P, q0)
    omega = ik_velocity(P, ik, qd)
    alpha = ik_acceleration(P, ik, omega, qdd)
    scale_w = np.max(np.abs(omega), axis=-1, keepdims=True)
    scale_a = np.max(np.abs(alpha), axis=-1, keepdims=True)
    assert np.max(np.abs(fd_omega - omega) / scale_w) < 1e-6
    assert np.max(np.abs(fd_alpha - alpha) / scale_a) < 1e-6


def test_thesis_formulas_equal_matrix_forms():
    rng = np.random.default_rng(7)
    q = random_reachable(500, rng, margin=0.005)
    qd = rng.uniform(-1.0, 1.0, q.shape)
    qdd = rng.uniform(-5.0, 5.0, q.shape)
    ik = ik_position(P, q)
    omega = ik_velocity(P, ik, qd)
    alpha = ik_acceleration(P, ik, omega, qdd)
    np.testing.assert_allclose(ik_velocity_thesis(P, q, ik, qd), omega, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(ik_acceleration_thesis(P, q, ik, qd, qdd), alpha, rtol=1e-8, atol=1e-8)


def test_closed_form_rows_of_n3_n5():
    """Closed forms [D] of (T4.29), (T4.35)–(T4.36): b2 = e(θ3)/(x2 Δ_L), n3 = −e(θ2)/(x3 Δ_L), likewise right."""
    q = random_reachable(100, np.random.default_rng(7))
    ik = ik_position(P, q)
    t2, t3, t4, t5 = ik.theta.T
    dL, dR = np.sin(t3 - t2)[:, None], np.sin(t5 - t4)[:, None]
    np.testing.assert_allclose(ik.N3[:, 0], _e(t3) / (P.x2 * dL), rtol=1e-12)
    np.testing.assert_allclose(ik.N3[:, 1], -_e(t2) / (P.x3 * dL), rtol=1e-12)
    np.testing.assert_allclose(ik.N5[:, 0], _e(t5) / (P.x4 * dR), rtol=1e-12)
    np.testing.assert_allclose(ik.N5[:, 1], -_e(t4) / (P.x5 * dR), rtol=1e-12)


def test_inverse_kinematics_batch_shapes():
    q = np.array([[0.0, -0.25], [0.1, -0.3]])
    jt = inverse_kinematics(P, q, np.zeros((2, 2)), np.zeros((2, 2)), time_axis=False)
    with pytest.raises(BranchJumpError):  # default: axis 0 is time, these samples are far apart
        inverse_kinematics(P, q, np.zeros((2, 2)), np.zeros((2, 2)))
    assert jt.theta.shape == jt.omega.shape == jt.alpha.shape == (2, 4)
    single = inverse_kinematics(P, q[1], np.zeros(2), np.zeros(2))
    assert single.theta.shape == (4,)
    np.testing.assert_allclose(single.omega, 0.0)
    # static: α = 0 when q̇ = q̈ = 0
    np.testing.assert_allclose(single.alpha, 0.0, atol=1e-15)


# --------------------------------------------------------------------------------------------
# unwrapping, margins, errors
# --------------------------------------------------------------------------------------------
def test_unwrap_along_time_rejects_jumps():
    th = np.zeros((5, 4))
    th[3:, 1] = 1.0
    with pytest.raises(BranchJumpError, match=r'jumps by 1 rad > max_jump = 0\.5 rad between samples 2 and 3'):
        unwrap_along_time(th)
    th[3:, 1] = 2 * np.pi - 1e-3  # a 2π wrap is not a jump
    np.testing.assert_allclose(unwrap_along_time(th)[3:, 1], -1e-3, atol=1e-12)


def test_branch_switch_in_a_time_series_is_detected():
    q = np.array([[0.0, -0.25], [0.0, -0.2501]])
    a = ik_position(P, q[:1]).theta
    b = ik_position(params_from_dict({'branch': (-1, 1, 1, -1)}), q[1:]).theta
    with pytest.raises(BranchJumpError):
        unwrap_along_time(np.vstack((a, b)))


def test_singularity_margins_against_geometry():
    rng = np.random.default_rng(7)
    q = random_reachable(300, rng, margin=0.0)
    ik = ik_position(P, q)
    t1, t2 = singularity_margins(P, ik)
    # type I from the law of cosines: cos(θ3 − θ2) = (d² − x2² − x3²) / (2 x2 x3)
    uL, uR, v = q[:, 0] + P.x1 - P.x6, q[:, 0] - P.x1 + P.x6, q[:, 1] + P.y6 + P.yp
    cL = (uL**2 + v**2 - P.x2**2 - P.x3**2) / (2 * P.x2 * P.x3)
    cR = (uR**2 + v**2 - P.x4**2 - P.x5**2) / (2 * P.x4 * P.x5)
    np.testing.assert_allclose(t1, np.minimum(np.sqrt(1 - cL**2), np.sqrt(1 - cR**2)), atol=1e-7)
    # type II from the drawing points: (P3 − E_L) × (P5 − E_R) / (x3 x5)
    pts = joint_points(P, ik)
    a, b = pts['P3'] - pts['E_L'], pts['P5'] - pts['E_R']
    np.testing.assert_allclose(t2, np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]) / (P.x3 * P.x5), atol=1e-12)
    np.testing.assert_allclose(pts['tool'], q, atol=1e-12)
    np.testing.assert_allclose(pts['P5'] - pts['P3'], np.broadcast_to([2 * P.x6, 0.0], q.shape), atol=1e-12)


def test_check_configuration_raises_near_boundary():
    q = np.array([[0.0, -0.25], [0.3522, -0.035]])  # second point: d_L within 0.1 mm of 0.376 m
    ik = ik_position(P, q)
    t1, _ = singularity_margins(P, ik)
    assert t1[1] < P.singular_margin < t1[0]
    with pytest.raises(SingularityError,
                       match=r'unit: type I .* at sample \(1,\): \|sin\| = 0\.0\d+ < singular_margin = 0\.05'):
        check_configuration(P, ik, 'unit')
    m1, _m2 = check_configuration(P, ik_position(P, q[:1]))
    np.testing.assert_array_equal(m1, t1[:1])


@pytest.mark.parametrize(('q', 'pattern'), [
    ((0.5, 0.0), r'T3\.8 theta2: no real solution at index \(\).*point \(x, y\) = \(0\.5, 0\) m: '
                 r'd_L = 0\.524918 m outside \[0\.132, 0\.376\] m'),
    ((-0.36, -0.035), r'T3\.19 theta4.*point \(x, y\) = \(-0\.36, -0\.035\) m: d_R = 0\.38375 m outside'),
    ((0.0, -0.05), r'T3\.8 theta2.*d_L = 0\.0280\d+ m outside \[0\.132, 0\.376\] m'),  # inner hole
])
def test_unreachable_point_names_point_and_bound(q, pattern):
    with pytest.raises(UnreachableError, match=pattern):
        ik_position(P, np.array(q))


def test_unreachable_in_batch_names_index():
    q = np.array([[0.0, -0.25], [0.0, -0.25], [0.0, -0.42]])
    with pytest.raises(UnreachableError, match=r'index \(2,\).*\(0, -0\.42\)') as info:
        ik_position(P, q)
    assert info.value.index == (2,)
    assert abs(info.value.ratio) > 1


@pytest.mark.parametrize(('q', 'pattern'), [
    (np.array([0.0, np.nan]), r'q: non-finite value .*nan.* at index \(1,\)'),
    (np.array([0.0, -0.25, 0.1]), r'q: expected \(\.\.\., 2\), got \(3,\)'),
    (np.zeros((3, 4)), r'q: expected \(\.\.\., 2\), got \(3, 4\)'),
    ('a', r'q: cannot convert'),
])
def test_bad_input_gives_shape_error(q, pattern):
    with pytest.raises(ShapeError, match=pattern):
        ik_position(P, q)


def test_bad_velocity_shape():
    ik = ik_position(P, np.array([0.0, -0.25]))
    with pytest.raises(ShapeError, match=r'qd: expected'):
        ik_velocity(P, ik, np.zeros(3))
    with pytest.raises(ShapeError, match=r'omega: expected \(\.\.\., 4\)'):
        ik_acceleration(P, ik, np.zeros(2), np.zeros(2))


def test_core_imports_no_ros():
    """Style guide §1: core modules never import rclpy or rosbags."""
    import subprocess
    import sys

    code = ('import sys, diamond_ros.core, diamond_ros.core.simulate, diamond_ros.core.control; '
            'bad = [m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosbags")]; '
            'print(bad); sys.exit(1 if bad else 0)')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=False,
                         cwd=str(__import__('pathlib').Path(__file__).resolve().parents[3]))
    assert out.returncode == 0, out.stdout + out.stderr


def test_scalar_path_equals_batch_path():
    """ik_position on (2,) runs the batch code on one sample: the same values as inside a batch."""
    q = random_reachable(300, np.random.default_rng(7), margin=0.0)
    batch = ik_position(P, q)
    for k in range(len(q)):
        one = ik_position(P, q[k])
        for name, a, b in zip(batch._fields, one, batch, strict=True):
            np.testing.assert_allclose(a, b[k], rtol=1e-13, atol=1e-13, err_msg=name)
    # and the same error for an unreachable single point
    with pytest.raises(UnreachableError, match=r'T3\.19 theta4.*d_R'):
        ik_position(P, np.array([-0.36, -0.035]))

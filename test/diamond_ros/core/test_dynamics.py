"""Diamond dynamics (García Gálvez (2008) ch. 4): reference values, identities, options, errors.

Reference values: docs/decisions/diamond-reference-values.md [D]; model and corrections:
docs/decisions/diamond-dynamics-model.md.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from closed_chain_sim.core.errors import ShapeError, SingularityError, UnreachableError
from diamond_ros.core.dynamics import (
    actuated_jacobian,
    dynamics_terms,
    forward_dynamics,
    gravity,
    inverse_dynamics,
    kinetic_energy,
    lumped_inertia,
    mass_matrix,
    potential_energy,
    velocity_term,
)
from diamond_ros.core.dynamics_thesis import BODIES, inverse_dynamics_thesis, thesis_model, thesis_terms
from diamond_ros.core.kinematics import ik_position
from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.trajectory import semi_ellipse

P = APPENDIX_B
QD_REF, QDD_REF = np.array([0.2, -0.1]), np.array([1.0, 0.5])
PIVOT = dataclasses.replace(P, inertia_about='pivot')
OPTIONS = dataclasses.replace(P, inertia_about='pivot', payload_mass=0.2, F_e=(0.4, -0.9))


def _traj(name: str, direction: str = 'right_to_left', n: int = 301):
    plan = semi_ellipse(name, direction)
    return plan.sample(plan.time_grid(n))


def _random_q(rng: np.random.Generator, n: int) -> np.ndarray:
    """Reachable, well-conditioned tool points (a box around the T2 region)."""
    return np.stack([rng.uniform(-0.15, 0.15, n), rng.uniform(-0.34, -0.20, n)], -1)


# --------------------------------------------------------------------------------------------
# reference values, docs/decisions/diamond-reference-values.md [D] (printed to 6 significant decimals; K q̇ to 7)
# --------------------------------------------------------------------------------------------
REFERENCE = {
    (0.0, -0.25): {
        'D': [[0.326428, -0.014009], [-0.014009, 0.405082]], 'G': [-0.142374, 3.884828],
        'tau_static': [-0.258785, 0.233010], 'Kqd': [-0.0291397, -0.0237491], 'tau': [-0.242939, 0.269716]},
    (0.1, -0.30): {
        'D': [[0.279971, -0.041395], [-0.041395, 0.353029]], 'G': [-0.345466, 3.201818],
        'tau_static': [-0.127237, 0.312122], 'Kqd': [-0.0015587, -0.0261322], 'tau': [-0.094280, 0.347405]},
}


@pytest.mark.parametrize('q', list(REFERENCE))
def test_spec_reference_values(q):
    ref = REFERENCE[q]
    q = np.array(q)
    np.testing.assert_allclose(mass_matrix(P, q), ref['D'], rtol=0, atol=5e-7)
    np.testing.assert_allclose(gravity(P, q), ref['G'], rtol=0, atol=5e-7)
    np.testing.assert_allclose(inverse_dynamics(P, q, np.zeros(2), np.zeros(2)), ref['tau_static'], rtol=0, atol=5e-7)
    np.testing.assert_allclose(velocity_term(P, q, QD_REF), ref['Kqd'], rtol=0, atol=5e-8)
    np.testing.assert_allclose(inverse_dynamics(P, q, QD_REF, QDD_REF), ref['tau'], rtol=0, atol=5e-7)


def test_reference_values_in_one_batch_equal_single_calls():
    q = np.array(list(REFERENCE))
    batch = dynamics_terms(P, q, QD_REF, QDD_REF)
    for k in range(2):
        single = dynamics_terms(P, q[k], QD_REF, QDD_REF)
        for a, b in zip(batch, single, strict=True):
            np.testing.assert_allclose(a[k], b, rtol=1e-15, atol=1e-15)
    assert batch.D.shape == (2, 2, 2) and batch.tau.shape == (2, 2)
    assert single.D.shape == (2, 2) and single.tau.shape == (2,)


def test_static_signs_hanging_robot():
    """Sign check [D] (τ positive counter-clockwise, García Gálvez (2008) §4.5.4): at rest at (0, −0.25)
    the left motor pushes clockwise, the right counter-clockwise."""
    tau = inverse_dynamics(P, np.array([0.0, -0.25]), np.zeros(2), np.zeros(2))
    assert tau[0] < 0.0 < tau[1]


# --------------------------------------------------------------------------------------------
# structure: D SPD, thesis form = joint-space form, static torque
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize('p', [P, PIVOT, OPTIONS], ids=['cg', 'pivot', 'options'])
@pytest.mark.parametrize('name', ['T1', 'T2'])
def test_mass_matrix_symmetric_positive_definite(name, p):
    for direction in ('right_to_left', 'left_to_right'):
        D = mass_matrix(p, _traj(name, direction).q)
        np.testing.assert_allclose(D, np.swapaxes(D, -1, -2), rtol=1e-15, atol=0)
        assert np.linalg.eigvalsh(D).min() > 0.0


@pytest.mark.parametrize('p', [P, OPTIONS], ids=['appendix_b', 'options'])
@pytest.mark.parametrize('name', ['T1', 'T2'])
def test_thesis_structure_equals_joint_space_assembly(name, p):
    r = _traj(name)
    D, Kqd, G = thesis_model(p, r.q, r.qd)
    t = dynamics_terms(p, r.q, r.qd, r.qdd)
    for a, b in ((D, t.D), (Kqd, t.Kqd), (G, t.G)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * max(1.0, np.abs(b).max()))
    np.testing.assert_allclose(inverse_dynamics_thesis(p, r.q, r.qd, r.qdd), t.tau, rtol=0, atol=1e-12)


def test_thesis_terms_per_body_structure():
    """K̄ sums to ∂T/∂q ([D], (T4.109)–(T4.128)); the first K̄ terms vanish; body 6 is m6 I₂, G_6 = m6 g."""
    rng = np.random.default_rng(7)
    q, qd = _random_q(rng, 20), rng.normal(0, 0.3, (20, 2))
    t = thesis_terms(OPTIONS, q, qd)
    assert t.P_C.shape == (20, len(BODIES), 2, 2)
    i6 = BODIES.index(6)
    np.testing.assert_allclose(t.P_C[:, i6], OPTIONS.m6_total * np.eye(2)[None].repeat(20, 0), rtol=1e-15)
    np.testing.assert_allclose(t.G_thesis[:, i6], [[0.0, -OPTIONS.m6_total * OPTIONS.g]] * 20, rtol=1e-15)
    # Σ K̄_i q̇ = ½ q̇ᵀ ∂D/∂q q̇, central differences of D
    h = 1e-6
    dT = np.stack([0.5 * np.einsum('ni,nij,nj->n', qd,
                                   (mass_matrix(OPTIONS, q + h * e) - mass_matrix(OPTIONS, q - h * e)) / (2 * h), qd)
                   for e in np.eye(2)], -1)
    np.testing.assert_allclose(t.Kbar.sum(-2), dT, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize('p', [P, OPTIONS], ids=['appendix_b', 'options'])
def test_static_torque_is_J24_inverse_transpose_G(p):
    rng = np.random.default_rng(11)
    q = _random_q(rng, 50)
    J24 = actuated_jacobian(p, q)
    expected = np.linalg.solve(np.swapaxes(J24, -1, -2), (gravity(p, q) - np.asarray(p.F_e))[..., None])[..., 0]
    np.testing.assert_allclose(inverse_dynamics(p, q, np.zeros(2), np.zeros(2)), expected, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(J24, ik_position(p, q).J24, rtol=0, atol=0)


# --------------------------------------------------------------------------------------------
# identities: time reversal, Christoffel, energy rate, forward/inverse round trip
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize('name', ['T1', 'T2'])
def test_time_reversal_symmetry(name):
    """τ_LR(t) = τ_RL(T − t) [D] (symmetric quintic, no damping; thesis Figs. 5.9/5.10); exact up to rounding."""
    rl, lr = semi_ellipse(name, 'right_to_left'), semi_ellipse(name, 'left_to_right')
    t = rl.time_grid(201)
    tau_rl = inverse_dynamics(P, *rl.sample(rl.duration - t)[1:4])
    tau_lr = inverse_dynamics(P, *lr.sample(t)[1:4])
    np.testing.assert_allclose(tau_lr, tau_rl, rtol=0, atol=1e-12)


def test_velocity_term_matches_christoffel_finite_differences():
    """K q̇ = Σ_kl (∂D_jk/∂q_l − ½ ∂D_kl/∂q_j) q̇_k q̇_l, ∂D by central differences (h = 1e-6 m)."""
    rng = np.random.default_rng(3)
    q, qd = _random_q(rng, 40), rng.normal(0, 0.5, (40, 2))
    h = 1e-6
    # [n,j,k,l]
    dD = np.stack([(mass_matrix(P, q + h * e) - mass_matrix(P, q - h * e)) / (2 * h) for e in np.eye(2)], -1)
    christoffel = (np.einsum('njkl,nk,nl->nj', dD, qd, qd) - 0.5 * np.einsum('nklj,nk,nl->nj', dD, qd, qd))
    np.testing.assert_allclose(velocity_term(P, q, qd), christoffel, rtol=1e-7, atol=1e-9)


def test_gravity_is_gradient_of_potential():
    rng = np.random.default_rng(5)
    q, h = _random_q(rng, 40), 1e-6
    for p in (P, OPTIONS):
        fd = np.stack([(potential_energy(p, q + h * e) - potential_energy(p, q - h * e)) / (2 * h)
                       for e in np.eye(2)], -1)
        np.testing.assert_allclose(gravity(p, q), fd, rtol=1e-8, atol=1e-9)


@pytest.mark.parametrize('name', ['T1', 'T2'])
def test_energy_rate_equals_actuator_and_external_power(name):
    """d/dt (T + V) = q̇ᵀ (J24ᵀ τ + F_e) along the trajectory (central differences in time)."""
    p = OPTIONS
    plan = semi_ellipse(name)
    t = np.linspace(0.05, 2.95, 59)
    dt = 1e-5
    E = [kinetic_energy(p, r.q, r.qd) + potential_energy(p, r.q) for r in (plan.sample(t + dt), plan.sample(t - dt))]
    r = plan.sample(t)
    tau = inverse_dynamics(p, r.q, r.qd, r.qdd)
    power = np.einsum('ni,ni->n', r.qd, np.einsum('nji,nj->ni', actuated_jacobian(p, r.q), tau) + np.asarray(p.F_e))
    np.testing.assert_allclose((E[0] - E[1]) / (2 * dt), power, rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize('p', [P, OPTIONS], ids=['appendix_b', 'options'])
def test_inverse_forward_round_trip(p):
    rng = np.random.default_rng(13)
    q, qd, qdd = _random_q(rng, 100), rng.normal(0, 0.5, (100, 2)), rng.normal(0, 3.0, (100, 2))
    tau = inverse_dynamics(p, q, qd, qdd)
    np.testing.assert_allclose(forward_dynamics(p, q, qd, tau), qdd, rtol=1e-11, atol=1e-11)
    F = rng.normal(0, 1.0, (100, 2))
    tau_F = inverse_dynamics(p, q, qd, qdd, F_e=F)
    np.testing.assert_allclose(forward_dynamics(p, q, qd, tau_F, F_e=F), qdd, rtol=1e-11, atol=1e-11)


def test_forward_simulation_conserves_energy_with_constant_torque():
    """Energy balance [D]: T + V − τ0ᵀ(θ24 − θ24(0)) is conserved (DOP853, rtol 1e-10, 0.5 s)."""
    tau0 = inverse_dynamics(P, np.array([0.0, -0.25]), np.zeros(2), np.zeros(2))
    q0 = np.array([0.01, -0.255])

    def rhs(_t, s):
        return np.concatenate([s[2:], forward_dynamics(P, s[:2], s[2:], tau0)])

    sol = solve_ivp(rhs, (0.0, 0.5), np.concatenate([q0, np.zeros(2)]), method='DOP853', rtol=1e-10,
                    atol=1e-12, dense_output=True)
    s = sol.sol(np.linspace(0.0, 0.5, 51)).T
    th = ik_position(P, s[:, :2]).theta[:, [0, 2]]
    dth = np.angle(np.exp(1j * (th - th[0])))
    H = kinetic_energy(P, s[:, :2], s[:, 2:]) + potential_energy(P, s[:, :2]) - dth @ tau0
    assert np.ptp(s[:, 1]) > 1e-3  # it really moves
    assert np.abs(H - H[0]).max() < 1e-9


# --------------------------------------------------------------------------------------------
# options: F_e, payload, inertia_about
# --------------------------------------------------------------------------------------------
def test_external_force_enters_through_J24_inverse_transpose():
    r = _traj('T2', n=51)
    F = np.array([1.5, -2.0])
    dtau = inverse_dynamics(P, r.q, r.qd, r.qdd, F_e=F) - inverse_dynamics(P, r.q, r.qd, r.qdd)
    J24T = np.swapaxes(actuated_jacobian(P, r.q), -1, -2)
    np.testing.assert_allclose(dtau, -np.linalg.solve(J24T, np.broadcast_to(F, (51, 2))[..., None])[..., 0],
                               rtol=1e-12, atol=1e-14)
    pF = dataclasses.replace(P, F_e=tuple(F))
    np.testing.assert_allclose(inverse_dynamics(pF, r.q, r.qd, r.qdd), inverse_dynamics(P, r.q, r.qd, r.qdd, F_e=F),
                               rtol=0, atol=0)


def test_payload_at_rest_is_static_weight_through_J24():
    m_p = 0.3
    pp = dataclasses.replace(P, payload_mass=m_p)
    q = _random_q(np.random.default_rng(17), 30)
    z = np.zeros(2)
    dtau = inverse_dynamics(pp, q, z, z) - inverse_dynamics(P, q, z, z)
    J24T = np.swapaxes(actuated_jacobian(P, q), -1, -2)
    weight = np.broadcast_to([0.0, m_p * P.g], (30, 2))
    np.testing.assert_allclose(dtau, np.linalg.solve(J24T, weight[..., None])[..., 0], rtol=1e-12, atol=1e-14)
    # moving: the payload translates with the end effector, so D gains m_p I₂ and K q̇ is unchanged
    np.testing.assert_allclose(mass_matrix(pp, q) - mass_matrix(P, q), np.broadcast_to(m_p * np.eye(2), (30, 2, 2)),
                               atol=1e-14)
    qd = np.random.default_rng(1).normal(0, 0.4, (30, 2))
    np.testing.assert_allclose(velocity_term(pp, q, qd), velocity_term(P, q, qd), rtol=0, atol=1e-15)


def test_inertia_about_pivot_differs_and_stays_spd():
    """'pivot': I_G = I_tab − m x'_G² (docs/decisions/diamond-inertia-about.md); D_cg − D_pivot = Σ m x'_G² n nᵀ is PSD
    and nonzero."""
    r = _traj('T2', n=101)
    D_cg, D_pv = mass_matrix(P, r.q), mass_matrix(PIVOT, r.q)
    assert np.linalg.eigvalsh(D_pv).min() > 0.0
    assert np.linalg.eigvalsh(D_cg - D_pv).min() > -1e-15
    assert np.abs(D_cg - D_pv).max() > 1e-3
    ik = ik_position(P, r.q)
    b2, n3, b4, n5 = ik.N3[:, 0], ik.N3[:, 1], ik.N5[:, 0], ik.N5[:, 1]
    o = lambda a: a[:, :, None] * a[:, None, :]  # noqa: E731
    dI = ((P.m2 + P.m9) * P.x2g**2 * o(b2) + (P.m3 + P.m7) * P.x3g**2 * o(n3)
          + P.m4 * P.x4g**2 * o(b4) + P.m5 * P.x5g**2 * o(n5))
    np.testing.assert_allclose(D_cg - D_pv, dI, rtol=1e-12, atol=1e-15)
    assert lumped_inertia(PIVOT).mu22 < lumped_inertia(P).mu22
    assert np.abs(inverse_dynamics(PIVOT, r.q, r.qd, r.qdd) - inverse_dynamics(P, r.q, r.qd, r.qdd)).max() > 1e-4


# --------------------------------------------------------------------------------------------
# errors: specific types and messages, never NaN
# --------------------------------------------------------------------------------------------
def test_shape_errors_name_the_argument():
    with pytest.raises(ShapeError, match=r'q: expected \(\.\.\., 2\), got \(3,\)'):
        mass_matrix(P, np.zeros(3))
    with pytest.raises(ShapeError, match=r'qdd: expected \(\.\.\., 2\), got \(2, 3\)'):
        inverse_dynamics(P, np.array([0.0, -0.25]), np.zeros(2), np.zeros((2, 3)))
    with pytest.raises(ShapeError, match=r'qd: non-finite'):
        velocity_term(P, np.array([0.0, -0.25]), np.array([np.nan, 0.0]))
    with pytest.raises(ShapeError, match=r'cannot broadcast'):
        inverse_dynamics(P, np.zeros((3, 2)) + np.array([0, -0.25]), np.zeros((4, 2)), np.zeros(2))
    with pytest.raises(ShapeError, match=r'F_e: expected'):
        inverse_dynamics(P, np.array([0.0, -0.25]), np.zeros(2), np.zeros(2), F_e=np.zeros(3))


def test_unreachable_point_raises_from_kinematics():
    with pytest.raises(UnreachableError, match=r'T3\.8 theta2.*\(1,\)'):
        inverse_dynamics(P, np.array([[0.0, -0.25], [0.0, -0.6]]), np.zeros(2), np.zeros(2))


@settings(max_examples=150, deadline=None, derandomize=True)
@given(x=st.floats(-0.45, 0.45), y=st.floats(-0.5, 0.1), vx=st.floats(-1, 1), vy=st.floats(-1, 1))
def test_never_nan(x, y, vx, vy):
    """Anywhere in (and beyond) the workspace: finite torques or a specific error, never NaN."""
    try:
        tau = inverse_dynamics(P, np.array([x, y]), np.array([vx, vy]), np.array([0.3, -0.2]))
    except (UnreachableError, SingularityError):
        return
    assert np.all(np.isfinite(tau))


def test_dynamics_modules_import_no_ros():
    """Core modules never import rclpy or rosbags (style guide §1)."""
    import subprocess
    import sys

    code = ('import sys, diamond_ros.core.dynamics, diamond_ros.core.dynamics_thesis; '
            'print([m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosbags")])')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '[]'

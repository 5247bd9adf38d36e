"""Forward simulation: exact feedforward, energy, sampled torques, feedback, stop event (García Gálvez (2008) §5.3).

Reference numbers: docs/decisions/diamond-reference-values.md [D],
diamond-torque-replay.md and diamond-controllers.md.
"""

from __future__ import annotations

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError, ShapeError, UnreachableError
from diamond_ros.core.control import ComputedTorque, JointPD
from diamond_ros.core.dynamics import inverse_dynamics, kinetic_energy, potential_energy
from diamond_ros.core.kinematics import ik_position, singularity_margins
from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.plant import step
from diamond_ros.core.simulate import TorqueTable, feedforward, simulate
from diamond_ros.core.trajectory import semi_ellipse

P = APPENDIX_B
T2 = semi_ellipse('T2', 'right_to_left')


def tracking_error(res, traj):
    return np.hypot(*(res.q - traj.sample(res.t).q).T)


def test_exact_feedforward_tracks_t2():
    """Inverse → forward round trip [D]: τ = inverse_dynamics along T2 (a callable) reproduces q(t) to < 1e-6 m."""
    r0 = T2.sample(0.0)
    res = simulate(P, r0.q, r0.qd, T2.duration, feedforward(P, T2), t_eval=T2.time_grid(61))
    assert res.status == 'ok', res.message
    assert res.t[-1] == pytest.approx(3.0)
    err = tracking_error(res, T2)
    assert np.max(err) < 1e-6
    np.testing.assert_allclose(res.qd, T2.sample(res.t).qd, atol=1e-6)


def test_energy_conserved_under_constant_torque():
    """Energy balance [D]: T + V − τ0ᵀ(θa − θa(0)) is conserved with τ0 = static torque at (0, −0.25)."""
    tau0 = inverse_dynamics(P, np.array([0.0, -0.25]), np.zeros(2), np.zeros(2))
    q0 = np.array([0.01, -0.255])
    t = np.linspace(0.0, 1.0, 201)
    res = simulate(P, q0, np.zeros(2), 1.0, lambda _t: tau0, t_eval=t)
    assert res.status == 'ok', res.message
    theta_a = ik_position(P, res.q, time_axis=True).theta[:, [0, 2]]
    E = kinetic_energy(P, res.q, res.qd) + potential_energy(P, res.q) - (theta_a - theta_a[0]) @ tau0
    assert np.max(np.abs(res.q - q0)) > 1e-3  # it does move (released off equilibrium)
    assert np.max(np.abs(E - E[0])) < 1e-8
    # without the work term the energy is not conserved: the test can tell
    assert np.ptp(kinetic_energy(P, res.q, res.qd) + potential_energy(P, res.q)) > 1e-4


def test_torque_table_replay_drifts_after_mid_path():
    """Open-loop replay of a 10 ms table (García Gálvez (2008) §5.3; docs/decisions/diamond-torque-replay.md): small
    error in
    the first half, growing in the second."""
    r0 = T2.sample(0.0)
    table = TorqueTable.from_trajectory(P, T2, dt=0.01)
    assert table.t.shape == (301,)
    res = simulate(P, r0.q, r0.qd, 3.0, table, t_eval=T2.time_grid(301), rtol=1e-8, atol=1e-11)
    assert res.status == 'ok', res.message
    err = tracking_error(res, T2)
    first, second = np.max(err[res.t <= 1.5]), np.max(err[res.t > 1.5])
    assert 1e-6 < first < 1e-4       # development check: 0.025 mm at 1.5 s (docs/decisions/diamond-torque-replay.md)
    assert second > 5 * first        # development check: 0.437 mm at 2.25 s
    assert 1e-4 < second < 2e-3


@pytest.fixture(scope='module')
def coarse_table():
    # 31 points -> ~30 mm open loop [D] (docs/decisions/diamond-reference-values.md)
    return TorqueTable.from_trajectory(P, T2, dt=0.1)


def _perturbed_run(table, controller=None):
    r0 = T2.sample(0.0)
    return simulate(P, r0.q + np.array([3e-4, 0.0]), r0.qd, 3.0, table, controller=controller,
                    reference=T2 if controller else None, t_eval=T2.time_grid(151), rtol=1e-8,
                    atol=1e-11, max_step=0.05)


def test_open_loop_coarse_table_diverges(coarse_table):
    res = _perturbed_run(coarse_table)
    assert np.max(tracking_error(res, T2)) > 5e-3


@pytest.mark.parametrize('controller', [JointPD(kp=5.0, kd=0.2), ComputedTorque(kp=400.0, kd=40.0)],
                         ids=['JointPD', 'ComputedTorque'])
def test_feedback_keeps_t2_error_below_half_a_millimetre(coarse_table, controller):
    res = _perturbed_run(coarse_table, controller)
    assert res.status == 'ok', res.message
    err = tracking_error(res, T2)
    assert np.max(err) < 5e-4
    assert np.max(err[res.t >= 1.0]) < 1e-4  # the 0.3 mm initial offset is removed


def test_computed_torque_error_dynamics():
    """With exact feedforward, ComputedTorque gives ë + kd ė + kp e = 0: e(t) = e0 (1 + ωt) e^{−ωt}."""
    w = 10.0
    r0 = T2.sample(0.0)
    e0 = np.array([2e-4, -1e-4])
    t = np.linspace(0.0, 0.5, 26)
    res = simulate(P, r0.q + e0, r0.qd, 0.5, feedforward(P, T2), controller=ComputedTorque(w**2, 2 * w),
                   reference=T2, t_eval=t)
    e = res.q - T2.sample(res.t).q
    expected = e0 * ((1 + w * t) * np.exp(-w * t))[:, None]
    np.testing.assert_allclose(e, expected, atol=1e-9)


def test_zero_torque_stops_cleanly_at_the_boundary():
    """τ = 0: the robot falls towards the stretched, singular pose (y ≈ −0.41 m, [D]); the event stops it."""
    res = simulate(P, np.array([0.0, -0.25]), np.zeros(2), 2.0, None, t_eval=np.linspace(0, 2, 201))
    assert res.status == 'ik_infeasible'
    t_stop = res.t[-1]
    assert 0.05 < t_stop < 1.0
    assert f't = {t_stop:.6g} s' in res.message
    t1, t2 = singularity_margins(P, ik_position(P, res.q[-1]))
    assert min(float(t1), float(t2)) == pytest.approx(P.singular_margin, abs=1e-9)
    # every earlier output sample is still feasible and above the margin
    m1, m2 = singularity_margins(P, ik_position(P, res.q[:-1]))
    assert np.all(np.minimum(m1, m2) > P.singular_margin)


def test_step_matches_simulate_and_detects_leaving():
    tau = np.array([-0.25, 0.22])
    state = np.array([0.01, -0.255, 0.05, 0.0])
    s = state.copy()
    for _ in range(10):
        s = step(P, s, tau, 0.01)
    res = simulate(P, state[:2], state[2:], 0.1, lambda _t: tau, t_eval=[0.1])
    np.testing.assert_allclose(s, np.concatenate((res.q[-1], res.qd[-1])), atol=1e-10)
    with pytest.raises(UnreachableError, match=r'diamond step.*state left the workspace during a 0\.2 s step'):
        step(P, np.array([0.0, -0.40, 0.0, -1.0]), np.zeros(2), 0.2)


def test_torque_table_interpolates_linearly_and_validates():
    table = TorqueTable(np.array([0.0, 0.01, 0.03]), np.array([[0.0, 1.0], [1.0, 3.0], [3.0, -1.0]]))
    np.testing.assert_allclose(table(0.005), [0.5, 2.0])
    np.testing.assert_allclose(table(0.02), [2.0, 1.0])
    np.testing.assert_allclose(table(1.0), [3.0, -1.0])  # held after the last sample
    with pytest.raises(ShapeError, match=r'strictly increasing; t\[0\] = 0 >= t\[1\] = 0'):
        TorqueTable(np.array([0.0, 0.0, 1.0]), np.zeros((3, 2)))
    with pytest.raises(ShapeError, match=r'tau: expected \(\.\.\., 2\)'):
        TorqueTable(np.array([0.0, 1.0]), np.zeros((2, 3)))


def test_simulate_argument_errors():
    with pytest.raises(ParameterError, match='reference: a controller needs'):
        simulate(P, np.array([0.0, -0.25]), np.zeros(2), 1.0, None, controller=JointPD(1.0, 0.1))
    with pytest.raises(ParameterError, match=r't_end: expected > 0 s'):
        simulate(P, np.array([0.0, -0.25]), np.zeros(2), 0.0, None)
    with pytest.raises(UnreachableError, match=r'd_L'):
        simulate(P, np.array([0.5, 0.0]), np.zeros(2), 1.0, None)
    with pytest.raises(ShapeError, match=r'q0: expected \(2,\)'):
        simulate(P, np.zeros(3), np.zeros(2), 1.0, None)


def test_t1_exact_feedforward_leaves_workspace_near_the_end():
    """On T1 (García Gálvez (2008) §5.3 set-up; docs/decisions/diamond-reference-values.md [D]) the open-loop run leaves
    the
    reachable set at t ≈ 2.7–2.9 s even with exact torques (the end points lie on the reach boundary); the
    event stops it cleanly."""
    t1 = semi_ellipse('T1', 'right_to_left')
    r0 = t1.sample(0.0)
    res = simulate(P, r0.q, r0.qd, t1.duration, feedforward(P, t1), t_eval=t1.time_grid(301))
    assert res.status == 'ik_infeasible', res.message
    assert 2.6 < res.t[-1] < 3.0
    err = tracking_error(res, t1)
    assert np.max(err[res.t <= 2.25]) < 2e-3  # development check: 0.46 mm at 2.25 s

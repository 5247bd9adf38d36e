"""The plant step's fast path equals the readable code it replaces, bit for bit
(docs/decisions/speed-diamond-plant-step.md).

:func:`~diamond_ros.core.simulate.step` steps scipy's DOP853 class itself with a right-hand side on
Python floats (:func:`~diamond_ros.core.dynamics.forward_dynamics_floats`) and a float margin.  The
references here are the readable forms: ``solve_ivp`` with :func:`forward_dynamics` as the
right-hand side and the margin event of ``reach_slack`` / ``singularity_margins`` (the former
``step``), and the numpy :func:`forward_dynamics` itself.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from closed_chain_sim.core.errors import ParameterError, SingularityError, UnreachableError
from diamond_ros.core.control import JointPD
from diamond_ros.core.dynamics import dynamics_terms, forward_dynamics, forward_dynamics_floats
from diamond_ros.core.kinematics import ik_position, reach_slack, singularity_margins
from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.simulate import _margin, step
from diamond_ros.core.trajectory import semi_ellipse

P = APPENDIX_B
OPTIONS = dataclasses.replace(P, inertia_about='pivot', payload_mass=0.2, F_e=(0.4, -0.9))
RNG = np.random.default_rng(20081)
# tool points over and beyond the workspace (x ±0.45 m, y −0.5 … 0.1 m: inside, boundary, outside)
POINTS = RNG.uniform([-0.45, -0.5], [0.45, 0.1], (4000, 2))
OFFSET = np.array([0.003, -0.002])  # a closed-loop start off the reference [m]


def readable_margin(p, q):
    """min(type I, type II) singularity margin, the reach slack outside (the former ``_margin``)."""
    slack = float(min(reach_slack(p, q)))
    if slack <= 0.0:
        return slack
    return float(min(singularity_margins(p, ik_position(p, q))))


def readable_step(p, state, tau, dt, tau_end=None, rtol=1e-10, atol=1e-12):
    """The former ``step``: solve_ivp (DOP853) with the numpy forward dynamics and a terminal margin event."""
    slope = np.zeros(2) if tau_end is None else (tau_end - tau) / dt

    def rhs(t, s):
        try:
            return np.concatenate((s[2:], forward_dynamics(p, s[:2], s[2:], tau + slope * t)))
        except (UnreachableError, SingularityError):
            return np.full(4, np.nan)

    def event(t, s):
        del t
        return readable_margin(p, s[:2]) - p.singular_margin

    event.terminal, event.direction = True, -1.0
    sol = solve_ivp(rhs, (0.0, dt), state, method='DOP853', rtol=rtol, atol=atol, events=event)
    return sol.status, sol.t[-1], sol.y[:, -1]


@pytest.mark.parametrize('p', [P, OPTIONS], ids=['appendix_b', 'pivot_payload_force'])
def test_float_forward_dynamics_equals_the_numpy_one_bit_for_bit(p):
    """Same q̈ bits on every reachable point, None exactly where forward_dynamics raises."""
    velocities = RNG.normal(0.0, 0.5, POINTS.shape)
    torques = RNG.normal(0.0, 0.3, POINTS.shape)
    compared = 0
    for q, qd, tau in zip(POINTS, velocities, torques, strict=True):
        fast = forward_dynamics_floats(p, *q.tolist(), *qd.tolist(), *tau.tolist())
        try:
            readable = forward_dynamics(p, q, qd, tau)
        except (UnreachableError, SingularityError):
            assert fast is None, q
            continue
        assert fast is not None, q
        assert np.array_equal(np.array(fast), readable), (q, fast, readable)
        compared += 1
    assert compared > 1000  # most of the box is reachable: the comparison is not vacuous


def test_float_margin_equals_reach_slack_and_singularity_margins():
    values = [_margin(P, q) for q in POINTS]
    assert values == [readable_margin(P, q) for q in POINTS]
    assert min(values) < 0.0 < max(values)  # points outside and inside the workspace


@pytest.mark.parametrize(('name', 'direction', 'hold'),
                         [('T2', 'right_to_left', 'zoh'), ('T2', 'left_to_right', 'linear'),
                          ('T1', 'left_to_right', 'zoh')])
def test_step_equals_solve_ivp_with_the_readable_right_hand_side(name, direction, hold):
    """A closed-loop PD run (zero-order hold, 3 mm start offset) and an open-loop feedforward run
    (first-order hold) over the whole trajectory: every state of ``step`` has the bits of the former
    solve_ivp step."""
    traj = semi_ellipse(name, direction)
    t = np.arange(301) * 0.01
    pd = JointPD(5.0, 0.2, P)
    r0 = traj.sample(0.0)
    state = np.concatenate((r0.q + OFFSET if hold == 'zoh' else r0.q, np.zeros(2)))
    for k in range(300):
        ref = traj.sample(float(t[k]))
        tau = dynamics_terms(P, ref.q, ref.qd, ref.qdd).tau
        tau_end = None
        if hold == 'zoh':
            tau = tau + pd(float(t[k]), state[:2], state[2:], ref)
        else:
            nxt = traj.sample(float(t[k + 1]))
            tau_end = dynamics_terms(P, nxt.q, nxt.qd, nxt.qdd).tau
        status, _, expected = readable_step(P, state, tau, 0.01, tau_end)
        assert status == 0
        state_new = step(P, state, tau, 0.01, tau_end=tau_end)
        assert np.array_equal(state_new, expected), (k, state_new - expected)
        state = state_new


def test_step_stops_where_solve_ivp_locates_the_event():
    """T1 open loop leaves the margin during a tick (docs/decisions/diamond-reference-values.md): the error names the
    event time solve_ivp finds."""
    traj = semi_ellipse('T1', 'right_to_left')
    r0 = traj.sample(0.0)
    state = np.concatenate((r0.q, r0.qd))
    for k in range(300):
        a, b = traj.sample(k * 0.01), traj.sample((k + 1) * 0.01)
        tau, tau_end = (dynamics_terms(P, r.q, r.qd, r.qdd).tau for r in (a, b))
        status, t_event, expected = readable_step(P, state, tau, 0.01, tau_end)
        if status == 1:
            with pytest.raises(UnreachableError, match=rf'after {t_event:.6g} s \(A termination event occurred\.\)'):
                step(P, state, tau, 0.01, tau_end=tau_end)
            return
        state = step(P, state, tau, 0.01, tau_end=tau_end)
        assert np.array_equal(state, expected)
    pytest.fail('T1 open loop was expected to leave the margin (docs/decisions/diamond-reference-values.md)')


def test_step_refuses_an_unknown_method_and_a_start_within_the_margin():
    state = np.array([0.0, -0.25, 0.0, 0.0])
    with pytest.raises(ParameterError, match=r"method = 'Euler': expected one of \['BDF', 'DOP853'"):
        step(P, state, np.zeros(2), 0.01, method='Euler')
    with pytest.raises(UnreachableError, match=r'after 0 s \(the start is within the margin\)'):
        step(P, state, np.zeros(2), 0.01, stop_margin=0.99)
    falling = solve_ivp(lambda _t, s: np.concatenate((s[2:], forward_dynamics(P, s[:2], s[2:], np.zeros(2)))),
                        (0.0, 0.01), state, method='RK45', rtol=1e-10, atol=1e-12)
    assert np.array_equal(step(P, state, np.zeros(2), 0.01, method='RK45'), falling.y[:, -1])

"""The plant step's fast path equals the readable step (diamond_ros.core.plant).

:func:`step` is ``solve_ivp`` with the numpy :func:`forward_dynamics` and the margin event of
``reach_slack`` / ``singularity_margins``; :func:`step_fast` steps scipy's DOP853 class itself with
the float right-hand side of ``diamond_ros.core.fast``. The two right-hand sides agree to rounding,
so the states agree to rounding (not bit for bit) along whole runs; the readable step is checked
against ``solve_ivp`` written out here.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from closed_chain_sim.core.errors import ParameterError, SingularityError, UnreachableError
from diamond_ros.core.control import JointPD
from diamond_ros.core.dynamics import dynamics_terms, forward_dynamics
from diamond_ros.core.fk import singularity_margins
from diamond_ros.core.ik import ik_position, reach_slack
from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.plant import step, step_fast
from diamond_ros.core.trajectory import semi_ellipse

P = APPENDIX_B
OFFSET = np.array([0.003, -0.002])  # a closed-loop start off the reference [m]


def readable_margin(p, q):
    """min(type I, type II) singularity margin, the reach slack outside, written out."""
    slack = float(min(reach_slack(p, q)))
    if slack <= 0.0:
        return slack
    return float(min(singularity_margins(p, ik_position(p, q))))


def readable_step(p, state, tau, dt, tau_end=None, rtol=1e-10, atol=1e-12):
    """solve_ivp (DOP853) with the numpy forward dynamics and a terminal margin event, written out."""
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


@pytest.mark.parametrize(('name', 'direction', 'hold'),
                         [('T2', 'right_to_left', 'zoh'), ('T2', 'left_to_right', 'linear'),
                          ('T1', 'left_to_right', 'zoh')])
def test_fast_step_equals_the_readable_step(name, direction, hold):
    """A closed-loop PD run (zero-order hold, 3 mm start offset) and an open-loop feedforward run
    (first-order hold) over the whole trajectory: ``step`` has the bits of solve_ivp written out,
    and ``step_fast`` from the same state ends within 1e-14 m and 1e-12 m/s of it."""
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
        fast = step_fast(P, state, tau, 0.01, tau_end=tau_end)
        np.testing.assert_allclose(fast[:2], state_new[:2], rtol=0, atol=1e-14, err_msg=str(k))
        np.testing.assert_allclose(fast[2:], state_new[2:], rtol=0, atol=1e-12, err_msg=str(k))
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
            for fn in (step, step_fast):
                with pytest.raises(UnreachableError, match=rf'after {t_event:.6g} s \(A termination event'):
                    fn(P, state, tau, 0.01, tau_end=tau_end)
            return
        state = step(P, state, tau, 0.01, tau_end=tau_end)
        assert np.array_equal(state, expected)
    pytest.fail('T1 open loop was expected to leave the margin (docs/decisions/diamond-reference-values.md)')


def test_step_refuses_an_unknown_method_and_a_start_within_the_margin():
    state = np.array([0.0, -0.25, 0.0, 0.0])
    for fn in (step, step_fast):
        with pytest.raises(ParameterError, match=r"method = 'Euler': expected one of \['BDF', 'DOP853'"):
            fn(P, state, np.zeros(2), 0.01, method='Euler')
        with pytest.raises(UnreachableError, match=r'after 0 s \(the start is within the margin\)'):
            fn(P, state, np.zeros(2), 0.01, stop_margin=0.99)
    falling = solve_ivp(lambda _t, s: np.concatenate((s[2:], forward_dynamics(P, s[:2], s[2:], np.zeros(2)))),
                        (0.0, 0.01), state, method='RK45', rtol=1e-10, atol=1e-12)
    assert np.array_equal(step(P, state, np.zeros(2), 0.01, method='RK45'), falling.y[:, -1])

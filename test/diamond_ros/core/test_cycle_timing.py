"""The test cycle's path and its timings (diamond_ros.core.cycle, diamond_ros.core.timing).

References: the path's own geometry (A, B, lift, vertical approach, arc length), central
differences of the timed reference, the independent numerical-integration method against TOPP-RA,
a dense evaluation of the inverse dynamics along every timing.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from diamond_ros.core.cycle import cycle_path
from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.timing import Limits, dense_check, quintic_timing, time_optimal, time_optimal_ni

P = APPENDIX_B
A, B = (-0.196, -0.32), (0.196, -0.32)  # the working rectangle's bottom corners (test_workspace)
LIMITS = Limits(tau_max=2.0, omega_max=8.0)


@pytest.mark.parametrize('shape', ['standard', 'semi_ellipse'])
def test_path_geometry(shape):
    path = cycle_path(A, B, shape=shape)
    s = np.linspace(0.0, path.length, 20001)
    pt = path.at(s)
    np.testing.assert_allclose(pt.q[0], A, atol=1e-12)
    np.testing.assert_allclose(pt.q[-1], B, atol=1e-12)
    assert pt.q[:, 1].max() == pytest.approx(A[1] + 0.025, abs=1e-6)  # 25 mm up
    np.testing.assert_allclose(np.linalg.norm(pt.dq, axis=-1), 1.0, atol=1e-3)  # arc length
    np.testing.assert_allclose(pt.dq[0], (0.0, 1.0), atol=1e-3)  # lifts vertically at A
    np.testing.assert_allclose(pt.dq[-1], (0.0, -1.0), atol=1e-3)  # lowers vertically at B
    back = path.at(s, back=True)
    np.testing.assert_allclose(back.q, pt.q[::-1], atol=1e-12)
    np.testing.assert_allclose(back.dq, -pt.dq[::-1], atol=1e-12)
    if shape == 'standard':  # 5 mm of straight vertical approach before the 20 mm corner blend
        straight = pt.q[s <= 0.005]
        np.testing.assert_allclose(straight[:, 0], A[0], atol=1e-7)
        assert np.abs(pt.ddq[s <= 0.004]).max() < 1e-3 * np.abs(pt.ddq).max()  # no curvature there


def test_path_refuses_bad_input():
    with pytest.raises(ParameterError, match=r"shape: unknown transfer shape 'zigzag'"):
        cycle_path(A, B, shape='zigzag')
    with pytest.raises(ParameterError, match=r'A, B: expected two points at one working height'):
        cycle_path(A, (0.1, -0.3))
    with pytest.raises(ParameterError, match=r'blend: expected in \(0, min\(h, stroke/2\)\]'):
        cycle_path(A, B, blend=0.03)


@pytest.fixture(scope='module', params=['standard', 'semi_ellipse'])
def timings(request):
    path = cycle_path(A, B, shape=request.param)
    loaded = dataclasses.replace(P, payload_mass=0.3)
    out = {}
    for name, p in (('empty', P), ('loaded', loaded)):
        topp = time_optimal(p, path, LIMITS)
        out[name] = (p, topp, time_optimal_ni(p, path, LIMITS, shrink=topp.shrink), quintic_timing(p, path, LIMITS))
    return path, out


def test_time_optimal_agrees_with_the_independent_method(timings):
    """TOPP-RA (toppra) and forward–backward phase-plane integration: the same duration within 2 %."""
    _, out = timings
    for p, topp, ni, _ in out.values():
        assert abs(topp.duration - ni.duration) <= 0.02 * ni.duration, (p.payload_mass, topp.duration, ni.duration)


def test_time_optimal_keeps_the_limits_densely_and_is_faster_than_the_quintic(timings):
    path, out = timings
    for p, topp, _, quintic in out.values():
        for law in (topp, quintic):
            check = dense_check(p, path, law, dt=1e-4)
            assert check.tau_peak <= LIMITS.tau_plan * (1.0 + 1e-6), (law, check)
            assert check.omega_peak <= LIMITS.omega_max * (1.0 + 1e-6), (law, check)
        assert topp.duration < quintic.duration
        # and the time-optimal law uses the limits: some bound is active somewhere
        check = dense_check(p, path, topp)
        assert check.tau_peak > 0.95 * LIMITS.tau_plan or check.omega_peak > 0.95 * LIMITS.omega_max


def test_timed_reference_is_continuous(timings):
    """q̇ continuous for both laws, q̈ continuous for the quintic (finite differences of the samples)."""
    path, out = timings
    _, topp, _, quintic = out['empty']
    for law, acceleration_continuous in ((topp, False), (quintic, True)):
        dt = 1e-5
        t = np.arange(0.0, law.duration, dt)
        s = law.at(t)
        pt = path.at(s.s)
        qd = pt.dq * s.sd[:, None]
        qdd = pt.dq * s.sdd[:, None] + pt.ddq * (s.sd**2)[:, None]
        np.testing.assert_allclose(np.diff(pt.q, axis=0) / dt, 0.5 * (qd[1:] + qd[:-1]), atol=1e-3)
        assert np.abs(np.diff(qd, axis=0)).max() < 1e-3  # no velocity jump
        if acceleration_continuous:
            assert np.abs(np.diff(qdd, axis=0)).max() < 0.05
    with pytest.raises(ParameterError, match=r'no timing'):
        time_optimal(P, path, Limits(tau_max=0.2, omega_max=8.0))

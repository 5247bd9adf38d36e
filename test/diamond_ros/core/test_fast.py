"""The float fast path equals the readable numpy forms (diamond_ros.core.fast).

The public functions take the float path for one (2,) sample, so the readable reference here is
the same call on a batch of one, (1, 2): ``forward_dynamics_floats`` and the single-sample
:func:`forward_dynamics` / :func:`dynamics_terms` against the batch form (same equations,
component by component: equal to rounding), ``ik_floats`` against :func:`ik_position`,
``margin_floats`` against :func:`~diamond_ros.core.simulate.margin` (``reach_slack`` /
``singularity_margins``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from closed_chain_sim.core.errors import SingularityError, UnreachableError
from diamond_ros.core.dynamics import dynamics_terms, forward_dynamics
from diamond_ros.core.fast import forward_dynamics_floats, ik_floats, margin_floats
from diamond_ros.core.ik import ik_position
from diamond_ros.core.params import APPENDIX_B
from diamond_ros.core.simulate import margin

P = APPENDIX_B
OPTIONS = dataclasses.replace(P, inertia_about='pivot', payload_mass=0.2, F_e=(0.4, -0.9))
RNG = np.random.default_rng(20081)
# tool points over and beyond the workspace (x ±0.45 m, y −0.5 … 0.1 m: inside, boundary, outside)
POINTS = RNG.uniform([-0.45, -0.5], [0.45, 0.1], (4000, 2))


@pytest.mark.parametrize('p', [P, OPTIONS], ids=['appendix_b', 'pivot_payload_force'])
def test_float_forward_dynamics_equals_the_numpy_one(p):
    """q̈ equal to rounding on every reachable point, None exactly where forward_dynamics raises."""
    velocities = RNG.normal(0.0, 0.5, POINTS.shape)
    torques = RNG.normal(0.0, 0.3, POINTS.shape)
    compared = 0
    for q, qd, tau in zip(POINTS, velocities, torques, strict=True):
        fast = forward_dynamics_floats(p, *q.tolist(), *qd.tolist(), *tau.tolist())
        try:
            readable = forward_dynamics(p, q[None], qd[None], tau[None])[0]
        except (UnreachableError, SingularityError):
            assert fast is None, q
            with pytest.raises((UnreachableError, SingularityError)):
                forward_dynamics(p, q, qd, tau)  # the single-sample call raises the readable error
            continue
        assert fast is not None, q
        scale = 1e-12 * max(1.0, float(np.abs(readable).max()))
        np.testing.assert_allclose(fast, readable, rtol=1e-11, atol=scale)
        np.testing.assert_allclose(forward_dynamics(p, q, qd, tau), readable, rtol=1e-11, atol=scale)
        one, batch = dynamics_terms(p, q, qd, tau), dynamics_terms(p, q[None], qd[None], tau[None])
        for name, a, b in zip(one._fields, one, batch, strict=True):
            np.testing.assert_allclose(a, b[0], rtol=1e-11, atol=1e-12 * max(1.0, float(np.abs(b).max())),
                                       err_msg=name)
        compared += 1
    assert compared > 1000  # most of the box is reachable: the comparison is not vacuous


def test_float_ik_equals_ik_position():
    compared = 0
    for q in POINTS:
        fast = ik_floats(P, *q.tolist())
        try:
            ik = ik_position(P, q[None])
        except UnreachableError:
            assert fast is None, q
            continue
        ik = ik._replace(**{name: value[0] for name, value in ik._asdict().items()})
        for name, a, b in zip(ik._fields, ik_position(P, q), ik, strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13, err_msg=name)
        assert fast is not None, q
        np.testing.assert_allclose(fast.theta, ik.theta, rtol=0, atol=1e-14)
        np.testing.assert_allclose(np.reshape(fast.N3, (2, 2)), ik.N3, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(np.reshape(fast.N5, (2, 2)), ik.N5, rtol=1e-13, atol=1e-13)
        compared += 1
    assert compared > 1000


def test_float_margin_equals_the_readable_margin():
    fast = np.array([margin_floats(P, *q.tolist()) for q in POINTS])
    readable = np.array([margin(P, q) for q in POINTS])
    np.testing.assert_allclose(fast, readable, rtol=0, atol=1e-14)
    assert np.array_equal(fast > 0.0, readable > 0.0)  # the same points inside
    assert fast.min() < 0.0 < fast.max()  # points outside and inside the workspace

"""The least friction a tick needs (``required_mu``) against independent references.

References: a dense Clarabel solve of the full 342-unknown problem (pyramid in generator form, the
exact second-order cone) on both sides of each μ*; the whole-body bound ‖(ΣF)_t‖/(ΣF)·n; a rigid
body on six feet on a slope (μ* = tan α exactly, the minimum-norm forces need more); the ordering
of the cones (square ⊇ circle ⊇ diamond); the numbers measured on the thesis walk.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core import BodyKinematics, WalkConfig, assemble_blocks, plan_walk, to_dense
from octopod_ros.core.dynamics.required_mu import (
    CIRCLE_FACES,
    FrictionProblem,
    cone_ratio,
    least_friction,
    required_mu,
    whole_body_bound,
)
from octopod_ros.core.dynamics.walk_contact import walk_required_mu
from octopod_ros.core.planning.styles import gait_style

from ...oracles import walk_case
from ...oracles.clarabel_contact import dense_contact_qp

UP = np.tile([0.0, 0.0, 1.0], (8, 1))
SAMPLES = (300, 1500, 2012, 2021, 2100)  # a slow tick, the fast part, and the thesis walk's worst tick (2021)


def _blocks(ticks: Any, *, static: bool = False) -> Any:
    wc = walk_case()
    kin = BodyKinematics(*(np.asarray(f)[list(ticks)] for f in wc.bk))
    return assemble_blocks(wc.params, kin, wc.plan.stance[list(ticks)], static=static)


@pytest.fixture(scope='module')
def walk_mu() -> Any:
    blocks = _blocks(SAMPLES)
    return {cone: required_mu(blocks, UP, cone=cone, rtol=1e-5) for cone in ('pyramid', 'square', 'circular')}


def test_pyramid_mu_is_the_boundary_of_the_dense_problem(walk_mu: Any) -> None:
    """Feasible for Clarabel just above μ*, infeasible just below (MuJoCo's 4-edge pyramid)."""
    blocks = _blocks(SAMPLES)
    A, b = to_dense(blocks)
    for g, mu in enumerate(walk_mu['pyramid'].mu):
        stance = blocks.stance[g]
        above, status = dense_contact_qp(A[g], b[g], stance, UP, mu=mu * (1 + 1e-3))
        assert above is not None, (g, status)
        below, status = dense_contact_qp(A[g], b[g], stance, UP, mu=mu * (1 - 1e-3))
        assert below is None, (g, mu, status)


def test_circular_mu_brackets_the_exact_cone(walk_mu: Any) -> None:
    """The inscribed 64-gon's μ* is feasible in the exact cone, and at most 1/cos(π/64) too high."""
    blocks = _blocks(SAMPLES)
    A, b = to_dense(blocks)
    shrink = math.cos(math.pi / CIRCLE_FACES)
    for g, mu in enumerate(walk_mu['circular'].mu):
        stance = blocks.stance[g]
        x, status = dense_contact_qp(A[g], b[g], stance, UP, mu=mu * (1 + 1e-4), cone='soc', almost=True)
        assert x is not None, (g, status)
        np.testing.assert_allclose(A[g] @ x, b[g], atol=1e-6 * np.linalg.norm(b[g]))
        F = x[:336].reshape(8, 42)[stance, 36:39]  # F_07 of the stance chains (unknown order: system layout)
        ft = np.linalg.norm(F[:, :2], axis=-1)
        assert np.all(ft <= mu * (1 + 1e-4) * F[:, 2] + 1e-6)
        below, status = dense_contact_qp(A[g], b[g], stance, UP, mu=mu * shrink * (1 - 1e-3), cone='soc')
        assert below is None, (g, status)


def test_cones_are_ordered_and_above_the_whole_body_bound(walk_mu: Any) -> None:
    sq, ci, py = (walk_mu[c].mu for c in ('square', 'circular', 'pyramid'))
    assert np.all(sq <= ci * (1 + 1e-4))
    assert np.all(ci <= py * (1 + 1e-4))
    assert np.all(py <= math.sqrt(2.0) * ci * (1 + 1e-3))  # the diamond holds the circle of radius μ/√2
    for r in walk_mu.values():
        assert np.all(np.isfinite(r.lower))
        assert np.all(r.mu >= r.lower * (1 - 1e-9))
    # the feet that decide μ* use it, none uses more
    py_r = walk_mu['pyramid']
    np.testing.assert_allclose(py_r.ratio.max(axis=-1), py_r.mu, rtol=2e-5)


def test_thesis_walk_numbers(walk_mu: Any) -> None:
    """The thesis walk's worst tick (t = 20.21 s, legs 1 and 7 swinging): 1.60 pyramid, 1.54 circle."""
    wc = walk_case()
    k = SAMPLES.index(2021)
    assert wc.plan.t[2021] == pytest.approx(20.21)
    assert list(np.flatnonzero(~wc.plan.stance[2021]) + 1) == [1, 7]
    assert walk_mu['pyramid'].mu[k] == pytest.approx(1.6027, abs=2e-4)
    assert walk_mu['circular'].mu[k] == pytest.approx(1.5399, abs=2e-3)


def _rigid_body(alpha: float, height: float, mass: float = 20.0) -> tuple[FrictionProblem, Any]:
    """Six point feet under a rigid body on the plane z = tan(α) x: z = (F_1..F_6) world axes."""
    n = np.array([-math.sin(alpha), 0.0, math.cos(alpha)])
    t = np.array([math.cos(alpha), 0.0, math.sin(alpha)])  # uphill
    y = np.array([0.0, 1.0, 0.0])
    angles = np.arange(6) * math.pi / 3.0 + 0.2
    feet = np.array([0.3 * math.cos(a) * t + 0.22 * math.sin(a) * y for a in angles])
    com = height * n
    weight = np.array([0.0, 0.0, -9.81 * mass])
    A = np.zeros((6, 18))
    for i, p in enumerate(feet):
        A[:3, 3 * i:3 * i + 3] = np.eye(3)
        r = p - com
        A[3:, 3 * i:3 * i + 3] = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    b = np.concatenate([-weight, np.zeros(3)])  # ΣF + W = 0, Σ (p − c) × F = 0
    t1 = np.tile(t, (6, 1))
    prob = FrictionProblem(H=np.eye(18), f=np.zeros(18), A_eq=A, b_eq=b, cols=np.arange(18).reshape(6, 3),
                           n=np.tile(n, (6, 1)), t1=t1, t2=np.cross(np.tile(n, (6, 1)), t1))
    return prob, np.linalg.lstsq(A, b, rcond=None)[0]


def test_toy_rigid_body_on_a_slope() -> None:
    """A body on six feet on a 16.7° plane (CoM 0.25 m up): μ* = tan α; the minimum norm needs more."""
    alpha = math.atan(0.3)
    prob, x_min_norm = _rigid_body(alpha, 0.25)
    assert whole_body_bound(prob) == pytest.approx(0.3, abs=1e-12)
    for cone in ('pyramid', 'circular', 'square'):
        mu, z = least_friction(prob, cone=cone, rtol=1e-6)
        assert mu == pytest.approx(0.3, rel=1e-5)  # the load direction is along t1: all three cones agree
        assert z is not None
        np.testing.assert_allclose(prob.A_eq @ z, prob.b_eq, atol=1e-9)
    F = x_min_norm.reshape(6, 3)
    ratio = cone_ratio(F, prob.n, prob.t1, prob.t2, 'circular')
    assert ratio.max() > 0.35  # the minimum-norm forces do not share the tangential load by normal load


@pytest.mark.slow
def test_balanced_walk_needs_little_friction_on_every_tick() -> None:
    """The balanced style on the thesis path: μ* ≤ 0.6 (goal) on every tick; measured 0.149."""
    style = gait_style('balanced')
    plan = plan_walk(WalkConfig(gait=style.gait, timing=style.timing))
    wc = walk_case()
    friction = walk_required_mu(wc.params, plan)
    assert friction.mu.shape == (plan.n,)
    assert float(friction.mu.max()) <= 0.6
    assert float(friction.mu.max()) == pytest.approx(0.149, abs=0.005)
    assert 'plan needs mu >=' in friction.summary(0.6)


@pytest.mark.parametrize(('kwargs', 'match'), [
    ({'cone': 'ellipse'}, r"cone.*'ellipse'.*pyramid"),
    ({'rtol': 0.0}, r'rtol = 0\.0'),
    ({'f_min': -1.0}, r'f_min = -1\.0'),
])
def test_bad_arguments_are_named(kwargs: Any, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        required_mu(_blocks((300,)), UP, **kwargs)

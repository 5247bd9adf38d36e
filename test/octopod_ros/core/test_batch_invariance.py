"""A tick's numbers do not depend on the batch it is computed in (docs/decisions/speed-batching-nodes.md).

The IK and dynamics nodes solve the ticks queued in the clock window in one batch call; for the
bags to stay a function of the stamped inputs alone (the same for every window, test_window.py),
every octopod core function on the nodes' path must give, for each sample, the same bits whether the
sample is computed alone (no leading axis, or a batch of one) or inside a batch of any size. These
tests compare bit for bit (``array_equal``), on stretches of the thesis walk that cross swing phases
and, at μ = 1, the contact QP's infeasible ticks (t = 13.8–26.3 s).
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.core.errors import BranchJumpError
from octopod_ros.core import (
    FOOT,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    Surface,
    WalkConfig,
    assemble_blocks,
    body_kinematics_from_joints,
    build_model,
    default_params,
    leg_ik,
    leg_rates_accelerations,
    plan_walk,
)
from octopod_ros.core.dynamics.contact_qp import ContactModel, solve_force_distribution

MODEL = build_model(default_params())
STRETCHES = (slice(0, 24), slice(1410, 1425), slice(2010, 2041))  # start, infeasible at μ = 1, late swing


@functools.lru_cache(maxsize=1)
def plan() -> Any:
    """The thesis walk (3 m line, 40 s)."""
    return plan_walk(WalkConfig())


def module_inputs(s: Any) -> tuple[ModuleState, ModuleTwist, ModuleAccel]:
    """Module state, twist and acceleration of samples ``s`` (an index or a slice)."""
    p = plan()
    return (ModuleState(x_c=p.x[s], R=p.R[s]), ModuleTwist(v_c=p.v[s], omega=p.omega[s]),
            ModuleAccel(a_c=p.a[s], alpha=p.alpha[s]))


def joints(s: Any, previous: Any) -> tuple[Any, Any]:
    """IK (streamed from ``previous``) and rates of samples ``s``."""
    p = plan()
    state, twist, accel = module_inputs(s)
    ik = leg_ik(MODEL, state, p.feet_p[s], previous=previous)
    return ik, leg_rates_accelerations(MODEL, ik, twist, p.feet_v[s], accel, p.feet_a[s])


def dynamics(s: Any, theta: Any, theta_dot: Any, theta_ddot: Any, distribution: str) -> tuple[Any, Any]:
    """Body kinematics, then the force distribution of samples ``s`` as the dynamics node solves them."""
    state, twist, accel = module_inputs(s)
    kin = body_kinematics_from_joints(MODEL, state, theta, twist, theta_dot, accel, theta_ddot)
    blocks = assemble_blocks(MODEL, kin, plan().stance[s], static=False)
    normals = Surface('z').normal(kin.points[..., FOOT, :])
    ticks = np.arange(2 * 10**6)[s] * 0.01
    res = solve_force_distribution(blocks, distribution, normals, ContactModel(mu=1.0), warm=False,
                                   times=np.atleast_1d(ticks), first_index=None)
    return kin, res


def before(s: slice) -> Any:
    """The angles of the sample before the stretch ``s`` (None at the start of the walk)."""
    return leg_ik(MODEL, module_inputs(s.start - 1)[0], plan().feet_p[s.start - 1]).theta if s.start else None


def streamed_one_by_one(s: slice) -> list[tuple[Any, Any]]:
    """IK + rates of each sample of ``s`` alone (no leading axis), as the per-tick node computed it."""
    prev = before(s)
    out = []
    for k in range(s.start, s.stop):
        ik, rates = joints(k, prev)
        prev = ik.theta
        out.append((ik, rates))
    return out


@pytest.mark.parametrize('s', STRETCHES)
def test_streamed_ik_and_rates_are_the_same_bits_in_any_batch(s: slice) -> None:
    """leg_ik(batch, previous=) + rates equal the one-by-one stream, for every cut of the stream."""
    single = streamed_one_by_one(s)
    first = before(s)
    n = s.stop - s.start
    for cut in (1, 3, 8, n):
        prev, a = first, s.start
        while a < s.stop:
            b = min(s.stop, a + cut)
            if prev is None:  # the node's first tick: alone, no continuity
                ik1, r1 = joints(a, None)
                ik, rates = (type(ik1)(*(x[None] for x in ik1)), type(r1)(*(x[None] for x in r1)))
                b = a + 1
            else:
                ik, rates = joints(slice(a, b), prev)
            for j, k in enumerate(range(a, b)):
                ik1, r1 = single[k - s.start]
                for name in ('theta', 'c16_sign', 'p', 'R_12', 'margin'):
                    assert np.array_equal(getattr(ik, name)[j], getattr(ik1, name)), (name, k, cut)
                for x, y in zip(rates, r1, strict=True):
                    assert np.array_equal(x[j], y), (k, cut)
            prev, a = ik.theta[-1], b


@pytest.mark.parametrize('distribution', ['min_norm', 'contact_qp'])
@pytest.mark.parametrize('s', STRETCHES)
def test_dynamics_of_a_sample_are_the_same_bits_in_any_batch(s: slice, distribution: str) -> None:
    """Body kinematics, torques, reactions, residuals, violations and messages per sample: a batch
    of the whole stretch equals each sample alone and each sample as a batch of one."""
    single = streamed_one_by_one(s)
    th = np.stack([ik.theta for ik, _ in single])
    thd = np.stack([r.theta_dot for _, r in single])
    thdd = np.stack([r.theta_ddot for _, r in single])
    kin_b, res_b = dynamics(s, th, thd, thdd, distribution)
    messages = 0
    for j, k in enumerate(range(s.start, s.stop)):
        for one, pick in (((k, th[j], thd[j], thdd[j]), lambda a: a),
                          ((slice(k, k + 1), th[j:j + 1], thd[j:j + 1], thdd[j:j + 1]), lambda a: a[0])):
            kin, res = dynamics(*one, distribution)
            assert np.array_equal(pick(kin.points), kin_b.points[j])
            for name in ('tau', 'F07', 'F12', 'residual'):
                assert np.array_equal(pick(np.asarray(getattr(res.solution, name))),
                                      np.asarray(getattr(res_b.solution, name))[j]), (name, k)
            assert np.array_equal(pick(res.normal_violation), res_b.normal_violation[j])
            assert np.array_equal(pick(res.friction_violation), res_b.friction_violation[j])
            assert bool(pick(np.asarray(res.feasible))) == bool(res_b.feasible[j])
            assert res.messages[0] == res_b.messages[j]
        messages += bool(res_b.messages[j])
    if s == STRETCHES[1]:  # the infeasible stretch reports its ticks in the batch too
        assert messages > 0


def test_a_branch_jump_in_a_streamed_batch_names_its_sample() -> None:
    """A jump inside a streamed batch is refused with the sample's index in the batch."""
    p = plan()
    state, _, _ = module_inputs(slice(100, 104))
    prev = leg_ik(MODEL, module_inputs(99)[0], p.feet_p[99]).theta
    bad = prev.copy()
    bad[:, 1] += 2.0  # θ19 far from its sample: closer to the other root
    with pytest.raises(BranchJumpError, match=r'sample 0 '):
        leg_ik(MODEL, state, p.feet_p[100:104], previous=bad)

"""The whole-body balance controller against independent references.

References: the plan's own contact QP (measured = planned, zero error: the same torques to 1e-9),
the contact conditions and torque limits checked on the returned forces and torques, the
Newton–Euler system assembled directly at the relaxed motion, the plan's module-2 acceleration
(joint consistency of ν), scipy's rotation vector.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from closed_chain_sim.core.errors import ParameterError, ShapeError
from octopod_ros.core import BodyKinematics, WalkConfig, assemble_blocks, build_model, default_params, plan_walk
from octopod_ros.core.control import (
    BalanceConfig,
    BalanceController,
    MeasuredState,
    module_accel,
    plan_nu,
    reference_at,
    rotation_vector,
)
from octopod_ros.core.dynamics.contact_model import contact_violation
from octopod_ros.core.dynamics.contact_qp import solve_contact_qp
from octopod_ros.core.dynamics.walk_contact import plan_normals
from octopod_ros.core.dynamics.walk_dynamics import walk_joints, walk_kinematics
from octopod_ros.core.params import ACTUATED_INDEX
from octopod_ros.core.planning.styles import gait_style

TICKS = (150, 1200, 2001, 2043)  # slow start, cruise, and different swing pairs


@functools.cache
def case() -> Any:
    model = build_model(default_params())
    style = gait_style('balanced')
    plan = plan_walk(WalkConfig(gait=style.gait, timing=style.timing))
    ik, rates = walk_joints(model, plan)
    return model, plan, ik, rates, plan_normals(plan), walk_kinematics(model, plan)


def _planned(k: int) -> tuple[Any, MeasuredState]:
    _, plan, ik, rates, normals, _ = case()
    ref = reference_at(plan, ik, rates, normals, k)
    return ref, MeasuredState(x=plan.x[k], R=plan.R[k], v=plan.v[k], omega=plan.omega[k], theta=ik.theta[k],
                              theta_dot=rates.theta_dot[k])


@pytest.mark.parametrize('k', TICKS)
def test_zero_error_gives_the_plans_contact_qp_torques(k: int) -> None:
    model, plan, ik, _, normals, kin = case()
    ctl = BalanceController(model)
    ref, meas = _planned(k)
    out = ctl.step(ref, meas)
    blocks = assemble_blocks(model, BodyKinematics(*(np.asarray(f)[k] for f in kin)), plan.stance[k])
    plan_qp = solve_contact_qp(blocks, normals[k], ctl.config.contact_model(), warm=False, first_index=None)
    assert out.status == 'ok'
    assert bool(plan_qp.feasible)
    np.testing.assert_allclose(out.tau_ff, plan_qp.solution.tau.reshape(24), rtol=0, atol=1e-9)
    np.testing.assert_allclose(out.F07, plan_qp.solution.F07, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out.nu_desired, plan_nu(ref), atol=1e-12)
    np.testing.assert_allclose(out.q_ref, ik.theta[k][:, ACTUATED_INDEX].reshape(24), atol=1e-9)
    assert out.t_ns == plan.t_ns[k]
    assert out.message == ''


def _perturbed(k: int, rng: np.random.Generator, scale: float) -> tuple[Any, MeasuredState]:
    """The planned state moved rigidly by a random pose error and given a random twist error."""
    ref, meas = _planned(k)
    dx = rng.normal(scale=scale, size=3)
    rot = Rotation.from_rotvec(rng.normal(scale=scale * 2.0, size=3)).as_matrix()
    c = meas.x[0]
    x = (meas.x - c) @ rot.T + c + dx
    R = rot @ meas.R
    v = meas.v + rng.normal(scale=scale * 5.0, size=(2, 3))
    w = np.stack([meas.omega[0], meas.omega[0]]) + rng.normal(scale=scale * 10.0, size=3)
    return ref, meas._replace(x=x, R=R, v=v, omega=w)


@pytest.mark.parametrize('k', TICKS)
def test_solutions_stay_inside_the_cones_and_torque_limits(k: int) -> None:
    rng = np.random.default_rng(7 + k)
    model = case()[0]
    ref0, meas0 = _planned(k)
    base = BalanceController(model).step(ref0, meas0)
    limit = 0.8 * float(np.abs(base.tau_ff).max())  # binds: the plan's torques do not fit
    ctl = BalanceController(model, BalanceConfig(tau_max=limit))
    statuses = set()
    for _ in range(4):
        ref, meas = _perturbed(k, rng, 0.004)
        out = ctl.step(ref, meas)
        statuses.add(out.status)
        assert out.status in ('ok', 'relaxed')
        normal, friction = contact_violation(out.F07, ref.stance, ref.normals, ctl.contact)
        assert normal.max() <= 1e-7
        assert friction.max() <= 1e-7
        assert np.abs(out.tau_ff).max() <= limit + 1e-7
        assert np.all(np.isfinite(out.q_ref))
    assert 'relaxed' in statuses


def test_relaxed_motion_is_the_system_at_the_relaxed_accelerations() -> None:
    """A large error asks for more than the cones give: the answer is the contact QP of the system
    assembled directly at ν* = ν_d + δν (b is affine in ν: the relaxation's B is exact)."""
    model = case()[0]
    k = 1200
    ref, meas = _planned(k)
    meas = meas._replace(x=meas.x + np.array([0.0, 0.03, 0.0]))  # 3 cm sideways: kp 400 asks 12 m/s²
    ctl = BalanceController(model, BalanceConfig(mu=0.3))
    out = ctl.step(ref, meas)
    assert out.status == 'relaxed'
    assert np.linalg.norm(out.delta_nu) > 1.0
    assert 'relaxed' in out.message and 't = 12.000 s' in out.message
    normal, friction = contact_violation(out.F07, ref.stance, ref.normals, ctl.contact)
    assert max(normal.max(), friction.max()) <= 1e-7
    direct = solve_contact_qp(ctl.system(ref, meas, out.nu_desired + out.delta_nu), ref.normals, ctl.contact,
                              warm=False, first_index=None)
    assert bool(direct.feasible)
    np.testing.assert_allclose(out.tau_ff, direct.solution.tau.reshape(24), atol=1e-6)
    np.testing.assert_allclose(out.F07, direct.solution.F07, atol=1e-6)


def test_infeasible_tick_is_reported() -> None:
    model = case()[0]
    ref, meas = _planned(1200)
    out = BalanceController(model, BalanceConfig(tau_max=0.05)).step(ref, meas)
    assert out.status == 'infeasible'
    assert out.message.startswith('balance controller at t = 12.000 s: infeasible')
    assert np.all(np.isfinite(out.tau_ff))


def test_nu_keeps_the_spherical_joint_together() -> None:
    """Module 2's acceleration from ν equals the plan's (the joint's second derivative)."""
    model, plan, *_ = case()
    for k in TICKS:
        ref, _ = _planned(k)
        acc = module_accel(plan_nu(ref), plan.R[k], plan.omega[k], model.params.r_s)
        np.testing.assert_allclose(acc.a_c, plan.a[k], atol=1e-12)
        np.testing.assert_allclose(acc.alpha, plan.alpha[k], atol=1e-15)


def test_rotation_vector_against_scipy() -> None:
    rng = np.random.default_rng(3)
    rv = rng.normal(size=(50, 3))
    rv *= (rng.uniform(0.0, 3.0, size=50) / np.linalg.norm(rv, axis=1))[:, None]
    rv[:5] *= 1e-10  # tiny rotations
    R = Rotation.from_rotvec(rv).as_matrix()
    np.testing.assert_allclose(rotation_vector(R), rv, atol=1e-9)


def test_bad_measured_state_and_config_are_named() -> None:
    model = case()[0]
    ref, meas = _planned(1200)
    with pytest.raises(ShapeError, match=r'measured\.theta'):
        BalanceController(model).step(ref, meas._replace(theta=np.full((8, 9), np.nan)))
    with pytest.raises(ParameterError, match='margin'):
        BalanceConfig(margin=1.5)
    with pytest.raises(ParameterError, match='kp_x'):
        BalanceConfig(kp_x=-1.0)
    with pytest.raises(ParameterError, match='tau_max'):
        BalanceConfig(tau_max=0.0)

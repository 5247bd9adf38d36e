"""The balance controller's fast paths against the readable forms they replace (docs/octopod-balance.md "Cost").

References: :func:`~octopod_ros.core.kinematics.body.body_kinematics` and
:func:`~octopod_ros.core.kinematics.body.body_kinematics_from_joints` (thesis §3.2) for the measured
feet and the assembly's kinematics; ``leg_ik`` for the controller's IK; ``leg_rates_accelerations``
(§2.3–2.4, jets) for the controller's rates; ``assemble_blocks`` with its checks; the balance QP
solved by DAQP on the readable ``reduced_qp`` for its equality-constrained optimum; the whole step of
``BalanceController(fast=False)`` (the readable forms only) on perturbed measured states, in every
status the QP can end in.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from closed_chain_sim.core.errors import UnreachableError
from octopod_ros.core import WalkConfig, assemble_blocks, build_model, default_params, plan_walk
from octopod_ros.core.control import BalanceConfig, BalanceController, MeasuredState, reference_at
from octopod_ros.core.control.fast_ik import controller_ik
from octopod_ros.core.control.fast_kinematics import assembly_kinematics
from octopod_ros.core.control.fast_qp import FastQP
from octopod_ros.core.control.fast_rates import controller_rates
from octopod_ros.core.control.measured import measured_feet
from octopod_ros.core.control.wbc import solve_balance_qp
from octopod_ros.core.dynamics.contact_model import ContactModel
from octopod_ros.core.dynamics.reduction import chain_reduction
from octopod_ros.core.dynamics.walk_contact import plan_normals
from octopod_ros.core.dynamics.walk_dynamics import walk_joints
from octopod_ros.core.kinematics.body import body_kinematics, body_kinematics_from_joints
from octopod_ros.core.kinematics.frames import ModuleAccel, ModuleState, ModuleTwist
from octopod_ros.core.kinematics.ik import LegIK, leg_ik
from octopod_ros.core.kinematics.rates import leg_rates_accelerations
from octopod_ros.core.params import THETA2, THETA6, THETA9, THETA12, THETA19, THETA21
from octopod_ros.core.planning.styles import gait_style

TICKS = (150, 1200, 2001, 2043)  # slow start, cruise, and different swing pairs
_SOLVED = [THETA2, THETA19, THETA21, THETA6, THETA12, THETA9]
_ASSEMBLY_FIELDS = ('R', 'omega', 'alpha', 'a_G', 'R_m', 'omega_m', 'alpha_m', 'a_Gm')


@functools.cache
def case() -> Any:
    model = build_model(default_params())
    style = gait_style('balanced')
    plan = plan_walk(WalkConfig(gait=style.gait, timing=style.timing))
    ik, rates = walk_joints(model, plan)
    return model, plan, ik, rates, plan_normals(plan)


def _measured(k: int, rng: np.random.Generator, scale: float) -> tuple[Any, MeasuredState]:
    """Tick k of the plan and a measured state off it: a rigid pose and twist error of both modules
    and joint angles and rates with noise (the loops closed only approximately, as a plant's are)."""
    _, plan, ik, rates, normals = case()
    ref = reference_at(plan, ik, rates, normals, k)
    rot = Rotation.from_rotvec(rng.normal(scale=2.0 * scale, size=3)).as_matrix()
    c = plan.x[k][0]
    return ref, MeasuredState(
        x=(plan.x[k] - c) @ rot.T + c + rng.normal(scale=scale, size=3), R=rot @ plan.R[k],
        v=plan.v[k] + rng.normal(scale=5.0 * scale, size=(2, 3)),
        omega=plan.omega[k] + rng.normal(scale=10.0 * scale, size=3),
        theta=ik.theta[k] + rng.normal(scale=0.1 * scale, size=(8, 9)),
        theta_dot=rates.theta_dot[k] + rng.normal(scale=scale, size=(8, 9)))


def _motion(k: int, rng: np.random.Generator) -> tuple[ModuleState, Any, ModuleTwist, Any, ModuleAccel]:
    """A configuration near tick k with random rates and accelerations: (ms, IK, twist, rates, accel)."""
    model, plan, *_ = case()
    ms = ModuleState(x_c=plan.x[k], R=plan.R[k])
    ik = leg_ik(model, ms, plan.feet_p[k] + rng.normal(scale=0.005, size=(8, 3)))
    tw = ModuleTwist(v_c=rng.normal(scale=0.1, size=(2, 3)), omega=rng.normal(scale=0.3, size=(2, 3)))
    acc = ModuleAccel(a_c=rng.normal(size=(2, 3)), alpha=rng.normal(size=(2, 3)))
    rates = leg_rates_accelerations(model, ik, tw, rng.normal(scale=0.1, size=(8, 3)), acc,
                                    rng.normal(size=(8, 3)), spherical=False)
    return ms, ik, tw, rates, acc


@pytest.mark.parametrize('k', TICKS)
def test_assembly_kinematics_equal_the_body_kinematics(k: int) -> None:
    model = case()[0]
    ms, ik, tw, rates, acc = _motion(k, np.random.default_rng(k))
    theta = ik.theta.copy()
    theta[:, [3, 4, 5]] = np.nan  # θ15..θ17 unsolved (the controller's IK): not read
    fast = assembly_kinematics(model, ms, theta, tw, rates.theta_dot, acc, rates.theta_ddot)
    ref = body_kinematics(model, ms, ik, tw, np.nan_to_num(rates.theta_dot), acc, np.nan_to_num(rates.theta_ddot))
    for name in _ASSEMBLY_FIELDS:
        np.testing.assert_allclose(getattr(fast, name), getattr(ref, name), rtol=0, atol=1e-12, err_msg=name)


def test_assembly_kinematics_batch_equals_its_samples() -> None:
    model = case()[0]
    rng = np.random.default_rng(5)
    samples = [_motion(k, rng) for k in TICKS]
    ms = ModuleState(*(np.stack([s[0][j] for s in samples]) for j in range(2)))
    tw = ModuleTwist(*(np.stack([s[2][j] for s in samples]) for j in range(2)))
    acc = ModuleAccel(*(np.stack([s[4][j] for s in samples]) for j in range(2)))
    theta = np.stack([s[1].theta for s in samples])
    td = np.stack([s[3].theta_dot for s in samples])
    tdd = np.stack([s[3].theta_ddot for s in samples])
    batch = assembly_kinematics(model, ms, theta, tw, td, acc, tdd)
    for n, s in enumerate(samples):
        one = assembly_kinematics(model, s[0], s[1].theta, s[2], s[3].theta_dot, s[4], s[3].theta_ddot)
        for name in _ASSEMBLY_FIELDS:
            np.testing.assert_allclose(getattr(batch, name)[n], getattr(one, name), rtol=0, atol=1e-14)


@pytest.mark.parametrize('k', TICKS)
def test_measured_feet_equal_the_body_kinematics_of_the_joints(k: int) -> None:
    """Angles and rates that close the five-bars only approximately (a plant's): the same tip and
    velocity as the full body kinematics' foot point."""
    model = case()[0]
    ref, meas = _measured(k, np.random.default_rng(30 + k), 0.01)
    ms, tw = ModuleState(x_c=meas.x, R=meas.R), ModuleTwist(v_c=meas.v, omega=meas.omega)
    feet, feet_v = measured_feet(model, ms, tw, meas.theta, meas.theta_dot)
    zero2 = np.zeros((2, 3))
    seen = body_kinematics_from_joints(model, ms, meas.theta, tw, meas.theta_dot, ModuleAccel(zero2, zero2),
                                       np.zeros((8, 9)))
    np.testing.assert_allclose(feet, seen.points[:, 6], rtol=0, atol=1e-12)
    np.testing.assert_allclose(feet_v, seen.v_points[:, 6], rtol=0, atol=1e-12)
    assert np.abs(feet - ref.feet_p).max() > 1e-4  # the noise moved the feet: not the plan's by construction


def test_controller_ik_equals_leg_ik_bit_for_bit() -> None:
    """Two samples a call (the measured feet, the planned ones from the measured poses) and one
    sample: the same angles, bit for bit, and None exactly where the readable form finds a foot
    out of reach (the caller then takes its error, which names the leg)."""
    model, plan, *_ = case()
    rng = np.random.default_rng(4)
    solved = out_of_reach = 0
    for k in TICKS:
        for scale in (0.003, 0.01, 0.03):
            meas = _measured(k, rng, scale)[1]
            ms = ModuleState(x_c=np.stack([meas.x, meas.x]), R=np.stack([meas.R, meas.R]))
            feet = np.stack([plan.feet_p[k] + rng.normal(scale=scale, size=(8, 3)), plan.feet_p[k]])
            for modules, tips in ((ms, feet), (ModuleState(x_c=meas.x, R=meas.R), feet[1])):
                fast = controller_ik(model, modules, tips)
                if fast is None:
                    with pytest.raises(UnreachableError):
                        leg_ik(model, modules, tips)
                    out_of_reach += 1
                    continue
                ref = leg_ik(model, modules, tips)
                np.testing.assert_array_equal(fast.theta[..., _SOLVED], ref.theta[..., _SOLVED])
                assert np.isnan(fast.theta[..., [3, 4, 5]]).all()  # θ15..θ17: not computed
                for name in ('p', 'X', 'Z', 'R_c', 'c16_sign'):
                    np.testing.assert_array_equal(getattr(fast, name), getattr(ref, name), err_msg=name)
                solved += 1
    assert solved > 10
    assert out_of_reach > 0


@pytest.mark.parametrize('k', TICKS)
def test_controller_rates_equal_the_jets(k: int) -> None:
    """The six angles' rates and accelerations of the controller's IK (one sample and a batch of
    two) against the readable jets, swing feet moving and the modules turning."""
    model = case()[0]
    rng = np.random.default_rng(50 + k)
    samples = [_motion(k, rng) for _ in range(2)]
    for ms, _, tw, _, acc in samples:
        ik = controller_ik(model, ms, case()[1].feet_p[k] + rng.normal(scale=0.005, size=(8, 3)))
        assert ik is not None
        fv, fa = rng.normal(scale=0.1, size=(8, 3)), rng.normal(size=(8, 3))
        fast = controller_rates(model, ik, tw, fv, acc, fa)
        ref = leg_rates_accelerations(model, ik, tw, fv, acc, fa, spherical=False)
        assert fast is not None
        for name in ('theta_dot', 'theta_ddot'):
            a, b = getattr(fast, name), getattr(ref, name)
            np.testing.assert_allclose(a[:, _SOLVED], b[:, _SOLVED], rtol=1e-12, atol=1e-9, err_msg=name)
            assert np.isnan(a[:, [3, 4, 5]]).all()
            assert np.abs(b[:, _SOLVED]).max() > 1e-2  # a real motion, not zeros
    ms = ModuleState(*(np.stack([s[0][j] for s in samples]) for j in range(2)))
    tw = ModuleTwist(*(np.stack([s[2][j] for s in samples]) for j in range(2)))
    acc = ModuleAccel(*(np.stack([s[4][j] for s in samples]) for j in range(2)))
    ik = controller_ik(model, ms, np.stack([case()[1].feet_p[k]] * 2))
    assert ik is not None
    batch = controller_rates(model, ik, tw, np.zeros((2, 8, 3)), acc, np.zeros((2, 8, 3)))
    one = controller_rates(model, LegIK._make(np.asarray(a)[1] for a in ik), ModuleTwist(tw.v_c[1], tw.omega[1]),
                           np.zeros((8, 3)), ModuleAccel(acc.a_c[1], acc.alpha[1]), np.zeros((8, 3)))
    assert batch is not None and one is not None
    np.testing.assert_allclose(batch.theta_ddot[1], one.theta_ddot, rtol=0, atol=1e-12)


def test_equality_optimum_equals_daqp_or_steps_aside() -> None:
    """Where the equality-constrained optimum meets every inequality it is DAQP's solution of the
    balance QP (to 1e-9 in τ and F07, the same active feet); where it does not (a cone face, the
    normal-force row or a torque limit would be broken) it returns None: both happen."""
    model = case()[0]
    controller = BalanceController(model)
    rng = np.random.default_rng(8)
    seen = {'optimum': 0, 'none': 0}
    for k in (*TICKS, 600, 1700, 3100):
        for scale in (0.0, 0.01, 0.03):
            ref, meas = _measured(k, rng, scale)
            blocks = controller.system(ref, meas, np.concatenate([ref.a[0], ref.alpha[0], ref.alpha[1]]))
            red = chain_reduction(blocks)
            for contact, tau_max in ((ContactModel(mu=0.8, f_min=2.0), None), (ContactModel(mu=0.25), None),
                                     (ContactModel(mu=0.8), 1.0)):
                opt = FastQP().optimum(blocks, red, ref.normals, contact, tau_max)
                qp = solve_balance_qp(blocks, ref.normals, contact, tau_max=tau_max)
                if opt is None:
                    seen['none'] += 1
                    continue
                seen['optimum'] += 1
                assert qp.status == 'ok'
                np.testing.assert_allclose(opt.solution.tau, qp.solution.tau, rtol=0, atol=1e-9)
                np.testing.assert_allclose(opt.solution.F07, qp.solution.F07, rtol=0, atol=1e-9)
                np.testing.assert_allclose(opt.solution.x, qp.solution.x, rtol=0, atol=1e-9)
                np.testing.assert_array_equal(opt.active, qp.active)
                assert opt.solution.residual < 1e-8
    assert seen['optimum'] > 10
    assert seen['none'] > 5


def test_unchecked_assembly_equals_the_checked_one() -> None:
    model, plan, *_ = case()
    ms, ik, tw, rates, acc = _motion(1200, np.random.default_rng(2))
    kin = assembly_kinematics(model, ms, ik.theta, tw, rates.theta_dot, acc, rates.theta_ddot)
    stance = np.asarray(plan.stance[1200], dtype=bool)
    checked = assemble_blocks(model, kin, stance)
    fast = assemble_blocks(model, kin, stance, check=False)
    for a, b in zip(checked, fast, strict=True):
        np.testing.assert_array_equal(a, b)


_CONFIGS = {
    'default': BalanceConfig(),
    'relaxed': BalanceConfig(mu=0.3),  # the cones too narrow for the PD's accelerations
    'torque-limited': BalanceConfig(tau_max=1.2),
    'infeasible': BalanceConfig(tau_max=0.05),
}


@pytest.mark.parametrize('name', sorted(_CONFIGS))
def test_fast_step_equals_the_readable_step(name: str) -> None:
    """The whole tick with the fast paths against the readable forms only, on measured states off the
    plan, to 1e-9 in every output (the statuses, the active feet and the swing fallbacks equal)."""
    model = case()[0]
    cfg = _CONFIGS[name]
    fast, readable = BalanceController(model, cfg), BalanceController(model, cfg, fast=False)
    rng = np.random.default_rng(11)
    statuses = set()
    fallbacks = 0
    for k in TICKS:
        for scale, lift in ((0.0, 0.0), (0.003, 0.0), (0.02, 0.0), (0.0, 0.08)):
            ref, meas = _measured(k, rng, scale)
            meas = meas._replace(x=meas.x + np.array([0.0, 0.0, lift]))  # 8 cm up: a swing target out of reach
            a, b = fast.step(ref, meas), readable.step(ref, meas)
            fallbacks += int(a.fallback.sum())
            statuses.add(a.status)
            assert (a.status, a.message) == (b.status, b.message)
            np.testing.assert_array_equal(a.active, b.active)
            np.testing.assert_array_equal(a.fallback, b.fallback)
            for field in ('tau_ff', 'q_ref', 'qd_ref', 'nu_desired', 'delta_nu', 'F07'):
                np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=0, atol=1e-9, err_msg=field)
    expected = {'default': 'ok', 'relaxed': 'relaxed', 'torque-limited': 'relaxed', 'infeasible': 'infeasible'}
    assert expected[name] in statuses
    assert fallbacks > 0

"""The plant core: initial state, the drive law, the tick readout, determinism, contact, slip."""

from __future__ import annotations

import functools
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError, ShapeError
from octopod_ros.core import (
    ACTUATED_INDEX,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    WalkConfig,
    default_params,
    leg_ik,
    leg_rates_accelerations,
    plan_walk,
    walk_dynamics,
)
from octopod_ros.core.plant import (
    DriveGains,
    OctopodPlant,
    PlantCommand,
    PlantSettings,
    SimulationError,
    build_plant_model,
)

pytestmark = [pytest.mark.plant]

P = default_params()


@functools.cache
def standing(surface: str = 'z', curve: tuple[str, str, str] = ('gamma', '0', '0')):
    """The walk's pose at t = 0 (the robot at rest), its IK and static minimum-norm torques."""
    plan = plan_walk(WalkConfig(surface=surface, curve=curve))
    first = SimpleNamespace(**{k: getattr(plan, k)[:1] for k in (
        't', 'x', 'v', 'a', 'R', 'omega', 'alpha', 'feet_p', 'feet_v', 'feet_a', 'stance')})
    ik = leg_ik(P, ModuleState(x_c=first.x, R=first.R), first.feet_p, trajectory=True)
    tau = walk_dynamics(P, first, static=True).tau
    return plan, ik, tau


def hold(plan, ik, tau, k: int = 0) -> PlantCommand:
    """Hold the pose of tick k: its static torques, its angles as targets, zero rates."""
    return PlantCommand(tau_ff=tau[k].ravel(), q_ref=ik.theta[k][:, ACTUATED_INDEX].ravel(), qd_ref=np.zeros(24))


def run(plant: OctopodPlant, cmd: PlantCommand, n: int):
    return [plant.step(cmd) for _ in range(n)]


def test_first_sample_is_the_planned_pose_at_rest():
    plan, ik, tau = standing()
    plant = OctopodPlant.from_plan(P, plan)
    s = plant.step(hold(plan, ik, tau))
    assert s.t_ns == 0
    assert plant.t_ns == plan.config.dt_ns
    np.testing.assert_allclose(s.x, plan.x[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.R, plan.R[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.feet, plan.feet_p[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.theta, ik.theta[0], rtol=0, atol=1e-9)  # all 72, θ15..θ17 included
    np.testing.assert_array_equal(s.qd, 0.0)
    np.testing.assert_array_equal(s.v, 0.0)
    np.testing.assert_array_equal(s.slip, 0.0)
    # the feet touch the ground exactly at t0; the contacts carry the weight from the next tick on
    assert plant.step(hold(plan, ik, tau)).in_contact[plan.stance[0]].all()


def test_effort_is_the_drive_law_at_the_tick():
    plan, ik, tau = standing()
    gains = DriveGains(kp=(100.0, 200.0, 300.0), kd=(1.0, 2.0, 3.0))
    plant = OctopodPlant.from_plan(P, plan, gains=gains)
    rng = np.random.default_rng(14)
    cmd = hold(plan, ik, tau)
    cmd = cmd._replace(q_ref=cmd.q_ref + rng.normal(0, 0.01, 24), qd_ref=rng.normal(0, 0.1, 24))
    kp, kd = np.tile(gains.kp_per_type, 8), np.tile(gains.kd_per_type, 8)
    for s in run(plant, cmd, 5):
        np.testing.assert_allclose(s.effort, cmd.tau_ff + kp * (cmd.q_ref - s.q) + kd * (cmd.qd_ref - s.qd),
                                   rtol=0, atol=1e-12)
        np.testing.assert_array_equal(s.effort_ff, cmd.tau_ff)
    pd_only = OctopodPlant.from_plan(P, plan, gains=DriveGains(feedforward=False))
    s = pd_only.step(cmd)
    np.testing.assert_array_equal(s.effort_ff, 0.0)
    kp0, kd0 = np.tile(DriveGains().kp_per_type, 8), np.tile(DriveGains().kd_per_type, 8)  # the defaults
    np.testing.assert_allclose(s.effort, kp0 * (cmd.q_ref - s.q) + kd0 * cmd.qd_ref, rtol=0, atol=1e-12)


def test_the_sample_belongs_to_the_tick_time():
    """The split first step reports what a fresh mj_forward of the state at t_k computes."""
    plan, ik, tau = standing()
    plant = OctopodPlant.from_plan(P, plan)
    cmd = hold(plan, ik, tau)
    run(plant, cmd, 7)
    qpos, qvel = plant.state()
    s = plant.step(cmd)
    pm = plant.pm
    d = mujoco.MjData(pm.model)
    d.qpos[:], d.qvel[:] = qpos, qvel
    d.ctrl[pm.actuator] = cmd.tau_ff + np.tile(pm.gains.kp_per_type, 8) * cmd.q_ref
    mujoco.mj_forward(pm.model, d)
    np.testing.assert_array_equal(s.feet, d.site_xpos[pm.foot_site])
    np.testing.assert_array_equal(s.x[0], qpos[:3])
    np.testing.assert_allclose(s.effort, d.actuator_force[pm.actuator], rtol=0, atol=1e-12)
    total = np.zeros(3)
    for c in range(d.ncon):
        f = np.zeros(6)
        mujoco.mj_contactForce(pm.model, d, c, f)
        total += d.contact[c].frame.reshape(3, 3).T @ f[:3]
    np.testing.assert_allclose(s.contact_force.sum(axis=0), total, rtol=1e-6, atol=1e-6)


def test_same_commands_give_bit_identical_samples():
    plan, ik, tau = standing()
    rng = np.random.default_rng(3)
    cmds = [hold(plan, ik, tau)._replace(tau_ff=tau[0].ravel() + rng.normal(0, 0.5, 24)) for _ in range(30)]
    a, b = OctopodPlant.from_plan(P, plan), OctopodPlant.from_plan(P, plan)
    for cmd in cmds:
        sa, sb = a.step(cmd), b.step(cmd)
        for fa, fb in zip(sa, sb, strict=True):
            np.testing.assert_array_equal(fa, fb)


def test_standing_on_static_torques_carries_the_weight_without_slip():
    plan, ik, tau = standing()
    plant = OctopodPlant.from_plan(P, plan)
    samples = run(plant, hold(plan, ik, tau), 100)  # 1 s
    last = samples[-1]
    weight = P.total_mass * P.g
    np.testing.assert_allclose(last.contact_force.sum(axis=0), [0.0, 0.0, weight], rtol=0, atol=1e-3 * weight)
    assert np.abs(last.x - plan.x[0]).max() < 5e-4  # contact and loop compliance only
    assert max(s.slip.max() for s in samples) < 1e-4
    assert (last.contact_force[~last.in_contact] == 0.0).all()


def test_on_ice_the_minimum_norm_forces_make_the_feet_slide():
    """μ = 0: the static minimum-norm distribution pushes the feet sideways (it needs μ ≈ 0.9)."""
    plan, ik, tau = standing()
    plant = OctopodPlant.from_plan(P, plan, PlantSettings(friction=0.0))
    samples = run(plant, hold(plan, ik, tau), 30)
    assert max(s.slip.max() for s in samples) > 1e-3


def test_open_loop_without_torque_falls():
    plan, ik, tau = standing()
    plant = OctopodPlant.from_plan(P, plan, gains=DriveGains(kp=0.0, kd=0.0, feedforward=False))
    samples = run(plant, hold(plan, ik, tau), 50)
    np.testing.assert_array_equal(samples[10].effort, 0.0)
    assert samples[-1].x[0, 2] < plan.x[0, 0, 2] - 0.01


def test_standing_on_a_slope():
    plan, ik, tau = standing('z - 0.1*x', ('gamma', '0', '0.1*gamma'))
    plant = OctopodPlant.from_plan(P, plan)
    samples = run(plant, hold(plan, ik, tau), 50)
    first, last = samples[0], samples[-1]
    assert samples[1].in_contact[plan.stance[0]].all()
    np.testing.assert_allclose(plant.pm.ground.height(first.feet[plan.stance[0]]), 0.0, atol=1e-12)
    weight = P.total_mass * P.g
    np.testing.assert_allclose(last.contact_force.sum(axis=0), [0.0, 0.0, weight], rtol=0, atol=2e-3 * weight)
    assert np.abs(last.x - plan.x[0]).max() < 5e-4


def test_plant_errors():
    plan, ik, tau = standing()
    pm = build_plant_model(P, 'z')
    ms = ModuleState(x_c=plan.x[0], R=plan.R[0])
    with pytest.raises(ParameterError, match=r'dt_ns = 1500000: the tick must be a positive whole number of '
                                             r'internal steps of 1/rate_hz = 1000000\.0 ns'):
        OctopodPlant(pm, ms, ik.theta[0], dt_ns=1_500_000)
    with pytest.raises(ShapeError, match=r'theta: expected \(8, 9\) \(one sample\), got \(2, 8, 9\)'):
        OctopodPlant(pm, ms, np.stack([ik.theta[0]] * 2))
    plant = OctopodPlant(pm, ms, ik.theta[0])
    cmd = hold(plan, ik, tau)
    with pytest.raises(ShapeError, match=r'q_ref: expected 24 values \(8 legs x theta2, theta6, theta19\), '
                                         r'got shape \(23,\)'):
        plant.step(cmd._replace(q_ref=cmd.q_ref[:23]))
    with pytest.raises(ShapeError, match=r'tau_ff: non-finite value .*nan.* at index \(0,\)'):
        plant.step(cmd._replace(tau_ff=np.full(24, np.nan)))


def test_a_diverging_simulation_is_an_error_not_a_silent_reset(tmp_path, monkeypatch):
    """MuJoCo resets (or zeroes the controls) on a blow-up; the plant raises instead."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warnings to ./MUJOCO_LOG.TXT
    plan, ik, tau = standing()
    cmd = hold(plan, ik, tau)
    stiff = OctopodPlant.from_plan(P, plan, gains=DriveGains(kp=1e6, kd=0.0))  # far beyond 1 kHz stability
    with pytest.raises(SimulationError, match=r'MuJoCo diverged between t = 0\.000 s and the next tick .*'
                                              r'lower the drive gains or raise rate_hz \(now 1000\.0 Hz\)'):
        stiff.step(cmd._replace(q_ref=cmd.q_ref + 0.01))
    wild = OctopodPlant.from_plan(P, plan)
    with pytest.raises(SimulationError, match='MuJoCo diverged'):
        wild.step(cmd._replace(tau_ff=np.full(24, 1e30)))


def test_feedforward_tracks_better_than_pd_only_with_the_same_gains():
    """The first 3 s of the thesis walk: the PD alone must first sag to produce the support torques."""
    plan = plan_walk()
    n = 301
    head = SimpleNamespace(**{k: getattr(plan, k)[:n] for k in (
        't', 'x', 'v', 'a', 'R', 'omega', 'alpha', 'feet_p', 'feet_v', 'feet_a', 'stance')})
    ms = ModuleState(x_c=head.x, R=head.R)
    ik = leg_ik(P, ms, head.feet_p, trajectory=True)
    rates = leg_rates_accelerations(P, ik, ModuleTwist(v_c=head.v, omega=head.omega), head.feet_v,
                                    ModuleAccel(a_c=head.a, alpha=head.alpha), head.feet_a)
    tau = walk_dynamics(P, head, static=False).tau.reshape(n, 24)
    q, qd = ik.theta[..., ACTUATED_INDEX].reshape(n, 24), rates.theta_dot[..., ACTUATED_INDEX].reshape(n, 24)
    rms = {}
    for ff in (True, False):
        plant = OctopodPlant.from_plan(P, plan, gains=DriveGains(feedforward=ff))
        x = np.array([plant.step(PlantCommand(tau[k], q[k], qd[k])).x[0] for k in range(n)])
        rms[ff] = float(np.sqrt(np.mean(np.sum((x - head.x[:, 0]) ** 2, axis=-1))))
    assert rms[True] < 1e-3
    assert rms[False] > 3.0 * rms[True]


def test_module_pose_is_what_the_next_step_reports():
    """The pose the plant node publishes before a command (the feedback edge) is the sample's."""
    from scipy.spatial.transform import Rotation

    plan, ik, tau = standing()
    plant = OctopodPlant.from_plan(P, plan)
    rng = np.random.default_rng(5)
    for _ in range(30):
        pose = plant.module_pose()
        s = plant.step(hold(plan, ik, tau)._replace(tau_ff=tau[0].ravel() + rng.normal(0, 3.0, 24)))
        np.testing.assert_array_equal(pose.x[0], s.x[0])
        np.testing.assert_allclose(pose.x[1], s.x[1], rtol=0, atol=1e-15)
        np.testing.assert_allclose(pose.R, s.R, rtol=0, atol=1e-15)
        np.testing.assert_allclose(Rotation.from_quat(pose.quat_wxyz, scalar_first=True).as_matrix(), s.R,
                                   rtol=0, atol=1e-14)  # scipy's conversion rounds differently
    assert np.abs(s.x - plan.x[0]).max() > 1e-5  # the random torques did move the body

"""Disturbances of the plant the controller is not told of: a push on a module, a payload on module 1,
and the state read before the command (``measure``) against the tick's own readout."""

from __future__ import annotations

import functools
from typing import Any

import mujoco
import numpy as np
import pytest

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core import ACTUATED_INDEX, WalkConfig, default_params, plan_walk, walk_dynamics, walk_joints
from octopod_ros.core.plant import OctopodPlant, Payload, PlantCommand, PlantSettings, Push, build_plant_model

P = default_params()


@functools.cache
def _walk() -> Any:
    plan = plan_walk(WalkConfig(duration=2.0, gamma_f=0.15))
    ik, rates = walk_joints(P, plan)
    tau = walk_dynamics(P, plan, static=False).tau.reshape(plan.n, 24)
    return plan, ik.theta[..., ACTUATED_INDEX].reshape(plan.n, 24), rates.theta_dot[..., ACTUATED_INDEX].reshape(
        plan.n, 24), tau


def _momentum(plant: OctopodPlant) -> Any:
    """The whole robot's linear momentum (world axes) from MuJoCo's subtree velocity of the world body."""
    m, d = plant.pm.model, plant.data
    mujoco.mj_forward(m, d)
    mujoco.mj_subtreeVel(m, d)
    return float(m.body_subtreemass[0]) * d.subtree_linvel[0].copy()


def test_push_adds_its_impulse_to_the_momentum() -> None:
    """Frictionless ground, a horizontal push: the horizontal momentum changes by exactly F·Δt."""
    plan, q, qd, tau = _walk()
    push = Push(module=2, force=(0.0, 40.0, 0.0), start=0.055, duration=0.12)
    runs = []
    for pushes in ((), (push,)):
        plant = OctopodPlant.from_plan(P, plan, PlantSettings(friction=0.0, pushes=pushes))
        p0 = None
        for k in range(25):
            if k == 5:
                p0 = _momentum(plant)
            plant.step(PlantCommand(tau[k], q[k], qd[k]))
        runs.append(_momentum(plant) - p0)
    gained = runs[1] - runs[0]  # the push's share (the drives and the ground act alike in both runs)
    np.testing.assert_allclose(gained[:2], push.impulse[:2], atol=0.05 * 4.8)
    assert push.impulse == pytest.approx((0.0, 4.8, 0.0))


def test_push_window_is_exact_in_internal_steps() -> None:
    plan, q, qd, tau = _walk()
    plant = OctopodPlant.from_plan(P, plan, PlantSettings(pushes=(Push(force=(1.0, 2.0, 3.0), start=0.013,
                                                                        duration=0.004),)))
    seen = []
    original = mujoco.mj_step

    def spy(m: Any, d: Any) -> None:
        seen.append(d.xfrc_applied[plant.pm.module_body[0], :3].copy())
        original(m, d)

    mujoco.mj_step = spy
    try:
        for k in range(3):
            plant.step(PlantCommand(tau[k], q[k], qd[k]))
    finally:
        mujoco.mj_step = original
    pushed = [bool(np.any(f)) for f in seen]  # internal steps 1..9 of each tick (step 0 is mj_step2)
    times = [k * 10 + j for k in range(3) for j in range(1, 10)]
    assert [t for t, on in zip(times, pushed, strict=True) if on] == [13, 14, 15, 16]
    np.testing.assert_array_equal(seen[times.index(14)], [1.0, 2.0, 3.0])


def test_payload_adds_its_mass_to_module_1() -> None:
    plain = build_plant_model(P, 'z')
    loaded = build_plant_model(P, 'z', PlantSettings(payload=Payload(mass=5.0, offset=(0.02, 0.0, 0.05))))
    assert loaded.model.body_subtreemass[0] == pytest.approx(plain.model.body_subtreemass[0] + 5.0)
    body = mujoco.mj_name2id(loaded.model, mujoco.mjtObj.mjOBJ_BODY, 'payload')
    assert loaded.model.body_parentid[body] == loaded.module_body[0]
    assert loaded.model.body_jntnum[body] == 0  # welded
    np.testing.assert_allclose(loaded.model.body_pos[body], (0.02, 0.0, 0.05))


def test_measure_is_the_ticks_own_readout() -> None:
    plan, q, qd, tau = _walk()
    plant = OctopodPlant.from_plan(P, plan)
    for k in range(40):
        before = plant.measure()
        sample = plant.step(PlantCommand(tau[k], q[k], qd[k]))
        for name in ('x', 'R', 'v', 'omega'):
            np.testing.assert_allclose(getattr(before, name), getattr(sample, name), atol=1e-12, err_msg=name)
        np.testing.assert_allclose(np.cos(before.theta), np.cos(sample.theta), atol=1e-12)
        np.testing.assert_allclose(before.theta_dot, sample.theta_dot, atol=1e-9)


@pytest.mark.parametrize(('make', 'match'), [
    (lambda: Push(module=3), r'push module = 3'),
    (lambda: Push(duration=0.0), r'push duration'),
    (lambda: Push(force=(1.0, 2.0)), r'push force'),
    (lambda: Payload(mass=-1.0), r'payload mass'),
    (lambda: PlantSettings(pushes=[Push()]), r'pushes: expected a tuple of Push'),
])
def test_bad_disturbances_are_named(make: Any, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        make()

"""Body-pose feedback of the drives' targets (swing_pose_targets): the law itself against FK, its
fallback, its batch form, and what it does in closed loop on the thesis walk."""

from __future__ import annotations

import functools
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from closed_chain_sim.core.errors import ShapeError
from octopod_ros.core import (
    ACTUATED_INDEX,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    build_model,
    default_params,
    fk_foot,
    leg_ik,
    leg_rates_accelerations,
    plan_walk,
    walk_dynamics,
)
from octopod_ros.core.plant import OctopodPlant, PlantCommand, swing_pose_targets

pytestmark = [pytest.mark.plant]

MODEL = build_model(default_params())


@functools.cache
def walk(n: int) -> Any:
    """The first n ticks of the thesis walk: plan, IK angles and rates, minimum-norm torques."""
    plan = plan_walk()
    head = SimpleNamespace(**{k: getattr(plan, k)[:n] for k in (
        't', 'x', 'v', 'a', 'R', 'omega', 'alpha', 'feet_p', 'feet_v', 'feet_a', 'stance')})
    ik = leg_ik(MODEL, ModuleState(x_c=head.x, R=head.R), head.feet_p, trajectory=True)
    rates = leg_rates_accelerations(MODEL, ik, ModuleTwist(v_c=head.v, omega=head.omega), head.feet_v,
                                    ModuleAccel(a_c=head.a, alpha=head.alpha), head.feet_a)
    tau = walk_dynamics(MODEL, head, static=False).tau.reshape(n, 24)
    return plan, head, ik.theta, rates.theta_dot, tau


def _offset(ms: ModuleState, dx: Any, yaw: float) -> ModuleState:
    """Both modules moved by dx and turned by ``yaw`` about world z (through module 1's CG)."""
    Rz = Rotation.from_euler('z', yaw).as_matrix()
    x1 = ms.x_c[..., :1, :]
    return ModuleState(x_c=x1 + (ms.x_c - x1) @ Rz.T + dx, R=Rz @ ms.R)


def test_at_the_planned_pose_the_targets_are_the_plan() -> None:
    _, head, theta, _, _ = walk(200)
    k = 150
    out = swing_pose_targets(MODEL, ModuleState(x_c=head.x[k], R=head.R[k]), head.feet_p[k], head.stance[k],
                             theta[k], previous=theta[k - 1])
    assert (~head.stance[k]).sum() == 2 and not out.fallback.any()
    np.testing.assert_allclose(out.theta, theta[k], rtol=0, atol=1e-9)


def test_swing_feet_reach_their_planned_world_targets_from_the_measured_pose() -> None:
    """FK of the new targets at the *measured* pose puts every swing foot on its planned target;
    stance legs keep the plan's angles bit for bit."""
    _, head, theta, _, _ = walk(200)
    k = 150
    measured = _offset(ModuleState(x_c=head.x[k], R=head.R[k]), np.array([0.004, -0.003, 0.002]), 0.01)
    out = swing_pose_targets(MODEL, measured, head.feet_p[k], head.stance[k], theta[k], previous=theta[k - 1])
    swing = ~head.stance[k]
    np.testing.assert_allclose(fk_foot(MODEL, measured, out.theta)[swing], head.feet_p[k][swing], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(out.theta[~swing], theta[k][~swing])
    # the plan's own angles would have put the swing feet off by about the body offset
    assert np.linalg.norm(fk_foot(MODEL, measured, theta[k])[swing] - head.feet_p[k][swing], axis=-1).min() > 3e-3


def test_a_swing_target_out_of_reach_keeps_the_plan() -> None:
    _, head, theta, _, _ = walk(200)
    k = 150
    swing = np.flatnonzero(~head.stance[k])
    feet = head.feet_p[k].copy()
    feet[swing[0]] += [0.0, 0.0, 0.5]  # half a metre above the hip: no leg reaches that
    out = swing_pose_targets(MODEL, ModuleState(x_c=head.x[k], R=head.R[k]), feet, head.stance[k], theta[k],
                             previous=theta[k - 1])
    assert out.fallback.tolist() == [i == swing[0] for i in range(8)]
    np.testing.assert_array_equal(out.theta[swing[0]], theta[k][swing[0]])
    np.testing.assert_allclose(fk_foot(MODEL, ModuleState(x_c=head.x[k], R=head.R[k]), out.theta)[swing[1]],
                               feet[swing[1]], rtol=0, atol=1e-9)


def test_batch_form_equals_the_samples() -> None:
    _, head, theta, _, _ = walk(200)
    sl = slice(100, 140)
    measured = _offset(ModuleState(x_c=head.x[sl], R=head.R[sl]), np.array([0.003, 0.001, -0.001]), -0.004)
    batch = swing_pose_targets(MODEL, measured, head.feet_p[sl], head.stance[sl], theta[sl])
    previous = theta[sl.start - 1]
    for j, k in enumerate(range(sl.start, sl.stop)):
        one = swing_pose_targets(MODEL, ModuleState(x_c=measured.x_c[j], R=measured.R[j]), head.feet_p[k],
                                 head.stance[k], theta[k], previous=previous)
        np.testing.assert_allclose(batch.theta[j], one.theta, rtol=0, atol=1e-12)
        previous = one.theta


def test_bad_shapes_are_named() -> None:
    _, head, theta, _, _ = walk(200)
    with pytest.raises(ShapeError, match=r'theta_plan'):
        swing_pose_targets(MODEL, ModuleState(x_c=head.x[0], R=head.R[0]), head.feet_p[0], head.stance[0],
                           theta[0][:, :5])


def _closed_loop(n: int, feedback: bool) -> dict[str, float]:
    """The core plant over the first n ticks, feedforward + PD, with or without the feedback."""
    plan, head, theta, theta_dot, tau = walk(n)
    plant = OctopodPlant.from_plan(default_params(), plan)
    x1, landed, previous = [], [], theta[0]
    for k in range(n):
        target = theta[k]
        if feedback:
            xm, Rm, _ = plant.module_pose()
            target = swing_pose_targets(MODEL, ModuleState(x_c=xm, R=Rm), head.feet_p[k], head.stance[k], theta[k],
                                        previous=previous).theta
        previous = target
        s = plant.step(PlantCommand(tau[k], target[:, ACTUATED_INDEX].ravel(), theta_dot[k][:, ACTUATED_INDEX].ravel()))
        x1.append(s.x[0])
        touchdown = k > 0 and head.stance[k] & ~head.stance[k - 1]
        landed += list(np.linalg.norm(s.feet - head.feet_p[k], axis=-1)[touchdown])  # vs the planned foothold
    err = np.linalg.norm(np.array(x1) - head.x[:, 0], axis=-1)
    return {'rms': float(np.sqrt(np.mean(err**2))), 'max': float(err.max()), 'foothold': float(max(landed))}


def test_swing_pose_feedback_lands_on_the_planned_footholds_and_tracks_better() -> None:
    """The first 15 s of the thesis walk (the drift of joint-space PD starts where the walk speeds
    up): with the feedback the feet land nearer the planned footholds and the body follows the plan
    more closely (measured: largest foothold error 1.3 vs 7.2 mm, CG RMS 0.8 vs 1.9 mm, max 2.4 vs
    7.4 mm)."""
    n = 1500
    plain, fed = _closed_loop(n, False), _closed_loop(n, True)
    assert fed['foothold'] < 0.5 * plain['foothold']
    assert fed['rms'] < 0.6 * plain['rms']
    assert fed['max'] < 0.5 * plain['max']

"""The dynamics node's fast contact-QP feedforward against its readable form (docs/decisions/live-driven-pace.md).

Reference: the readable chain the node ran before — ``body_kinematics_from_joints`` (thesis §3.2),
the checked ``assemble_blocks`` (§3.3.1), the surface normals at its foot points and
``solve_force_distribution('contact_qp')`` (DAQP on the reduced QP) — on online plans of the
driven goals (an arc, a turn in place, a crab) on the plane and on the sphere of radius 4 m, with
the driven runs' contact model (f_min 10 N). Where the fast path answers, every force, torque and
violation equals the readable one to 1e-9; where a contact row binds it declines and the readable
form decides: both happen.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import pytest

from octopod_ros.core import FOOT, Surface, assemble_blocks, build_model, default_params
from octopod_ros.core.control.fast_feedforward import contact_feedforward
from octopod_ros.core.control.fast_qp import FastQP
from octopod_ros.core.dynamics.contact_model import ContactModel
from octopod_ros.core.dynamics.contact_qp import solve_force_distribution
from octopod_ros.core.dynamics.walk_dynamics import walk_joints
from octopod_ros.core.kinematics.body import body_kinematics_from_joints
from octopod_ros.core.kinematics.frames import ModuleAccel, ModuleState, ModuleTwist
from octopod_ros.core.planning.commands import BodyCommand
from octopod_ros.core.planning.online import OnlineConfig, plan_online
from octopod_ros.core.planning.online_gait import OnlineGaitParams
from octopod_ros.core.planning.styles import gait_style

S = 1_000_000_000
SPHERE = 'sqrt(x**2 + y**2 + (z + 4)**2) - 4'
DRIVEN = ContactModel(f_min=10.0)  # octopod_ros.driven: every stance foot pushes with >= 10 N
COMMANDS = [BodyCommand(0, 0.075, 0.0, 0.1), BodyCommand(3 * S, 0.0, 0.0, 0.2), BodyCommand(5 * S, 0.0, 0.05, 0.0)]


@functools.cache
def case(surface: str) -> Any:
    robot = default_params(body_height=0.18) if surface == SPHERE else default_params()  # octopod_ros.driven
    model = build_model(robot)
    config = OnlineConfig(surface=surface, robot=robot, gait=OnlineGaitParams(gait=gait_style('balanced').gait))
    # 1.4 s of the crab (on the sphere leg 6 reaches its bound at 6.9 s); walk_joints reads the plan's fields
    plan: Any = plan_online(config, COMMANDS, 641)
    ik, rates = walk_joints(robot, plan)
    return model, plan, ik, rates, Surface(surface)


def _tick(surface: str, k: int) -> tuple[Any, ...]:
    model, plan, ik, rates, surf = case(surface)
    ms = ModuleState(x_c=plan.x[k], R=plan.R[k])
    tw = ModuleTwist(v_c=plan.v[k], omega=plan.omega[k])
    acc = ModuleAccel(a_c=plan.a[k], alpha=plan.alpha[k])
    return model, surf, ms, tw, acc, ik.theta[k], rates.theta_dot[k], rates.theta_ddot[k], plan.stance[k]


def _readable(model: Any, surf: Surface, ms: Any, tw: Any, acc: Any, q: Any, qd: Any, qdd: Any, stance: Any,
              contact: ContactModel, static: bool = False) -> Any:
    kin = body_kinematics_from_joints(model, ms, q, tw, qd, acc, qdd)
    blocks = assemble_blocks(model, kin, stance, static=static)
    return solve_force_distribution(blocks, 'contact_qp', surf.normal(kin.points[..., FOOT, :]), contact, warm=False)


@pytest.mark.parametrize('surface', ['z', SPHERE])
def test_fast_feedforward_equals_the_readable_contact_qp_or_declines(surface: str) -> None:
    optimum = FastQP()
    seen = {'fast': 0, 'declined': 0}
    for k in range(5, 641, 8):
        model, surf, ms, tw, acc, q, qd, qdd, stance = _tick(surface, k)
        for contact in (DRIVEN, ContactModel(f_min=60.0)):  # 60 N: the normal rows bind
            ref = _readable(model, surf, ms, tw, acc, q, qd, qdd, stance, contact)
            fast = contact_feedforward(model, optimum, ms, tw, acc, q, qd, qdd, stance, surf, contact)
            if fast is None:
                seen['declined'] += 1
                continue
            seen['fast'] += 1
            assert bool(ref.feasible) and bool(fast.feasible)
            for name in ('tau', 'F07', 'F12', 'x'):
                np.testing.assert_allclose(getattr(fast.solution, name), getattr(ref.solution, name), rtol=0,
                                           atol=1e-9, err_msg=f'{name} at tick {k}')
            np.testing.assert_allclose(fast.normal_violation, ref.normal_violation, rtol=0, atol=1e-9)
            np.testing.assert_allclose(fast.friction_violation, ref.friction_violation, rtol=0, atol=1e-9)
            assert float(fast.solution.residual) < 1e-8
    assert seen['fast'] > 60  # the usual tick of a driven walk (f_min 10 N)
    assert seen['declined'] > 5


def test_static_mode_and_kept_parts_give_the_same_answer() -> None:
    model, surf, ms, tw, acc, q, qd, qdd, stance = _tick('z', 300)
    ref = _readable(model, surf, ms, tw, acc, q, qd, qdd, stance, DRIVEN, static=True)
    warm = FastQP()
    first = contact_feedforward(model, warm, ms, tw, acc, q, qd, qdd, stance, surf, DRIVEN, static=True)
    again = contact_feedforward(model, warm, ms, tw, acc, q, qd, qdd, stance, surf, DRIVEN, static=True)
    cold = contact_feedforward(model, FastQP(), ms, tw, acc, q, qd, qdd, stance, surf, DRIVEN, static=True)
    assert first is not None and again is not None and cold is not None
    np.testing.assert_allclose(first.solution.tau, ref.solution.tau, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(first.solution.x, again.solution.x)  # a pure function of its keys
    np.testing.assert_array_equal(first.solution.x, cold.solution.x)


def test_a_non_finite_input_goes_to_the_readable_form() -> None:
    model, surf, ms, tw, acc, q, qd, qdd, stance = _tick('z', 300)
    bad = q.copy()
    bad[2, 1] = np.nan
    assert contact_feedforward(model, FastQP(), ms, tw, acc, bad, qd, qdd, stance, surf, DRIVEN) is None

"""Independent oracles for the octopod dynamics (test dependencies, never imported by the library).

* :mod:`.pinocchio_octopod`: tree model + RNEA with external constraint wrenches (Pinocchio 4.1);
  the minimum-norm joint wrenches over the tree's equilibrium set, same norm as the thesis.

Shared test inputs (built with the project's kinematics API, never with the dynamics under test):

* :func:`r1_case`: the reference pose R1 (docs/decisions/octopod-kinematics-reference-pose.md; flat ground, level
modules) or a tilted
  variant, at rest.
* :func:`walk_case`: the thesis walk (3 m, 40 s, 100 Hz) with its body kinematics, cached.

Virtual-work oracle: :func:`leg_potential`, the gravitational potential of one leg with the
five-bar closed by the kinematics' forward five-bar ([D], docs/decisions/octopod-dynamics-pinocchio-oracle.md: static
swing torques
τ2 = ∂V/∂θ6, τ3 = ∂V/∂θ19).
"""

from __future__ import annotations

import functools
from typing import Any, NamedTuple

import numpy as np

from octopod_ros.core.kinematics.body import body_kinematics
from octopod_ros.core.kinematics.fk import fivebar_side, fk_fivebar, joint_points
from octopod_ros.core.kinematics.frames import ModuleAccel, ModuleState, ModuleTwist, Ry, Rz, module_state
from octopod_ros.core.kinematics.ik import leg_ik
from octopod_ros.core.params import LEG_MODULE, THETA2, THETA6, THETA9, THETA12, THETA19, THETA21, default_params

R1_FEET = np.array([[0.06, 0.37, 0.0], [0.06, -0.37, 0.0], [-0.12, 0.28, 0.0], [-0.12, -0.28, 0.0],
                    [-0.26, 0.28, 0.0], [-0.26, -0.28, 0.0], [-0.44, 0.37, 0.0], [-0.44, -0.37, 0.0]])
# pose R1, docs/decisions/octopod-kinematics-reference-pose.md (L_s = 0.22)
R1_X = np.array([[0.0, 0.0, 0.20], [-0.44, 0.0, 0.20]])


class Case(NamedTuple):
    """One configuration: module states, IK and body kinematics (at rest unless noted)."""

    params: Any
    ms: ModuleState
    ik: Any
    bk: Any


def r1_case(params: Any = None, euler1: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Case:
    """Pose R1 (docs/decisions/octopod-kinematics-reference-pose.md) at rest; ``euler1`` tilts module 1 (R2 uses (0.03,
    −0.02, 0.05)).

    With a tilt, module 2 is placed so that the spherical joint stays consistent (its CG at
    ``p_s − R2 r_s2`` with R2 = R1).
    """
    p = default_params() if params is None else params
    eul = np.array([euler1, euler1], dtype=np.float64)
    ms = module_state(R1_X, eul)
    if any(euler1):
        p_s = ms.x_c[0] + ms.R[0] @ p.r_s[0]
        x2 = p_s - ms.R[1] @ p.r_s[1]
        ms = ModuleState(x_c=np.stack([ms.x_c[0], x2]), R=ms.R)
    ik = leg_ik(p, ms, R1_FEET)
    zero2, zero8 = np.zeros((2, 3)), np.zeros((8, 9))
    tw, ac = ModuleTwist(zero2, zero2), ModuleAccel(zero2, zero2)
    bk = body_kinematics(p, ms, ik, tw, zero8, ac, zero8)
    return Case(params=p, ms=ms, ik=ik, bk=bk)


class WalkCase(NamedTuple):
    """The default walk (the thesis example, text after Fig. 2.16: 3 m straight on a plane in 40 s), with kinematics."""

    params: Any
    plan: Any
    bk: Any
    ik: Any
    rates: Any


@functools.cache
def walk_case() -> WalkCase:
    """Thesis example walk (plan_walk defaults) and its kinematics, computed once per session."""
    from octopod_ros.core.dynamics.walk_dynamics import walk_joints
    from octopod_ros.core.planning.plan import plan_walk

    p = default_params()
    plan = plan_walk()
    ms = ModuleState(x_c=plan.x, R=plan.R)
    tw = ModuleTwist(v_c=plan.v, omega=plan.omega)
    ac = ModuleAccel(a_c=plan.a, alpha=plan.alpha)
    ik, rates = walk_joints(p, plan)
    bk = body_kinematics(p, ms, ik, tw, rates.theta_dot, ac, rates.theta_ddot)
    return WalkCase(params=p, plan=plan, bk=bk, ik=ik, rates=rates)


def leg_potential(p: Any, ms: ModuleState, theta: Any, leg: int, q6: float, q19: float) -> float:
    """Gravitational potential of bodies 3i..7i of ``leg`` (0-based) at actuated angles (θ6, θ19).

    The module pose and θ2 stay as given; θ21, θ9, θ12 follow from the forward five-bar on the
    assembly branch of ``theta`` (8, 9) (IK order); CGs are ``joint point + R_k c_k``.
    """
    theta = np.array(theta, dtype=np.float64)
    side = fivebar_side(p, theta)
    q6v, q19v = theta[:, THETA6].copy(), theta[:, THETA19].copy()
    q6v[leg], q19v[leg] = q6, q19
    fb = fk_fivebar(p, q6v, q19v, side)
    theta[:, THETA6], theta[:, THETA19] = q6v, q19v
    theta[:, THETA21], theta[:, THETA9], theta[:, THETA12] = fb.theta21, fb.theta9, fb.theta12
    pts = joint_points(p, ms, theta)[leg]
    R2 = ms.R[LEG_MODULE[leg]] @ Rz(theta[leg, THETA2])
    rots = [R2, R2 @ Ry(q6), R2 @ Ry(q19), R2 @ Ry(q6 + theta[leg, THETA9]),
            R2 @ Ry(q19 + theta[leg, THETA21])]
    z = [o[2] + (R @ c)[2] for o, R, c in zip(pts[:5], rots, p.geom.c[leg], strict=True)]  # hip, j6, j19, j9, j12
    return float(p.g * np.dot(p.geom.m[leg], z))

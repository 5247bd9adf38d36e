"""Fast path: the dynamics node's contact-QP feedforward of one tick, from the balance controller's fast paths.

The readable form is the dynamics node's batch call:
:func:`~octopod_ros.core.kinematics.body.body_kinematics_from_joints` (Silva Rico 2009, §3.2) →
:func:`~octopod_ros.core.dynamics.newton_euler.assemble_blocks` (§3.3.1, checked) → the contact QP
of :func:`~octopod_ros.core.dynamics.contact_qp.solve_contact_qp` (eq. 3.68's ½‖x‖² with the stance
feet's contact rows, solved by DAQP on the reduced QP), the normals taken from the surface at the
feet. On the usual tick of a driven walk no contact row binds and the QP's optimum is the
equality-constrained minimum of ½‖x‖², which :class:`~.fast_qp.FastQP` solves along the chain
tree and checks against every contact row (docs/decisions/octopod-control-balance-cost.md); with
the assembly's own kinematics (:func:`~.fast_kinematics.assembly_kinematics`: only the fields the
assembly reads), the unchecked assembly (``check=False``) and the feet by forward kinematics, a
tick costs ~0.7 ms instead of ~2.2 ms in a loop at a load of 4 (docs/decisions/live-driven-pace.md). Where the optimum
breaks a contact row, or an input is not finite, :func:`contact_feedforward` returns None and the
caller solves the tick the readable way, which decides (and reports what it finds).

Its results equal the readable form's to 1e-9 N and N m in every force and torque
(test/octopod_ros/core/control/test_fast_feedforward.py); the residual is that of the rows the
chain reduction leaves (:mod:`.fast_qp`), the readable one that of the whole system: both are
round-off.

# code      meaning                                                     unit   shape
# theta     joint angles (θ̇, θ̈ likewise) in IK order                  rad    (8, 9)
# stance    feet on the ground                                          —      (8,)
# normals   unit surface normals at the feet, world axes                —      (8, 3)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.types import F64

from ..dynamics.contact_model import ContactModel
from ..dynamics.contact_qp import ContactSolution
from ..dynamics.newton_euler import assemble_blocks
from ..dynamics.reduction import chain_reduction
from ..kinematics.fk import fk_foot
from ..kinematics.frames import ModuleAccel, ModuleState, ModuleTwist
from ..model import OctopodModel
from ..params import N_LEGS
from ..planning.surface import Surface
from .fast_kinematics import assembly_kinematics
from .fast_qp import FastQP

__all__ = ['contact_feedforward']


def contact_feedforward(model: OctopodModel, optimum: FastQP, ms: ModuleState, tw: ModuleTwist, acc: ModuleAccel,
                        theta: F64, theta_dot: F64, theta_ddot: F64, stance: NDArray[np.bool_], surface: Surface,
                        contact: ContactModel, static: bool = False) -> ContactSolution | None:
    """The contact QP's solution of one tick where its equality-constrained optimum keeps every
    contact row, else None (module docstring).

    Args:
        model: the robot model.
        optimum: the equality-constrained optimum with its kept parts (a pure function of its keys).
        ms, tw, acc: both modules' poses (2, 3) / (2, 3, 3), twists and accelerations, world axes.
        theta, theta_dot, theta_ddot: (8, 9) joint angles, rates and accelerations in IK order.
        stance: (8,) feet on the ground.
        surface: the walking surface (normals at the feet).
        contact: μ, f_min and the pyramid's faces.
        static: drop the inertial wrenches (§3.1.1).
    """
    inputs = (ms.x_c, ms.R, tw.v_c, tw.omega, acc.a_c, acc.alpha, theta, theta_dot, theta_ddot)
    if not all(np.isfinite(a).all() for a in inputs):  # the readable form names what is not
        return None
    kin = assembly_kinematics(model, ms, theta, tw, theta_dot, acc, theta_ddot)
    blocks = assemble_blocks(model, kin, stance, static=static, check=False)
    n = surface.normal(fk_foot(model, ms, theta))
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    if not (norm >= 1e-9).all():
        return None
    normals: F64 = n / norm
    opt = optimum.optimum(blocks, chain_reduction(blocks), normals, contact, None)
    if opt is None:
        return None
    # every contact row holds (FastQP checked them: R F07 ≤ h), so no condition is violated
    none = np.zeros(N_LEGS)
    return ContactSolution(solution=opt.solution, feasible=np.array(True), normal_violation=none,
                           friction_violation=none.copy(), messages=('',),
                           iterations=np.array(0, dtype=np.int64), warm=None)

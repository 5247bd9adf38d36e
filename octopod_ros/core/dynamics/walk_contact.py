"""A whole walk's force distribution with its contact report, and the friction each tick needs.

The per-sample solvers are in :mod:`.contact_qp` (the contact QP,
docs/decisions/octopod-dynamics-contact-qp.md) and :mod:`.min_norm` (the thesis, eq. 3.68); this
module runs them over every sample of a :class:`~octopod_ros.core.planning.plan.Plan`, in chunks,
with the normals of the plan's walking surface at its footholds; :func:`walk_required_mu` gives
the least friction coefficient every tick needs (:mod:`.required_mu`).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from ..kinematics.body import BodyKinematics
from ..params import OctopodParams
from .contact_model import ContactModel
from .contact_qp import ContactSolution, check_distribution, solve_contact_qp, solve_force_distribution
from .min_norm import DynamicsSolution
from .newton_euler import assemble_blocks
from .required_mu import RequiredMu, required_mu
from .walk_dynamics import WalkDynamics, walk_kinematics

__all__ = ['WalkContact', 'WalkFriction', 'plan_normals', 'walk_force_distribution', 'walk_required_mu']


class WalkContact(NamedTuple):
    """A whole walk's force distribution and its contact report (time = leading axis).

    Attributes:
        dynamics: torques and reactions of every sample (:class:`octopod_ros.core.WalkDynamics`).
        distribution: ``'min_norm'`` or ``'contact_qp'``.
        model: the contact conditions checked (and, for contact_qp, enforced).
        normals: (N, 8, 3) surface normals at the footholds.
        feasible, normal_violation, friction_violation, messages, iterations: as
            :class:`ContactSolution`, over the N samples.
    """

    dynamics: WalkDynamics
    distribution: str
    model: ContactModel
    normals: F64
    feasible: NDArray[np.bool_]
    normal_violation: F64
    friction_violation: F64
    messages: tuple[str, ...]
    iterations: NDArray[np.int64]


def plan_normals(plan: Any) -> F64:
    """(N, 8, 3) unit normals ∇F/‖∇F‖ of the plan's walking surface at its foot positions (eq. 4.7)."""
    normals: F64 = plan.config.surface.normal(plan.feet_p)
    return normals


def walk_force_distribution(params: OctopodParams, plan: Any, *, distribution: str = 'contact_qp',
                            static: bool = False, model: ContactModel | None = None, warm: bool = True,
                            body_kin: BodyKinematics | None = None, chunk: int = 500) -> WalkContact:
    """Torques and reactions of every sample of ``plan`` with the chosen force distribution.

    The contact QP runs along the walk in sample order, each solution's active set warm-starting
    the next sample (``warm``); the normals come from the plan's surface at the footholds.

    Args:
        params: robot description.
        plan: a :class:`octopod_ros.core.Plan` (``stance`` selects the 3.67 rows, ``config.surface``
            gives the normals).
        distribution: ``'contact_qp'`` (default here) or ``'min_norm'`` (the thesis, checked only).
        static: static analysis (no inertial wrenches).
        model: contact conditions (default :class:`ContactModel`()).
        warm: warm start along the walk.
        body_kin: precomputed kinematics of the plan (computed if None).
        chunk: samples per vectorised block.

    Raises:
        ParameterError: unknown distribution or chunk < 1.
        UnreachableError, BranchJumpError, SingularityError: from the kinematics or the solve.
    """
    check_distribution(distribution)
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        msg = f'chunk: expected an integer >= 1, got {chunk!r}'
        raise ParameterError(msg)
    model = ContactModel() if model is None else model
    kin = walk_kinematics(params, plan) if body_kin is None else body_kin
    stance = np.asarray(plan.stance, dtype=bool)
    t = np.asarray(plan.t, dtype=np.float64)
    normals = plan_normals(plan)
    parts: list[ContactSolution] = []
    state = None
    for start in range(0, t.size, chunk):
        sl = slice(start, min(t.size, start + chunk))
        blocks = assemble_blocks(params, BodyKinematics(*(np.asarray(f)[sl] for f in kin)), stance[sl],
                                 static=static)
        if distribution == 'contact_qp':
            part = solve_contact_qp(blocks, normals[sl], model, warm=warm, warm_start=state if warm else None,
                                    times=t[sl], first_index=start)
            state = part.warm
        else:
            part = solve_force_distribution(blocks, 'min_norm', normals[sl], model, times=t[sl], first_index=start)
        parts.append(part)
    sol = DynamicsSolution(*(np.concatenate(f, axis=0) for f in zip(*(p.solution for p in parts), strict=True)))
    dyn = WalkDynamics(t=t, stance=stance, static=static, tau=sol.tau, F07=sol.F07, F12=sol.F12,
                       residual=sol.residual, solution=sol)
    return WalkContact(
        dynamics=dyn, distribution=distribution, model=model, normals=normals,
        feasible=np.concatenate([p.feasible for p in parts]),
        normal_violation=np.concatenate([p.normal_violation for p in parts]),
        friction_violation=np.concatenate([p.friction_violation for p in parts]),
        messages=tuple(m for p in parts for m in p.messages),
        iterations=np.concatenate([p.iterations for p in parts]))


class WalkFriction(NamedTuple):
    """The least friction every tick of a plan needs (:func:`walk_required_mu`).

    Attributes:
        t: (N,) tick times [s].
        stance: (N, 8) the plan's stance.
        required: the per-tick :class:`~.required_mu.RequiredMu` (μ*, the whole-body bound, the
            ratio each foot uses at μ*).
    """

    t: F64
    stance: NDArray[np.bool_]
    required: RequiredMu

    @property
    def mu(self) -> F64:
        """(N,) μ* per tick."""
        return self.required.mu

    def summary(self, limit: float | None = None) -> str:
        """One line: the largest μ* with its tick, time and swinging legs (and ticks above ``limit``)."""
        k, worst = self.required.worst()
        swing = ', '.join(str(i + 1) for i in np.flatnonzero(~self.stance[k])) or 'none'
        above = '' if limit is None else f'; {int(np.count_nonzero(self.mu > limit))} ticks above mu = {limit:g}'
        return (f'plan needs mu >= {worst:.3f} ({self.required.cone} cone) at t = {self.t[k]:.3f} s '
                f'(tick {k}, legs {swing} swinging); median {float(np.median(self.mu)):.3f}{above}')


def walk_required_mu(params: OctopodParams, plan: Any, *, cone: str = 'pyramid', f_min: float = 0.0,
                     static: bool = False, body_kin: BodyKinematics | None = None, chunk: int = 500
                     ) -> WalkFriction:
    """μ* of every tick of ``plan`` (:func:`~.required_mu.required_mu` on its Newton–Euler system).

    Args:
        params: robot description.
        plan: a :class:`octopod_ros.core.Plan` (the normals come from its surface at the footholds).
        cone, f_min: as :func:`~.required_mu.required_mu`.
        static: the static analysis (no inertial wrenches).
        body_kin: precomputed kinematics of the plan (computed if None).
        chunk: samples per vectorised block.

    Raises:
        ParameterError: chunk < 1, an unknown cone or a bad f_min.
        UnreachableError, BranchJumpError, SingularityError: from the kinematics.
    """
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        msg = f'chunk: expected an integer >= 1, got {chunk!r}'
        raise ParameterError(msg)
    kin = walk_kinematics(params, plan) if body_kin is None else body_kin
    stance = np.asarray(plan.stance, dtype=bool)
    normals = plan_normals(plan)
    parts = []
    for start in range(0, stance.shape[0], chunk):
        sl = slice(start, min(stance.shape[0], start + chunk))
        blocks = assemble_blocks(params, BodyKinematics(*(np.asarray(f)[sl] for f in kin)), stance[sl], static=static)
        parts.append(required_mu(blocks, normals[sl], cone=cone, f_min=f_min))
    req = RequiredMu(mu=np.concatenate([p.mu for p in parts]), lower=np.concatenate([p.lower for p in parts]),
                     ratio=np.concatenate([p.ratio for p in parts]), cone=cone)
    return WalkFriction(t=np.asarray(plan.t, dtype=np.float64), stance=stance, required=req)

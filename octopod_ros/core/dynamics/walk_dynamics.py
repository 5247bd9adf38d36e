"""Inverse dynamics over a whole walk: torques and reactions at every plan sample (Silva Rico 2009, §3.3).

Pipeline per sample (vectorised over the time axis, in chunks): leg IK (§2.2) → rates and
accelerations (§2.3–2.4) → body kinematics (§3.2) → Newton–Euler blocks (§3.3.1–3.3.2) →
minimum-norm solution (Appendix D). The static and the dynamic problem share A, so
:func:`walk_dynamics_both` eliminates it once for both right-hand sides
(docs/decisions/octopod-dynamics-system-layout.md, docs/decisions/octopod-dynamics-walk-batch.md).

# code      thesis        meaning                                            unit   shape
# t         t             sample times (plan.t)                               s      (N,)
# stance    —             True = foot on the ground (3.67 rows for False)     —      (N, 8)
# tau       τ1i..τ3i      actuator torques on θ2, θ6, θ19                     N m    (N, 8, 3)
# F07       F_07,i        ground → foot forces, world axes                    N      (N, 8, 3)
# F12       F_12          module 1 → module 2 force, axes of c1               N      (N, 3)
# residual  ‖Ax − b‖      per-sample residual                                 mixed  (N,)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64, Bool

from ..kinematics.body import BodyKinematics, body_kinematics
from ..kinematics.frames import ModuleAccel, ModuleState, ModuleTwist
from ..kinematics.ik import LegIK, leg_ik
from ..kinematics.rates import LegRates, leg_rates_accelerations
from ..model import OctopodModel, as_model
from ..params import OctopodParams
from ..planning.plan import Plan
from .min_norm import DynamicsSolution, solve_min_norm_many
from .newton_euler import assemble_blocks, assemble_rhs

__all__ = ['StaticAndDynamic', 'WalkDynamics', 'walk_dynamics', 'walk_dynamics_both', 'walk_joints',
           'walk_kinematics']


class WalkDynamics(NamedTuple):
    """Dynamics of every sample of a plan (time = leading axis).

    Attributes:
        t: (N,) sample times [s].
        stance: (N, 8) stance mask used.
        static: True for the static analysis (no inertial wrenches).
        tau: (N, 8, 3) actuator torques (τ1, τ2, τ3) [N m].
        F07: (N, 8, 3) foot forces, world axes [N].
        F12: (N, 3) inter-module force, axes of c1 [N].
        residual: (N,) ‖A x − b‖.
        solution: the full :class:`DynamicsSolution` (every joint wrench, x (N, 342)).
    """

    t: F64
    stance: Bool
    static: bool
    tau: F64
    F07: F64
    F12: F64
    residual: F64
    solution: DynamicsSolution


class StaticAndDynamic(NamedTuple):
    """The static and the dynamic analysis of the same walk (:func:`walk_dynamics_both`)."""

    static: WalkDynamics
    dynamic: WalkDynamics


def walk_joints(model: OctopodModel | OctopodParams, plan: Plan) -> tuple[LegIK, LegRates]:
    """Joint angles, rates and accelerations of every plan sample: ``leg_ik`` along the trajectory,
    then ``leg_rates_accelerations``.

    Args:
        model: the robot model or its description.
        plan: a :class:`~octopod_ros.core.planning.plan.Plan` (x, v, a, R, omega, alpha (N, 2, ·),
            feet_p/v/a (N, 8, 3)).
    """
    model = as_model(model)
    ik = leg_ik(model, ModuleState(x_c=plan.x, R=plan.R), plan.feet_p, trajectory=True)
    rates = leg_rates_accelerations(model, ik, ModuleTwist(v_c=plan.v, omega=plan.omega), plan.feet_v,
                                    ModuleAccel(a_c=plan.a, alpha=plan.alpha), plan.feet_a)
    return ik, rates


def walk_kinematics(model: OctopodModel | OctopodParams, plan: Plan) -> BodyKinematics:
    """Body kinematics of every plan sample: :func:`walk_joints` → ``body_kinematics``.

    Args:
        model: the robot model or its description.
        plan: a :class:`~octopod_ros.core.planning.plan.Plan` (x, v, a, R, omega, alpha (N, 2, ·),
            feet_p/v/a (N, 8, 3)).
    """
    model = as_model(model)
    ik, rates = walk_joints(model, plan)
    return body_kinematics(model, ModuleState(x_c=plan.x, R=plan.R), ik, ModuleTwist(v_c=plan.v, omega=plan.omega),
                           rates.theta_dot, ModuleAccel(a_c=plan.a, alpha=plan.alpha), rates.theta_ddot)


def _slice_kin(kin: BodyKinematics, sl: slice | int) -> BodyKinematics:
    """The samples ``sl`` of batch kinematics (an int gives one sample, without the time axis)."""
    return BodyKinematics(**{name: np.asarray(value)[sl] for name, value in kin._asdict().items()})


def _concat(parts: list[DynamicsSolution]) -> DynamicsSolution:
    """Chunks of solutions joined along the time axis."""
    return DynamicsSolution(**{name: np.concatenate([getattr(p, name) for p in parts], axis=0)
                               for name in DynamicsSolution._fields})


def _walk(t: F64, stance: Bool, static: bool, sol: DynamicsSolution) -> WalkDynamics:
    return WalkDynamics(t=t, stance=stance, static=static, tau=sol.tau, F07=sol.F07, F12=sol.F12,
                        residual=sol.residual, solution=sol)


def _chunks(n: int, chunk: int) -> list[slice]:
    """Consecutive slices of at most ``chunk`` samples covering 0..n-1.

    Raises:
        ParameterError: chunk < 1.
    """
    if chunk < 1:
        msg = f'chunk: expected >= 1, got {chunk!r}'
        raise ParameterError(msg)
    return [slice(start, min(n, start + chunk)) for start in range(0, n, chunk)]


def walk_dynamics_both(model: OctopodModel | OctopodParams, plan: Plan, *, body_kin: BodyKinematics | None = None,
                       weights: ArrayLike | None = None, refine: bool = False,
                       chunk: int = 1000) -> StaticAndDynamic:
    """Static and dynamic dynamics of a whole plan, one elimination of A per sample.

    Args:
        model: the robot model or its description.
        plan: motion plan (see :func:`walk_kinematics`); ``plan.stance`` (N, 8) selects the 3.67 rows.
        body_kin: precomputed kinematics of the plan (computed if None).
        weights: optional (342,) weighted norm (extension, see :mod:`.min_norm`).
        refine: one step of iterative refinement.
        chunk: samples per vectorised block (memory bound: ~30 kB per sample).

    Returns:
        StaticAndDynamic ``(static, dynamic)``.

    Raises:
        ParameterError: chunk < 1.
        UnreachableError, BranchJumpError, SingularityError: from the kinematics or the solve.
    """
    model = as_model(model)
    stance = np.asarray(plan.stance, dtype=bool)
    chunks = _chunks(stance.shape[0], chunk)
    kin = walk_kinematics(model, plan) if body_kin is None else body_kin
    st_parts, dy_parts = [], []
    for sl in chunks:
        k = _slice_kin(kin, sl)
        blocks = assemble_blocks(model, k, stance[sl], static=False)
        st, dy = solve_min_norm_many(blocks, [assemble_rhs(model, k, static=True), (blocks.b_mod, blocks.b_leg)],
                                     weights=weights, refine=refine)
        st_parts.append(st)
        dy_parts.append(dy)
    t = np.asarray(plan.t, dtype=np.float64)
    return StaticAndDynamic(static=_walk(t, stance, True, _concat(st_parts)),
                            dynamic=_walk(t, stance, False, _concat(dy_parts)))


def walk_dynamics(model: OctopodModel | OctopodParams, plan: Plan, *, static: bool,
                  body_kin: BodyKinematics | None = None, weights: ArrayLike | None = None,
                  refine: bool = False, chunk: int = 1000) -> WalkDynamics:
    """Torques and reactions at every sample of ``plan`` (static or dynamic analysis).

    Args: as :func:`walk_dynamics_both`, plus ``static`` (True: no inertial wrenches).

    Returns:
        WalkDynamics with leading axis N = len(plan.t).
    """
    model = as_model(model)
    stance = np.asarray(plan.stance, dtype=bool)
    chunks = _chunks(stance.shape[0], chunk)
    kin = walk_kinematics(model, plan) if body_kin is None else body_kin
    parts = []
    for sl in chunks:
        blocks = assemble_blocks(model, _slice_kin(kin, sl), stance[sl], static=static)
        parts.append(solve_min_norm_many(blocks, [(blocks.b_mod, blocks.b_leg)], weights=weights,
                                         refine=refine)[0])
    return _walk(np.asarray(plan.t, dtype=np.float64), stance, static, _concat(parts))

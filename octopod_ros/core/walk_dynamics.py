"""Inverse dynamics over a whole walk: torques and reactions at every plan sample (spec §4.7, §9 step 10).

Pipeline per sample (vectorised over the time axis, in chunks): leg IK (§2) → rates and
accelerations (§3) → body kinematics (§4.4) → Newton–Euler blocks (§4.3–4.6) → minimum-norm
solution (§4.7). The static and the dynamic problem share A, so :func:`walk_dynamics_both`
factors it once for both right-hand sides.

# code      thesis        meaning                                            unit   shape
# t         t             sample times (plan.t)                               s      (N,)
# stance    —             True = foot on the ground (3.67 rows for False)     —      (N, 8)
# tau       τ1i..τ3i      actuator torques on θ2, θ6, θ19                     N m    (N, 8, 3)
# F07       F_07,i        ground → foot forces, world axes                    N      (N, 8, 3)
# F12       F_12          module 1 → module 2 force, axes of c1               N      (N, 3)
# residual  ‖Ax − b‖      per-sample residual                                 mixed  (N,)
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ParameterError

from .body import BodyKinematics, body_kinematics
from .frames import ModuleAccel, ModuleState, ModuleTwist
from .ik import leg_ik
from .min_norm import DynamicsSolution, solve_min_norm_many
from .newton_euler import assemble_blocks, assemble_rhs
from .params import OctopodParams
from .rates import leg_rates_accelerations

F64 = NDArray[np.float64]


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
    stance: NDArray[np.bool_]
    static: bool
    tau: F64
    F07: F64
    F12: F64
    residual: F64
    solution: DynamicsSolution


def walk_kinematics(params: OctopodParams, plan: Any) -> BodyKinematics:
    """Body kinematics of every plan sample: ``leg_ik`` (trajectory) → rates → ``body_kinematics``.

    Args:
        params: robot description.
        plan: a :class:`octopod_ros.core.plan.Plan` (x, v, a, R, omega, alpha (N, 2, ·), feet_p/v/a
            (N, 8, 3)).
    """
    ms = ModuleState(x_c=plan.x, R=plan.R)
    tw = ModuleTwist(v_c=plan.v, omega=plan.omega)
    ac = ModuleAccel(a_c=plan.a, alpha=plan.alpha)
    ik = leg_ik(params, ms, plan.feet_p, trajectory=True)
    rates = leg_rates_accelerations(params, ik, tw, plan.feet_v, ac, plan.feet_a)
    return body_kinematics(params, ms, ik, tw, rates.theta_dot, ac, rates.theta_ddot)


def _slice_kin(kin: BodyKinematics, sl: slice) -> BodyKinematics:
    return BodyKinematics(*(np.asarray(f)[sl] for f in kin))


def _concat(parts: list[DynamicsSolution]) -> DynamicsSolution:
    return DynamicsSolution(*(np.concatenate(f, axis=0) for f in zip(*parts, strict=True)))


def _wrap(t: F64, stance: NDArray[np.bool_], static: bool, sol: DynamicsSolution) -> WalkDynamics:
    return WalkDynamics(t=t, stance=stance, static=static, tau=sol.tau, F07=sol.F07, F12=sol.F12,
                        residual=sol.residual, solution=sol)


def _chunks(params: OctopodParams, plan: Any, body_kin: BodyKinematics | None, chunk: int
            ) -> tuple[BodyKinematics, NDArray[np.bool_], list[slice]]:
    """Body kinematics of the walk (computed unless given), its stance mask and the sample chunks.

    Raises:
        ParameterError: chunk < 1.
    """
    if chunk < 1:
        msg = f'chunk: expected >= 1, got {chunk!r}'
        raise ParameterError(msg)
    kin = walk_kinematics(params, plan) if body_kin is None else body_kin
    stance = np.asarray(plan.stance, dtype=bool)
    n = stance.shape[0]
    return kin, stance, [slice(start, min(n, start + chunk)) for start in range(0, n, chunk)]


def walk_dynamics_both(params: OctopodParams, plan: Any, *, body_kin: BodyKinematics | None = None,
                       weights: ArrayLike | None = None, refine: bool = False,
                       chunk: int = 1000, method: str = 'tree') -> tuple[WalkDynamics, WalkDynamics]:
    """Static and dynamic dynamics of a whole plan, one factorisation of A per sample.

    Args:
        params: robot description.
        plan: motion plan (see :func:`walk_kinematics`); ``plan.stance`` (N, 8) selects the 3.67 rows.
        body_kin: precomputed kinematics of the plan (computed if None).
        weights: optional (342,) weighted norm (extension, see :mod:`.min_norm`).
        refine: one step of iterative refinement.
        chunk: samples per vectorised block (memory bound: ~30 kB per sample).
        method: block solver, 'tree' (default) or 'schur' (see :mod:`.min_norm`).

    Returns:
        (static, dynamic) WalkDynamics.

    Raises:
        ParameterError: chunk < 1.
        UnreachableError, BranchJumpError, SingularityError: from the kinematics or the solve.
    """
    kin, stance, chunks = _chunks(params, plan, body_kin, chunk)
    st_parts, dy_parts = [], []
    for sl in chunks:
        k = _slice_kin(kin, sl)
        blocks = assemble_blocks(params, k, stance[sl], static=False)
        rhs_static = assemble_rhs(params, k, static=True)
        st, dy = solve_min_norm_many(blocks, [rhs_static, (blocks.b_mod, blocks.b_leg)],
                                     weights=weights, refine=refine, method=method)
        st_parts.append(st)
        dy_parts.append(dy)
    t = np.asarray(plan.t, dtype=np.float64)
    return (_wrap(t, stance, True, _concat(st_parts)), _wrap(t, stance, False, _concat(dy_parts)))


def walk_dynamics(params: OctopodParams, plan: Any, *, static: bool, body_kin: BodyKinematics | None = None,
                  weights: ArrayLike | None = None, refine: bool = False, chunk: int = 1000,
                  method: str = 'tree') -> WalkDynamics:
    """Torques and reactions at every sample of ``plan`` (static or dynamic analysis, spec §4.7).

    Args: as :func:`walk_dynamics_both`, plus ``static`` (True: no inertial wrenches).

    Returns:
        WalkDynamics with leading axis N = len(plan.t).
    """
    kin, stance, chunks = _chunks(params, plan, body_kin, chunk)
    parts = []
    for sl in chunks:
        blocks = assemble_blocks(params, _slice_kin(kin, sl), stance[sl], static=static)
        parts.append(solve_min_norm_many(blocks, [(blocks.b_mod, blocks.b_leg)], weights=weights,
                                         refine=refine, method=method)[0])
    return _wrap(np.asarray(plan.t, dtype=np.float64), stance, static, _concat(parts))

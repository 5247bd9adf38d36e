"""The balance controller's QP: the thesis' Newton–Euler system at the measured configuration.

Silva Rico 2009, §3.3: the 309 × 342 system A x = b of the robot, here assembled at the *measured*
module poses, twists and feet (not the plan's), with b affine in the modules' accelerations
ν = (a₁, α₁, α₂) (:mod:`.task`). On the chain reduction of the contact QP
(:mod:`octopod_ros.core.dynamics.contact_qp`: z = (u₁..u₈, F₁₂), 28 equality rows
``A_eq z = b_eq(ν)``) the controller solves two QPs per tick [D] — legged_control's weighted WBC
and MIT Cheetah's balance QP with the thesis' force objective:

1. **the contact QP at ν_d** — ``minimise ½ zᵀHz + f(ν_d)ᵀz`` (the thesis' ½‖x‖², eq. 3.68) subject
   to ``A_eq z = b_eq(ν_d)``, every stance foot inside its pyramid at μ_ctrl with n·F ≥ f_min, and
   |τ| ≤ τ_max. Where it is feasible (the usual case) its torques are the answer, so with the
   measured state equal to the plan's and no error the controller returns the plan's contact-QP
   torques;
2. otherwise **the closest feasible motion**: ``minimise ½ ‖δν‖²_W + ε(½ zᵀHz + f(ν_d)ᵀz)`` over
   (z, δν) with ``A_eq z = b_eq(ν_d) + B δν`` and the same inequalities (the motion is relaxed,
   never the cone: legged_control's and Cheetah's choice), then (1) at ν* = ν_d + δν*. B = ∂b_eq/∂ν
   is exact: b is affine in ν at fixed state, so B is the difference of the reduced right-hand
   sides at ν_d + e_k and ν_d (nine more right-hand sides of the same reduction).

If even (2) has no solution (e.g. torque limits no motion respects) the tick is reported
``'infeasible'`` and the contact QP's least-violation distribution at ν_d is used.

# code      meaning                                                        unit   shape
# z         free unknowns of the reduced system (u₁..u₈, F₁₂ force)         mixed  (n_z,)
# tau       actuator torques θ2, θ6, θ19 per leg                            N m    (8, 3)
# F07       ground → foot forces, world axes                               N      (8, 3)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from closed_chain_sim.core.types import F64

from ..dynamics.contact_model import ContactModel
from ..dynamics.contact_qp import solve_contact_qp
from ..dynamics.contact_reduced import ReducedQP, daqp_solve, reduced_qp
from ..dynamics.min_norm import DynamicsSolution, checked_solution
from ..dynamics.newton_euler import MY, T13, T34, T35, NEBlocks, NERhs
from ..dynamics.reduced_cache import ReducedQPCache
from ..dynamics.reduction import N_U, ChainReduction, chain_reduction, sum_per_module
from ..params import N_LEGS
from .fast_qp import FastQP

__all__ = ['STATUSES', 'QPCache', 'QPSolution', 'TorqueRows', 'solve_balance_qp', 'torque_rows']

STATUSES = ('ok', 'relaxed', 'infeasible')
"""``'ok'``: the contact QP at ν_d; ``'relaxed'``: at the closest feasible ν*; ``'infeasible'``: neither."""

_OPTIMAL = 1
_EPS = 1e-4  # weight of the force norm beside ‖δν‖²_W in the relaxation (keeps z strictly convex)
_TAU_ROWS = np.array([6 * T13 + 5, 6 * T34 + MY, 6 * T35 + MY])  # τ1, τ2, τ3 in x_i (Mz of F_T13, My of F_T34, F_T35)


class TorqueRows(NamedTuple):
    """τ = T z + t of the reduced system (24 rows, leg-major θ2, θ6, θ19), t one column per rhs."""

    T: F64  # (24, n_z)
    t: F64  # (24, r)


def torque_rows(red: ChainReduction, u_cols: NDArray[np.intp], n_z: int) -> TorqueRows:
    """The 24 torques as affine functions of z, from one sample's reduction (leading axis 1)."""
    r = red.t.shape[-1]
    T = np.zeros((3 * N_LEGS, n_z))
    t = np.empty((3 * N_LEGS, r))
    leg_of = u_cols // N_U
    for i in range(N_LEGS):
        cols = np.flatnonzero(leg_of == i)
        own = u_cols[cols] - N_U * i
        T[3 * i:3 * i + 3, cols] = red.T[0, i][_TAU_ROWS][:, own]
        t[3 * i:3 * i + 3] = red.t[0, i][_TAU_ROWS]
    return TorqueRows(T=T, t=t)


class QPSolution(NamedTuple):
    """What :func:`solve_balance_qp` found.

    Attributes:
        status: one of :data:`STATUSES`.
        solution: the distribution (every joint wrench, τ, F07) at the motion it realises.
        delta_nu: (9,) ν* − ν_d (0 unless relaxed).
        active: (8,) stance feet with a friction face active (at the cone's edge) in the solution.
        iterations: DAQP iterations of the solves.
        message: '' for 'ok', else what was relaxed or why nothing was feasible.
    """

    status: str
    solution: DynamicsSolution
    delta_nu: F64
    active: NDArray[np.bool_]
    iterations: int
    message: str


class QPCache:
    """The fast paths of the balance QP kept by a controller (pure functions of their keys: the
    same bits with or without them): the equality-constrained optimum (:class:`~.fast_qp.FastQP`)
    and the QP's matrices per stance pattern (:class:`~..dynamics.reduced_cache.ReducedQPCache`)."""

    def __init__(self) -> None:
        self.optimum = FastQP()
        self.matrices = ReducedQPCache()


def _inequalities(qp: ReducedQP, tau: TorqueRows | None, tau_max: float | None, column: int
                  ) -> tuple[F64, F64]:
    """(G, h) of ``G z ≤ h``: the contact rows, then ±τ ≤ τ_max for right-hand side ``column``."""
    if tau_max is None or tau is None:
        return qp.C[0], qp.d
    G = np.concatenate([qp.C[0], tau.T, -tau.T])
    t = tau.t[:, column]
    return G, np.concatenate([qp.d, tau_max - t, tau_max + t])


def _solve(H: F64, f: F64, A_eq: F64, b_eq: F64, G: F64, h: F64) -> tuple[F64 | None, int]:
    z, flag, _, iters = daqp_solve(H, f, np.concatenate([A_eq, G]), np.concatenate([b_eq, h]),
                                   np.concatenate([b_eq, np.full(h.size, -np.inf)]), A_eq.shape[0], None)
    return (z if flag == _OPTIMAL else None), iters


def _active_feet(qp: ReducedQP, z: F64, stance: NDArray[np.bool_], tol: float = 1e-6) -> NDArray[np.bool_]:
    """Stance feet with a friction face of the pyramid active (row value within ``tol`` N of 0)."""
    rows = qp.C[0] @ z - qp.d
    k1 = qp.C.shape[1] // max(int(stance.sum()), 1)
    per_foot = rows.reshape(-1, k1)[:, 1:].max(axis=1) >= -tol
    out = np.zeros(N_LEGS, dtype=bool)
    out[np.flatnonzero(stance)] = per_foot
    return out


def _reduced_rhs(red: ChainReduction) -> tuple[F64, F64]:
    """(b_eq (r, 28), f-part Tᵢᵀtᵢ (r, 8, 12)) of every right-hand side of a one-sample reduction."""
    passive = red.passive[0]  # (8, 2, 12 + r)
    b_passive = -passive[:, :, N_U:]  # (8, 2, r)
    b_mod = red.b_mod[0] - sum_per_module(red.Ht[0], 2).reshape(12, -1)  # (12, r)
    b_eq = np.concatenate([b_passive.reshape(2 * N_LEGS, -1), b_mod], axis=0).T  # (r, 28)
    gram_t = np.swapaxes(red.T[0], -1, -2) @ red.t[0]  # (8, 12, r)
    return b_eq, np.moveaxis(gram_t, -1, 0)


def _f_of(ft: F64, u_cols: NDArray[np.intp], n_z: int) -> F64:
    """The linear term f (n_z,) of the thesis norm from Tᵢᵀtᵢ (8, 12) of one right-hand side."""
    f = np.zeros(n_z)
    f[:u_cols.size] = ft.reshape(-1)[u_cols]
    return f


def solve_balance_qp(blocks: NEBlocks, normals: F64, model: ContactModel, *, tau_max: float | None,
                     rhs_nu: list[NERhs] | None = None, weights: F64 | None = None,
                     cache: QPCache | None = None) -> QPSolution:
    """The module docstring's QP (1), and (2) when (1) is infeasible and ``rhs_nu`` is given.

    Args:
        blocks: the system at the measured configuration and ν_d (no leading axis).
        normals: (8, 3) unit ground normals at the feet.
        model: the cones (μ_ctrl, f_min, faces).
        tau_max: |τ| limit [N m] or None.
        rhs_nu: the right-hand sides at ν_d + e_k, k = 1..9 (for the relaxation); None: no relaxation.
        weights: (9,) diagonal of W in ‖δν‖²_W.
        cache: the fast paths of QP (1) (:class:`QPCache`: its equality-constrained optimum along the
            chain tree first, :mod:`.fast_qp`; the QP's matrices from
            :class:`~..dynamics.reduced_cache.ReducedQPCache`; tested equal to the readable forms);
            None: the readable ``reduced_qp`` and DAQP.

    Returns:
        :class:`QPSolution`.

    Raises:
        SingularityError: A x = b cannot hold (no foot on the ground), as for the contact QP.
    """
    alone = None
    if cache is not None and rhs_nu is None:
        # the first right-hand side (ν_d): where no inequality binds, the equality-constrained optimum
        alone = chain_reduction(blocks)  # the sample without a leading axis (the same numbers)
        opt = cache.optimum.optimum(blocks, alone, normals, model, tau_max)
        if opt is not None:
            return QPSolution(status='ok', solution=opt.solution, delta_nu=np.zeros(9), active=opt.active,
                              iterations=0, message='')
    one = NEBlocks._make(np.asarray(a)[None] for a in blocks)
    rhs0 = NERhs(one.b_mod[0], one.b_leg[0])
    rhs = [rhs0] if rhs_nu is None else [rhs0, *rhs_nu]
    red = (chain_reduction(one, [NERhs(r.b_mod[None], r.b_leg[None]) for r in rhs]) if alone is None
           else ChainReduction._make(a[None] for a in alone))
    qp = reduced_qp(one, red, normals[None], model) if cache is None else cache.matrices.reduced_qp(
        one, red, normals, model)
    n_z = qp.H.shape[-1]
    tau = torque_rows(red, qp.u_cols, n_z) if tau_max is not None else None
    stance = one.stance[0]
    G, h = _inequalities(qp, tau, tau_max, 0)
    z, iters = _solve(qp.H[0], qp.f[0], qp.A_eq[0], qp.b_eq[0], G, h)
    delta = np.zeros(9)
    status, message, column_t = 'ok', '', red.t[0, ..., 0:1]
    if z is None and rhs_nu is not None:
        b_eq, ft = _reduced_rhs(red)
        B = (b_eq[1:] - b_eq[0]).T  # (28, 9)
        F = np.stack([_f_of(ft[k], qp.u_cols, n_z) - qp.f[0] for k in range(1, len(rhs))], axis=1)  # (n_z, 9)
        W = np.ones(9) if weights is None else weights
        # stage 2 of the module docstring: (z, δν), A_eq z − B δν = b_eq(ν_d)
        H1 = np.zeros((n_z + 9, n_z + 9))
        H1[:n_z, :n_z] = _EPS * qp.H[0]
        H1[n_z:, n_z:] = np.diag(W)
        f1 = np.concatenate([_EPS * qp.f[0], np.zeros(9)])
        A1 = np.concatenate([qp.A_eq[0], -B], axis=1)
        G1 = np.concatenate([G, np.zeros((G.shape[0], 9))], axis=1)
        if tau is not None:  # τ(ν) = T z + t(ν_d) + (∂t/∂ν) δν
            dt = (tau.t[:, 1:] - tau.t[:, :1])
            n_c = qp.C.shape[1]
            G1[n_c:n_c + 24, n_z:] = dt
            G1[n_c + 24:, n_z:] = -dt
        y, more = _solve(H1, f1, A1, qp.b_eq[0], G1, h)
        iters += more
        if y is not None:
            delta = y[n_z:]
            h2 = h.copy()
            if tau is not None:
                t_star = tau.t[:, 0] + (tau.t[:, 1:] - tau.t[:, :1]) @ delta
                h2 = np.concatenate([qp.d, tau_max - t_star, tau_max + t_star])  # type: ignore[operator]
            z, more = _solve(qp.H[0], qp.f[0] + F @ delta, qp.A_eq[0], qp.b_eq[0] + B @ delta, G, h2)
            iters += more
            if z is None:  # the relaxation's own z satisfies the rows: use it
                z = y[:n_z]
            status = 'relaxed'
            message = f'motion relaxed by |delta nu|_W = {float(np.sqrt(delta @ (W * delta))):.3g}'
            t_all = red.t[0]  # (8, 42, r)
            column_t = t_all[..., 0:1] + (t_all[..., 1:] - t_all[..., :1]) @ delta[:, None]
    if z is None:
        return _infeasible(one, normals, model, iters)
    U = np.zeros((1, N_LEGS * N_U))
    U[0, qp.u_cols] = z[:qp.u_cols.size]
    F12 = np.zeros((1, 6, 1))
    F12[0, :3, 0] = z[qp.u_cols.size:]
    red_star = ChainReduction(Tt=np.concatenate([red.T[:1], column_t[None]], axis=-1), HT=red.HT[:1],
                              Ht=red.Ht[:1, ..., :1], b_mod=red.b_mod[:1, :, :1])
    x = red_star.unknowns(U.reshape(1, N_LEGS, N_U, 1), F12, one.mask)[..., 0]
    b_star = _rhs_at(rhs, delta)
    sol = checked_solution(blocks, x[0], b_star, where='balance QP')
    return QPSolution(status=status, solution=sol, delta_nu=delta, active=_active_feet(qp, z, stance),
                      iterations=iters, message=message)


def _rhs_at(rhs: list[NERhs], delta: F64) -> NERhs:
    """The right-hand side at ν_d + δν (affine in ν)."""
    if len(rhs) == 1:
        return rhs[0]
    b_mod = rhs[0].b_mod + sum((r.b_mod - rhs[0].b_mod) * d for r, d in zip(rhs[1:], delta, strict=True))
    b_leg = rhs[0].b_leg + sum((r.b_leg - rhs[0].b_leg) * d for r, d in zip(rhs[1:], delta, strict=True))
    return NERhs(b_mod, b_leg)


def _infeasible(one: NEBlocks, normals: F64, model: ContactModel, iters: int) -> QPSolution:
    """Neither QP feasible: the contact QP's least-violation distribution at ν_d, reported."""
    res = solve_contact_qp(NEBlocks._make(a[0] for a in one), normals, model, warm=False, first_index=None)
    return QPSolution(status='infeasible', solution=res.solution, delta_nu=np.zeros(9),
                      active=np.zeros(N_LEGS, dtype=bool), iterations=iters + int(res.iterations),
                      message=res.messages[0] or 'no distribution within the torque limits')


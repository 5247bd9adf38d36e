"""Contact-feasible force distribution of the octopod (an extension, not thesis behaviour).

The thesis resolves the redundancy of its Newton–Euler system (Silva Rico 2009, eqs. 3.61–3.68,
Appendix D) by the minimum-norm solution, which may ask a stance foot to *pull* on the ground
(§4.7; docs/decisions/octopod-dynamics-minimum-norm.md). ``force_distribution = 'contact_qp'`` keeps the same
equations and the same objective and adds what a ground can supply, per stance foot i [D]::

    minimise   ½ ‖x‖²                                   (342 components, unit weights: eq. 3.68)
    subject to A x = b                                  (all 303 + 3 s rows, no relaxation)
               n_i · F_07,i ≥ f_min                     (unilateral contact: the ground only pushes)
               e_ij · F_07,i ≤ μ cos(π/k) n_i · F_07,i,  j = 0..k−1   (friction pyramid, inscribed)

``F_07,i`` is the wrench the ground (body "0") exerts on foot body 7i, in world axes at the foot
tip (docs/decisions/octopod-dynamics-body-equations.md: every joint wrench is the one the proximal body exerts on
the distal body), so pushing is ``n_i · F_07,i > 0`` with ``n_i`` the unit surface normal
∇F/‖∇F‖ at the foothold (the side the body stands on); the conditions and the pyramid are those
of :mod:`.contact_model` (inscribed in the cone, so a solution inside the pyramid is inside the
true cone; k = 4 is MuJoCo's pyramidal cone).

Structure (docs/decisions/octopod-dynamics-tree-solver.md) [D] (:mod:`.contact_reduced`): the
same chain reduction as the minimum-norm solver (:mod:`.reduction`): the seven wrenches of chain i
are affine in u_i = (F_57, F_07), ``x_i = T_i u_i + t_i``, which satisfies the 30 body rows of
the chain for every u_i. What is left of ``A x = b`` is two passive rows per chain (My of F_46 and
F_67) and the 12 module rows; the constrained components of u (My of F_57, the foot moments, the
force of a swing foot, the moments of F_12) are left out. The QP over the free components
``z = (u_1, …, u_8, F_12 force)`` — 61 variables with two swing legs, 67 with all feet down — has
the Hessian ``blockdiag(T_iᵀ T_i, I₃)`` (≥ I, since u_i's own rows of T_i are the identity), 28
equality rows and (k + 1) rows per stance foot: a small dense QP, solved per sample with DAQP
(dual active set; docs/decisions/octopod-dynamics-contact-qp.md compares the solvers). Where the
minimum-norm solution already satisfies the contact conditions it is the QP's optimum, so both
agree.

Infeasibility is an answer: when no distribution satisfies the conditions (e.g. μ too small for
the accelerations of the walk), the result says so (``feasible``, the violation per foot and
condition, one message per sample) and returns the least-violation distribution (see
:func:`solve_contact_qp`), so a graph keeps running.

# code      thesis / meaning                                                    unit   shape
# n         unit surface normal ∇F/‖∇F‖ at each foothold (world axes)           —      (..., 8, 3)
# T, t      x_i = T_i u_i + t_i, u_i = (F_57, F_07) of chain i (.reduction)       mixed  (..., 8, 42, 12 | 1)
# F07       F_07,i[0:3], ground → foot force, world axes                          N      (..., 8, 3)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ShapeError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_choice, check_finite, check_shape

from ..params import N_LEGS
from .contact_model import (
    DEFAULT_F_MIN,
    DEFAULT_FACES,
    DEFAULT_MU,
    VIOLATION_TOL,
    ContactModel,
    contact_rows,
    contact_violation,
    describe_violation,
    tangent_basis,
)
from .contact_reduced import PRIMAL_TOL, ReducedQP, daqp_solve, foot_columns, reduced_qp
from .min_norm import DynamicsSolution, checked_solution, solve_min_norm
from .newton_euler import NEBlocks, NERhs
from .reduction import N_U, chain_reduction

__all__ = [
    'DEFAULT_FACES',
    'DEFAULT_F_MIN',
    'DEFAULT_MU',
    'FORCE_DISTRIBUTIONS',
    'VIOLATION_TOL',
    'ContactModel',
    'ContactSolution',
    'ReducedQP',
    'WarmStart',
    'chain_reduction',
    'check_distribution',
    'contact_rows',
    'contact_violation',
    'daqp_solve',
    'describe_violation',
    'foot_columns',
    'reduced_qp',
    'solve_contact_qp',
    'solve_force_distribution',
    'tangent_basis',
    'unit_normals',
]

FORCE_DISTRIBUTIONS = ('min_norm', 'contact_qp')
"""``'min_norm'``: the thesis (eq. 3.68, the default); ``'contact_qp'``: this module."""

_EPS_NORM = 1e-6  # weight of the norm in the least-violation stage (see _least_violation)
_GRANT_MIN = 1e-3  # smallest stage-1 excess granted in stage 2 [N] (see _solve_one)
_OPTIMAL, _INFEASIBLE = 1, -1  # DAQP exit flags
_NO_PUSH = -100  # status of a sample where no distribution keeps every stance foot pushing


def check_distribution(name: str) -> str:
    """``name`` if it is one of :data:`FORCE_DISTRIBUTIONS`.

    Raises:
        ParameterError: any other value (the valid ones listed).
    """
    check_choice('force_distribution', name, FORCE_DISTRIBUTIONS)
    return name


# --------------------------------------------------------------------------------------------------
# Solving
# --------------------------------------------------------------------------------------------------

class WarmStart(NamedTuple):
    """The active set of a previous solve (DAQP multipliers) for the next sample with the same rows."""

    stance: bytes
    lam: F64


class ContactSolution(NamedTuple):
    """Result of :func:`solve_contact_qp` (leading axes = samples, as ``blocks``).

    Attributes:
        solution: the distribution (every joint wrench, τ, F07, F12, x, residual ‖Ax − b‖).
        feasible: (...,) True where every contact condition holds.
        normal_violation: (..., 8) max(0, f_min − n·F07) [N] (0 for swing feet).
        friction_violation: (..., 8) largest pyramid-row excess [N] (0 for swing feet).
        messages: one line per sample, '' where feasible (flattened sample order).
        iterations: (...,) active-set iterations of the solver (warm start shows here).
        warm: warm start for a next call (the last sample's active set).
    """

    solution: DynamicsSolution
    feasible: NDArray[np.bool_]
    normal_violation: F64
    friction_violation: F64
    messages: tuple[str, ...]
    iterations: NDArray[np.int64]
    warm: WarmStart | None

    @property
    def message(self) -> str:
        """The non-empty messages, one per line ('' if every sample is feasible)."""
        return '\n'.join(m for m in self.messages if m)

    def sample(self, k: int) -> ContactSolution:
        """Sample ``k`` of a solution with one leading axis, as the one-sample call returns it."""
        return ContactSolution(solution=DynamicsSolution(*(np.asarray(a)[k] for a in self.solution)),
                               feasible=self.feasible[k], normal_violation=self.normal_violation[k],
                               friction_violation=self.friction_violation[k], messages=(self.messages[k],),
                               iterations=self.iterations[k], warm=None)


def _least_violation(H: F64, f: F64, A_eq: F64, b_eq: F64, C: F64, d: F64, soft: NDArray[np.bool_]
                     ) -> F64 | None:
    """Stage 1 of the fallback: z with the smallest violation ‖s‖ of the ``soft`` rows of C z ≤ d.

    ``minimise ½‖s‖² + ε (½ zᵀHz + fᵀz)`` over (z, s), ``A_eq z = b_eq``, ``C z − S s ≤ d`` (S picks
    the soft rows), the other rows hard. ε = 1e-6 keeps the problem strictly convex in z; it moves
    the violation by ~1e-4 N (measured on the thesis walk: ε = 1e-8 and 1e-10 move it less, but
    make the active-set solve ill-conditioned enough to stall on some samples). Returns None when
    even the hard rows cannot be met.
    """
    n, n_s = H.shape[0], int(soft.sum())
    H1 = np.zeros((n + n_s, n + n_s))
    H1[:n, :n] = _EPS_NORM * H
    H1[n:, n:] = np.eye(n_s)
    f1 = np.concatenate([_EPS_NORM * f, np.zeros(n_s)])
    C1 = np.zeros((C.shape[0], n + n_s))
    C1[:, :n] = C
    C1[np.flatnonzero(soft), n + np.arange(n_s)] = -1.0
    A1 = np.concatenate([np.pad(A_eq, ((0, 0), (0, n_s))), C1])
    z, flag, _, _ = daqp_solve(H1, f1, A1, np.concatenate([b_eq, d]),
                          np.concatenate([b_eq, np.full(d.size, -np.inf)]), A_eq.shape[0], None)
    return z[:n] if flag == _OPTIMAL else None


def _within(H: F64, f: F64, A: F64, upper: F64, lower: F64, n_eq: int, d: F64, excess: F64
            ) -> tuple[F64, int] | None:
    """Stage 2: minimum norm with each contact row relaxed by its granted ``excess`` (+ 1e-9 N)."""
    upper = upper.copy()
    upper[n_eq:] = d + np.where(excess > 0.0, excess + PRIMAL_TOL, 0.0)
    z, flag, _, iters = daqp_solve(H, f, A, upper, lower, n_eq, None)
    return (z, iters) if flag == _OPTIMAL else None


def _solve_one(qp: ReducedQP, g: int, lam: F64 | None) -> tuple[F64, int, F64 | None, int]:
    """Sample ``g`` of a group: (z, DAQP exit flag of the QP, λ for a warm start, iterations).

    The flag is 1 where the QP was solved, −1 where it is infeasible, −100 where not even the
    unilateral rows alone can be met (the robot would tip; another value: the solver failed
    twice, warm and cold). Except for 1, z is the least-violation distribution, in two
    stages. Stage 1 (:func:`_least_violation`) finds the smallest friction excess with the
    unilateral rows kept hard (slipping is the lesser failure: a foot that would have to pull means
    the robot tips); only if that is infeasible too are the normal rows relaxed as well. Stage 2
    (:func:`_within`) minimises the thesis norm with every row relaxed by its stage-1 excess, so
    the violation is no larger than the least one and the distribution is the minimum-norm one
    among those; excesses below 1 mN (the accuracy of stage 1) are not granted unless stage 2 then
    has no solution.
    """
    H, f, A_eq, b_eq, C = qp.H[g], qp.f[g], qp.A_eq[g], qp.b_eq[g], qp.C[g]
    d = qp.d
    n_eq = A_eq.shape[0]
    A = np.concatenate([A_eq, C])
    upper = np.concatenate([b_eq, d])
    lower = np.concatenate([b_eq, np.full(d.size, -np.inf)])
    z, flag, lam_out, iters = daqp_solve(H, f, A, upper, lower, n_eq, lam)
    if flag not in (_OPTIMAL, _INFEASIBLE) and lam is not None:  # a stalled warm start: start cold
        z, flag, lam_out, more = daqp_solve(H, f, A, upper, lower, n_eq, None)
        iters += more
    if flag == _OPTIMAL:
        return z, flag, lam_out, iters
    z1 = _least_violation(H, f, A_eq, b_eq, C, d, qp.friction_rows)
    if z1 is None:  # not even pushing on every foot is possible: the normal rows are relaxed too
        flag = _NO_PUSH
        z1 = _least_violation(H, f, A_eq, b_eq, C, d, np.ones(C.shape[0], dtype=bool))
    if z1 is None:  # pragma: no cover - the equality rows alone always have a solution
        return z, flag, None, iters
    excess = np.maximum(C @ z1 - d, 0.0)
    best = _within(H, f, A, upper, lower, n_eq, d, np.where(excess >= _GRANT_MIN, excess, 0.0))
    if best is None:
        best = _within(H, f, A, upper, lower, n_eq, d, excess)
    if best is None:  # pragma: no cover - stage 1's z satisfies the relaxed rows
        return z1, flag, None, iters
    return best[0], flag, None, iters + best[1]


def unit_normals(normals: ArrayLike, lead: tuple[int, ...]) -> F64:
    """Unit normals broadcast to (*lead, 8, 3).

    Raises:
        ShapeError: wrong shape, non-finite or (near) zero vectors.
    """
    n = as_array(normals, 'normals')
    check_shape(n, (N_LEGS, 3), 'normals')
    check_finite(n, 'normals')
    try:
        n = np.broadcast_to(n, (*lead, N_LEGS, 3))
    except ValueError as err:
        msg = f'normals: shape {n.shape} does not broadcast to the samples {(*lead, N_LEGS, 3)}'
        raise ShapeError(msg) from err
    norm = np.linalg.norm(n, axis=-1)
    if np.any(norm < 1e-9):
        index = tuple(int(i) for i in np.argwhere(norm < 1e-9)[0])
        msg = f'normals: zero vector at index {index} (expected the unit surface normal of each foothold)'
        raise ShapeError(msg)
    unit: F64 = n / norm[..., None]
    return unit



def _why(flag: int) -> str:
    if flag == _INFEASIBLE:
        return 'no force distribution satisfies the contact conditions'
    if flag == _NO_PUSH:
        return ('no force distribution keeps every stance foot pushing (the support cannot carry the '
                'moments: the robot would tip), so the normal forces are relaxed as well')
    return f'the QP solver stopped with DAQP exit flag {flag} (treated as infeasible)'


def _sample(first: int | None, t: F64 | None, k: int) -> str:
    """'sample 12 (t = 0.120 s)', 'sample 12', or 't = 0.120 s' without sample numbers."""
    if first is None:
        return 'the sample' if t is None else f't = {t[k]:.3f} s'
    return f'sample {first + k}' + ('' if t is None else f' (t = {t[k]:.3f} s)')


def solve_contact_qp(blocks: NEBlocks, normals: ArrayLike, model: ContactModel | None = None, *,
                     warm: bool = True, warm_start: WarmStart | None = None,
                     times: ArrayLike | None = None, first_index: int | None = 0) -> ContactSolution:
    """Minimum-norm distribution with unilateral contact and friction (the module docstring's QP).

    Samples are solved in order; with ``warm`` each solve starts from the previous sample's active
    set (DAQP multipliers) when the two share a stance pattern, which only changes the iteration
    count, not the answer (tested). Where a sample has no feasible distribution it is reported
    (``feasible`` False, the violations, a message) and the least-violation distribution is
    returned: the smallest friction excess with the unilateral rows kept hard (only if those are
    infeasible too are the normal rows relaxed), then the minimum norm within that excess.

    Args:
        blocks: from :func:`octopod_ros.core.assemble_blocks`, any leading shape.
        normals: (..., 8, 3) or (8, 3) surface normals at the footholds (normalised here), e.g.
            (0, 0, 1) on the plane, ``Surface.normal(feet)`` on a general surface.
        model: contact conditions (default :class:`ContactModel`()).
        warm: warm-start each sample from the previous one.
        warm_start: the active set of an earlier call (``ContactSolution.warm``), e.g. the
            previous tick of a node.
        times: optional (N,) sample times [s] for the messages.
        first_index: index of the first sample in the messages (e.g. the tick of a chunk);
            None names samples by their time only (a node's tick).

    Returns:
        ContactSolution with the leading shape of ``blocks``.

    Raises:
        ShapeError: bad normals.
        SingularityError: even the equality rows cannot be met at some sample (A row-rank
            deficient, e.g. no foot on the ground), as for the minimum-norm solve.
    """
    model = ContactModel() if model is None else model
    lead = blocks.Cb.shape[:-4]
    n = unit_normals(normals, lead)
    N = math.prod(lead)
    flat = NEBlocks._make(np.asarray(a).reshape(N, *np.shape(a)[len(lead):]) for a in blocks)
    n = n.reshape(N, N_LEGS, 3)
    red = chain_reduction(flat)
    keys = [row.tobytes() for row in flat.stance]
    groups: dict[bytes, list[int]] = {}  # samples of each stance pattern
    for k, key in enumerate(keys):
        groups.setdefault(key, []).append(k)
    qps = {}
    where = np.empty((N, 2), dtype=np.intp)  # (group position) of every sample
    for key, members in groups.items():
        idx = np.asarray(members)
        sub = NEBlocks._make(a[idx] for a in flat)
        qps[key] = reduced_qp(sub, red.take(idx), n[idx], model)
        where[idx, 1] = np.arange(idx.size)
    U = np.zeros((N, N_LEGS * N_U))
    F_12 = np.zeros((N, 6))
    feasible = np.ones(N, dtype=bool)
    iterations = np.zeros(N, dtype=np.int64)
    status = np.zeros(N, dtype=np.int64)
    state = warm_start
    for k in range(N):
        qp = qps[keys[k]]
        lam = state.lam if warm and state is not None and state.stance == keys[k] else None
        z, flag, lam_out, iterations[k] = _solve_one(qp, int(where[k, 1]), lam)
        n_u = qp.u_cols.size
        U[k, qp.u_cols] = z[:n_u]
        F_12[k, :3] = z[n_u:]
        feasible[k] = flag == _OPTIMAL
        status[k] = flag
        state = WarmStart(keys[k], lam_out) if lam_out is not None else None
    x = red.unknowns(U.reshape(N, N_LEGS, N_U, 1), F_12[..., None], flat.mask)[..., 0]
    shaped = checked_solution(blocks, x.reshape(*lead, -1), NERhs(blocks.b_mod, blocks.b_leg), where='contact QP')
    sol = DynamicsSolution(*(np.reshape(a, (N, *np.shape(a)[len(lead):])) for a in shaped))
    normal_v, friction_v = contact_violation(sol.F07, flat.stance, n, model)
    t = None if times is None else np.asarray(times, dtype=np.float64).reshape(N)
    messages = tuple('' if feasible[k] else describe_violation(
        f'contact QP infeasible at {_sample(first_index, t, k)}: {_why(int(status[k]))}; '
        f'fallback: the least-violation distribution (friction relaxed first)',
        sol.F07[k], n[k], normal_v[k], friction_v[k], model) for k in range(N))
    return ContactSolution(solution=shaped, feasible=feasible.reshape(lead),
                           normal_violation=normal_v.reshape(*lead, N_LEGS),
                           friction_violation=friction_v.reshape(*lead, N_LEGS), messages=messages,
                           iterations=iterations.reshape(lead), warm=state)


def solve_force_distribution(blocks: NEBlocks, distribution: str = 'min_norm', normals: ArrayLike = (0.0, 0.0, 1.0),
                             model: ContactModel | None = None, *, warm: bool = True,
                             warm_start: WarmStart | None = None, times: ArrayLike | None = None,
                             first_index: int | None = 0) -> ContactSolution:
    """The force distribution ``distribution`` of one or N samples, with its contact report.

    ``'min_norm'``: the thesis' solution (eq. 3.68, :func:`octopod_ros.core.solve_min_norm`), its
    contact conditions only checked (``feasible`` = the thesis forces happen to satisfy them);
    ``'contact_qp'``: :func:`solve_contact_qp`.

    Args:
        blocks: the structured system.
        distribution: one of :data:`FORCE_DISTRIBUTIONS`.
        normals: (..., 8, 3), (8, 3) or (3,) unit surface normals (default: the plane z = 0).
        model, warm, warm_start, times, first_index: as :func:`solve_contact_qp` (``warm=False``:
            every sample solved cold, so that its bits do not depend on the sample before it).

    Raises:
        ParameterError: unknown distribution.
        SingularityError: A row-rank deficient (either distribution).
    """
    check_distribution(distribution)
    model = ContactModel() if model is None else model
    lead = blocks.Cb.shape[:-4]
    n_arr = as_array(normals, 'normals')
    if n_arr.shape == (3,):
        n_arr = np.broadcast_to(n_arr, (N_LEGS, 3))
    if distribution == 'contact_qp':
        return solve_contact_qp(blocks, n_arr, model, warm=warm, warm_start=warm_start, times=times,
                                first_index=first_index)
    n = unit_normals(n_arr, lead)
    sol = solve_min_norm(blocks, refine=False)
    normal_v, friction_v = contact_violation(sol.F07, blocks.stance, n, model)
    bad = np.maximum(normal_v, friction_v).max(axis=-1) > VIOLATION_TOL
    N = math.prod(lead)
    t = None if times is None else np.asarray(times, dtype=np.float64).reshape(N)
    flat = [a.reshape(N, *a.shape[len(lead):]) for a in (sol.F07, n, normal_v, friction_v)]
    messages = tuple(describe_violation(
        f'minimum-norm distribution outside the contact conditions at {_sample(first_index, t, k)}',
        flat[0][k], flat[1][k], flat[2][k], flat[3][k], model) if bad.reshape(N)[k] else '' for k in range(N))
    return ContactSolution(solution=sol, feasible=~bad, normal_violation=normal_v, friction_violation=friction_v,
                           messages=messages, iterations=np.zeros(lead, dtype=np.int64), warm=None)

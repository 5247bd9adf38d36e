"""The least friction a tick needs: μ* of the Newton–Euler system with feet that only push.

An extension of the thesis (Silva Rico 2009, §3.3, eqs. 3.61–3.68 give the system, not its
friction). For one sample, with the same 309 × 342 system ``A x = b`` the minimum-norm and the
contact-QP distributions solve (:mod:`.contact_qp`, on the same chain reduction), the friction a
sample needs is [D]::

    μ* = min { μ : ∃ x,  A x = b,  n_i · F_07,i ≥ f_min,  F_07,i ∈ K_i(μ)  for every stance foot i }

with K_i(μ) the friction cone of foot i. The feasible sets grow with μ, so μ* is quasiconvex: it
is found by bisection, one feasibility problem per step (Boyd & Vandenberghe, *Convex
Optimization*, §4.2.5 quasiconvex optimisation by bisection). Each step is the contact QP's own
problem at that μ (DAQP, dual active set: its infeasibility certificate is exact on the active
set), so μ* is exactly the boundary of what :func:`~.contact_qp.solve_contact_qp` can solve.

Cones (``cone``), each a set of faces ``e_j · F ≤ μ c n · F`` in the tangent basis (t1, t2) of the
foot's normal:

* ``'pyramid'``: ``|F·t1| + |F·t2| ≤ μ F·n`` — MuJoCo's pyramidal cone of a condim-3 contact. The
  diamond is the same set for any tangent basis rotated by a multiple of 90°; MuJoCo's plane
  contacts use t1 = the plane frame's y axis, which for planes tilted about world y (the suite's
  slopes) is world y, a 90° turn of the default basis (world x projected) — so both agree there.
  Other bases can be passed (``tangents``).
* ``'square'``: ``|F·t1| ≤ μ F·n`` and ``|F·t2| ≤ μ F·n`` (the friction box of LC's WBC and
  Cheetah's balance QP) — it contains the circle, so its μ* is a lower bound of the circular one.
* ``'circular'``: ``‖F_t‖ ≤ μ F·n`` (MuJoCo's elliptic cone with equal coefficients), as the
  inscribed polygon of :data:`CIRCLE_FACES` faces: its μ* is ≥ the exact one by at most the factor
  1/cos(π/k) (0.12 % at k = 64), so the reported value is safe.

Bracket [D]: every distribution has the same net external force (the null space of A holds only
internal forces), so on a common normal n the whole-body ratio ``μ_lo = ‖(ΣF)_t‖ / (ΣF)·n`` bounds
μ* from below (the toy case of a body on a slope: μ* = tan α when the feet can share the load).

# code      meaning                                                        unit  shape
# mu        μ*, least friction coefficient with a contact-feasible x       —     (...,)
# lower     whole-body bound ‖(ΣF)_t‖/(ΣF)·n (NaN if the normals differ)   —     (...,)
# ratio     |F_t|/F·n of each stance foot at μ* (0 for swing feet)         —     (..., 8)
# cone      'pyramid', 'square' or 'circular'                              —     ()
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import check_choice

from ..params import N_LEGS
from .contact_model import ContactModel, tangent_basis
from .contact_qp import unit_normals
from .contact_reduced import daqp_solve, foot_columns, reduced_qp
from .newton_euler import NEBlocks
from .reduction import chain_reduction

__all__ = ['CIRCLE_FACES', 'CONES', 'MU_MAX', 'FrictionProblem', 'RequiredMu', 'cone_faces', 'cone_ratio',
           'feasible_at', 'least_friction', 'required_mu', 'whole_body_bound']

CONES = ('pyramid', 'square', 'circular')
"""Friction cones of :func:`required_mu` (module docstring)."""
CIRCLE_FACES = 64
"""Faces of the polygon inscribed in the circular cone (μ* high by at most 1/cos(π/64) − 1 = 0.12 %)."""
MU_MAX = 10.0
"""Largest μ tried: a sample not feasible at μ = 10 gets μ* = inf (it needs a foot to pull)."""

_OPTIMAL = 1
_UNLOADED = 1e-9  # [N] a foot force this small is round-off (the QP's zero forces are ~1e-13 N)


class RequiredMu(NamedTuple):
    """Result of :func:`required_mu` (leading axes = samples).

    Attributes:
        mu: (...,) μ*, the least friction coefficient of a contact-feasible distribution (the
            feasible end of the final bisection bracket); ``inf`` where no μ ≤ :data:`MU_MAX`
            suffices (some stance foot would have to pull).
        lower: (...,) the whole-body bound ‖(ΣF)_t‖/(ΣF)·n on the common normal (NaN where the
            stance normals differ).
        ratio: (..., 8) the friction coefficient each stance foot uses in the distribution found at
            μ* (:func:`cone_ratio`; 0 for swing feet): the feet at ≈ μ* are the ones that decide it.
        cone: the cone of the faces.
    """

    mu: F64
    lower: F64
    ratio: F64
    cone: str

    def worst(self) -> tuple[int, float]:
        """(flat index, μ*) of the sample that needs the most friction."""
        flat = self.mu.reshape(-1)
        k = int(np.argmax(flat))
        return k, float(flat[k])


def cone_faces(cone: str) -> tuple[F64, float]:
    """Face directions (k, 2) in the tangent basis (t1, t2) and the factor c of ``e_j·F ≤ μ c n·F``.

    Raises:
        ParameterError: an unknown cone (the valid ones listed).
    """
    check_choice('cone', cone, CONES)
    if cone == 'pyramid':
        k, offset, c = 4, math.pi / 4.0, math.cos(math.pi / 4.0)
    elif cone == 'square':
        k, offset, c = 4, 0.0, 1.0
    else:
        k, offset, c = CIRCLE_FACES, math.pi / CIRCLE_FACES, math.cos(math.pi / CIRCLE_FACES)
    phi = offset + 2.0 * math.pi * np.arange(k) / k
    return np.stack([np.cos(phi), np.sin(phi)], axis=-1), c


def cone_ratio(F: F64, n: F64, t1: F64, t2: F64, cone: str) -> F64:
    """The friction coefficient each force uses in ``cone``: max_j e_j·F / (c n·F), (..., 3) → (...,).

    (|F·t1| + |F·t2|)/F·n for the pyramid, max(|F·t1|, |F·t2|)/F·n for the square, ‖F_t‖/F·n (to
    the polygon's accuracy) for the circle; inf where F·n ≤ 0 and F ≠ 0.
    """
    faces, c = cone_faces(cone)
    ft = np.stack([np.einsum('...j,...j->...', F, t1), np.einsum('...j,...j->...', F, t2)], axis=-1)
    fn = np.einsum('...j,...j->...', F, n)
    top = (ft @ faces.T).max(axis=-1)
    with np.errstate(divide='ignore', invalid='ignore'):
        out = np.where(np.abs(top) + np.abs(fn) <= _UNLOADED, 0.0,
                       np.where(fn > 0.0, top / (c * fn), np.inf))
    return np.asarray(out, dtype=np.float64)


class FrictionProblem(NamedTuple):
    """One sample's contact problem: unknowns z with ``A_eq z = b_eq``, foot forces ``F_i = z[cols_i]``.

    The strictly convex ½ zᵀHz + fᵀz only makes the feasibility problems well posed for the QP
    solver (any objective gives the same feasible set and so the same μ*).

    Attributes:
        H: (n_z, n_z) positive definite; f: (n_z,).
        A_eq: (m, n_z); b_eq: (m,).
        cols: (n_feet, 3) positions in z of each loaded foot's force (x, y, z, world axes).
        n, t1, t2: (n_feet, 3) unit normal and tangents of each foot's cone.
    """

    H: F64
    f: F64
    A_eq: F64
    b_eq: F64
    cols: NDArray[np.intp]
    n: F64
    t1: F64
    t2: F64


def _rows(prob: FrictionProblem, faces: F64, c: float) -> tuple[F64, F64, F64]:
    """Rows on z: the faces e_j·F (n_feet k, n_z), c n·F for each face (n_feet k, n_z), n·F (n_feet, n_z)."""
    n_z, k = prob.H.shape[-1], faces.shape[0]
    E = faces[:, 0, None, None] * prob.t1[None] + faces[:, 1, None, None] * prob.t2[None]  # (k, n_feet, 3)
    Ct = np.zeros((prob.cols.shape[0], k, n_z))
    Cn = np.zeros((prob.cols.shape[0], n_z))
    for j, cj in enumerate(prob.cols):
        Ct[j][:, cj] = E[:, j, :]
        Cn[j, cj] = prob.n[j]
    return Ct.reshape(-1, n_z), np.repeat(Cn, k, axis=0) * c, Cn


def feasible_at(prob: FrictionProblem, rows: tuple[F64, F64, F64], mu: float, f_min: float) -> F64 | None:
    """z with every foot inside its cone at friction μ and n·F ≥ f_min, or None if there is none.

    Args:
        prob: the sample's problem.
        rows: :func:`_rows` of its cone.
        mu: the friction coefficient tried.
        f_min: minimum normal force [N] (−inf: no unilateral rows).
    """
    Ct, Cnc, Cn = rows
    A = np.concatenate([prob.A_eq, Ct - mu * Cnc, -Cn])
    upper = np.concatenate([prob.b_eq, np.zeros(Ct.shape[0]), np.full(Cn.shape[0], -f_min)])
    lower = np.concatenate([prob.b_eq, np.full(Ct.shape[0] + Cn.shape[0], -np.inf)])
    z, flag, _, _ = daqp_solve(prob.H, prob.f, A, upper, lower, prob.A_eq.shape[0], None)
    return z if flag == _OPTIMAL else None


def whole_body_bound(prob: FrictionProblem) -> float:
    """‖(ΣF)_t‖/(ΣF)·n on the feet's common normal (NaN if the normals differ or ΣF·n ≤ 0).

    The net foot force is the same for every z with A_eq z = b_eq when the equality rows fix the
    body's net external force (the octopod's do: the null space holds internal forces only).
    """
    n0 = prob.n[0] if prob.n.size else np.zeros(3)
    if not prob.n.size or not np.allclose(prob.n, n0, atol=1e-12):
        return math.nan
    empty = np.zeros((0, prob.H.shape[-1]))
    z = feasible_at(prob, (empty, empty, empty), 0.0, -np.inf)
    if z is None:
        return math.nan
    total = z[prob.cols].sum(axis=0)
    fn = float(total @ n0)
    return float(np.linalg.norm(total - fn * n0)) / fn if fn > 0.0 else math.nan


def least_friction(prob: FrictionProblem, *, cone: str = 'pyramid', f_min: float = 0.0, rtol: float = 1e-4,
                   mu_lo: float = 0.0) -> tuple[float, F64 | None]:
    """(μ*, z at μ*) of one problem by bisection on log μ (the module docstring's quasiconvex search).

    The bracket starts at ``mu_lo`` (a known lower bound, e.g. :func:`whole_body_bound`) and doubles
    until feasible; then it is halved (geometrically) until its width is ≤ ``rtol`` μ. The feasible
    end is returned, so the z returned satisfies the cone at the μ returned.

    Returns:
        (inf, None) where no μ ≤ :data:`MU_MAX` is feasible (a foot would have to pull).
    """
    faces, c = cone_faces(cone)
    rows = _rows(prob, faces, c)

    def solve(mu: float) -> F64 | None:
        return feasible_at(prob, rows, mu, f_min)

    lo = max(mu_lo * (1.0 - 1e-9), 1e-6) if math.isfinite(mu_lo) else 1e-6
    if (z := solve(lo)) is not None:
        return lo, z
    hi = max(2.0 * lo, 0.25)
    while (z_hi := solve(hi)) is None:
        lo, hi = hi, 2.0 * hi
        if hi > MU_MAX:
            if (z_hi := solve(MU_MAX)) is None:
                return math.inf, None
            hi = MU_MAX
            break
    while hi - lo > rtol * hi:
        mid = math.sqrt(lo * hi)
        if (z := solve(mid)) is None:
            lo = mid
        else:
            hi, z_hi = mid, z
    return hi, z_hi


def required_mu(blocks: NEBlocks, normals: ArrayLike, *, cone: str = 'pyramid', f_min: float = 0.0,
                tangents: tuple[ArrayLike, ArrayLike] | None = None, rtol: float = 1e-4) -> RequiredMu:
    """μ* of every sample of ``blocks`` (module docstring): the least friction coefficient for which
    a distribution with every stance foot pushing (n·F ≥ f_min) inside its cone exists.

    Args:
        blocks: the structured system (:func:`~octopod_ros.core.assemble_blocks`), any leading shape;
            its stance mask says which feet carry load.
        normals: (..., 8, 3) or (8, 3) unit surface normals at the footholds.
        cone: :data:`CONES`.
        f_min: minimum normal force of a stance foot [N].
        tangents: (t1, t2), each (..., 8, 3), the tangent bases of the cones (default: world x
            projected on the tangent plane, and n × t1); only the pyramid and the square depend on it.
        rtol: relative width of the final bisection bracket.

    Returns:
        :class:`RequiredMu` with the leading shape of ``blocks``.

    Raises:
        ParameterError: unknown cone, f_min < 0 or rtol outside (0, 0.1].
        ShapeError: bad normals.
    """
    check_choice('cone', cone, CONES)
    ContactModel(f_min=f_min)  # validates f_min
    if not 0.0 < rtol <= 0.1:
        msg = f'rtol = {rtol!r}: expected 0 < rtol <= 0.1'
        raise ParameterError(msg)
    lead = blocks.Cb.shape[:-4]
    N = math.prod(lead)
    n = unit_normals(normals, lead).reshape(N, N_LEGS, 3)
    if tangents is None:
        t1, t2 = tangent_basis(n)
    else:
        t1 = np.broadcast_to(np.asarray(tangents[0], dtype=np.float64), (*lead, N_LEGS, 3)).reshape(N, N_LEGS, 3)
        t2 = np.broadcast_to(np.asarray(tangents[1], dtype=np.float64), (*lead, N_LEGS, 3)).reshape(N, N_LEGS, 3)
    flat = NEBlocks._make(np.asarray(a).reshape(N, *np.shape(a)[len(lead):]) for a in blocks)
    red = chain_reduction(flat)
    mu = np.empty(N)
    lower = np.full(N, np.nan)
    ratio = np.zeros((N, N_LEGS))
    model = ContactModel(f_min=f_min)
    groups: dict[bytes, list[int]] = {}  # samples of each stance pattern share the QP's layout
    for k, row in enumerate(flat.stance):
        groups.setdefault(row.tobytes(), []).append(k)
    for members in groups.values():
        idx = np.asarray(members)
        qp = reduced_qp(NEBlocks._make(a[idx] for a in flat), red.take(idx), n[idx], model)
        legs = np.flatnonzero(flat.stance[idx[0]])
        cols = foot_columns(qp.u_cols, legs)
        for g, k in enumerate(members):  # one bisection per sample
            prob = FrictionProblem(H=qp.H[g], f=qp.f[g], A_eq=qp.A_eq[g], b_eq=qp.b_eq[g], cols=cols,
                                   n=n[k, legs], t1=t1[k, legs], t2=t2[k, legs])
            lower[k] = whole_body_bound(prob)
            mu[k], z = least_friction(prob, cone=cone, f_min=f_min, rtol=rtol,
                                      mu_lo=0.0 if math.isnan(lower[k]) else lower[k])
            if z is not None:
                ratio[k, legs] = cone_ratio(z[cols], prob.n, prob.t1, prob.t2, cone)
    return RequiredMu(mu=mu.reshape(lead), lower=lower.reshape(lead), ratio=ratio.reshape(*lead, N_LEGS),
                      cone=cone)


"""Dense reference of the contact QP with Clarabel, an interior-point conic solver.

Independent of :mod:`octopod_ros.core.dynamics.contact_qp` in all but the conventions: it takes the dense
309 × 342 (303 × 342) system of :func:`octopod_ros.core.to_dense` and solves the full problem,
``minimise ½‖x‖²`` over all 342 unknowns subject to ``A x = b`` and, per stance foot, the friction
pyramid in its *generator* form: ``F_07 = Σ_j λ_j (n + μ (cos ψ_j t1 + sin ψ_j t2))``, λ ≥ 0,
ψ_j = 2πj/k, plus ``n · F_07 = Σ_j λ_j ≥ f_min`` (the module under test uses the face form).
``cone='soc'`` uses the exact second-order cone ``‖F_t‖ ≤ μ F·n`` instead.

t1 is the world x axis projected on the tangent plane (the convention of the pyramid's
orientation), t2 = n × t1.
"""

from __future__ import annotations

from typing import Any

import clarabel
import numpy as np
from scipy import sparse

TOL = 1e-11


def _tangents(n: Any) -> tuple[Any, Any]:
    t1 = np.array([1.0, 0.0, 0.0]) - n[0] * n
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def _settings() -> Any:
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.tol_gap_abs = s.tol_gap_rel = s.tol_feas = TOL
    return s


def dense_contact_qp(A: Any, b: Any, stance: Any, normals: Any, *, mu: float, f_min: float = 0.0,
                     faces: int = 4, cone: str = 'pyramid', almost: bool = False) -> tuple[Any, str]:
    """(x (342,) or None, Clarabel status) of the full contact QP of one sample.

    Args:
        A, b: dense system (rows, 342), (rows,).
        stance: (8,) bool; normals: (8, 3) unit normals.
        mu, f_min, faces: the contact conditions; cone: 'pyramid' (k-edge, inscribed) or 'soc'.
        almost: also return x when Clarabel stops at 'AlmostSolved' (near the feasibility boundary
            the interior point cannot reach 1e-11; the caller checks x itself).
    """
    n_x = A.shape[1]
    feet = np.flatnonzero(stance)
    n_l = faces * feet.size if cone == 'pyramid' else 0
    n_v = n_x + n_l
    P = sparse.diags(np.r_[np.ones(n_x), np.zeros(n_l)]).tocsc()
    rows_eq = [np.hstack([A, np.zeros((A.shape[0], n_l))])]
    rhs_eq = [b]
    rows_in, rhs_in, cones = [], [], []
    psi = 2.0 * np.pi * np.arange(faces) / faces
    for s, i in enumerate(feet):
        n = normals[i]
        t1, t2 = _tangents(n)
        col = 42 * i + 36  # F_07 of chain i (docs/decisions/octopod-dynamics-system-layout.md)
        if cone == 'pyramid':
            E = (n[:, None] + mu * (np.cos(psi) * t1[:, None] + np.sin(psi) * t2[:, None]))  # (3, k) edges
            row = np.zeros((3, n_v))
            row[:, col:col + 3] = np.eye(3)
            row[:, n_x + faces * s:n_x + faces * (s + 1)] = -E
            rows_eq.append(row)
            rhs_eq.append(np.zeros(3))
            lam = np.zeros((faces + 1, n_v))  # -λ ≤ 0 and -Σλ ≤ -f_min
            lam[:faces, n_x + faces * s:n_x + faces * (s + 1)] = -np.eye(faces)
            lam[faces, n_x + faces * s:n_x + faces * (s + 1)] = -1.0
            rows_in.append(lam)
            rhs_in.append(np.r_[np.zeros(faces), -f_min])
        else:
            nrm = np.zeros((1, n_v))
            nrm[0, col:col + 3] = -n
            rows_in.append(nrm)
            rhs_in.append([-f_min])
    blocks = [np.vstack(rows_eq)]
    rhs = [np.concatenate(rhs_eq)]
    cones.append(clarabel.ZeroConeT(blocks[0].shape[0]))
    if rows_in:
        blocks.append(np.vstack(rows_in))
        rhs.append(np.concatenate(rhs_in))
        cones.append(clarabel.NonnegativeConeT(blocks[-1].shape[0]))
    if cone == 'soc':
        for i in feet:  # (μ n·F, t1·F, t2·F) in the second-order cone: s = h − G x
            n = normals[i]
            t1, t2 = _tangents(n)
            col = 42 * i + 36
            G = np.zeros((3, n_v))
            G[0, col:col + 3] = -mu * n
            G[1, col:col + 3] = -t1
            G[2, col:col + 3] = -t2
            blocks.append(G)
            rhs.append(np.zeros(3))
            cones.append(clarabel.SecondOrderConeT(3))
    sol = clarabel.DefaultSolver(P, np.zeros(n_v), sparse.csc_matrix(np.vstack(blocks)), np.concatenate(rhs),
                                 cones, _settings()).solve()
    status = str(sol.status)
    ok = status == 'Solved' or (almost and status == 'AlmostSolved')
    return (np.array(sol.x)[:n_x] if ok else None), status


def least_friction_excess(A: Any, b: Any, stance: Any, normals: Any, *, mu: float, f_min: float = 0.0,
                          faces: int = 4) -> float:
    """min Σ s² over x with A x = b, n·F ≥ f_min (hard) and every pyramid face relaxed by s ≥ 0.

    Faces in the face form, re-derived here: outward normals e_j = cos φ_j t1 + sin φ_j t2 at
    φ_j = π/k + 2πj/k, at distance μ cos(π/k) per unit normal force.
    """
    n_x = A.shape[1]
    feet = np.flatnonzero(stance)
    n_s = faces * feet.size
    n_v = n_x + n_s
    P = sparse.diags(np.r_[np.zeros(n_x), np.ones(n_s)]).tocsc()
    phi = np.pi / faces + 2.0 * np.pi * np.arange(faces) / faces
    G, h = [], []
    for s, i in enumerate(feet):
        n = normals[i]
        t1, t2 = _tangents(n)
        col = 42 * i + 36
        for j, ph in enumerate(phi):
            row = np.zeros(n_v)
            row[col:col + 3] = np.cos(ph) * t1 + np.sin(ph) * t2 - mu * np.cos(np.pi / faces) * n
            row[n_x + faces * s + j] = -1.0
            G.append(row)
            h.append(0.0)
        row = np.zeros(n_v)
        row[col:col + 3] = -n
        G.append(row)
        h.append(-f_min)
    M = sparse.csc_matrix(np.vstack([np.hstack([A, np.zeros((A.shape[0], n_s))]), np.array(G)]))
    cones = [clarabel.ZeroConeT(A.shape[0]), clarabel.NonnegativeConeT(len(h))]
    sol = clarabel.DefaultSolver(P, np.zeros(n_v), M, np.r_[b, h], cones, _settings()).solve()
    slack = np.maximum(np.array(sol.x)[n_x:], 0.0)
    return float(slack @ slack)

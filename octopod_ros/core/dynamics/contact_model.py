"""Contact conditions of the octopod's stance feet: unilateral force and friction pyramid.

Shared by the contact QP (:mod:`.contact_qp`), the least friction a plan needs
(:mod:`.required_mu`) and the whole-body controller (``octopod_ros.core.control``); an extension,
not thesis behaviour (docs/decisions/octopod-dynamics-contact-qp.md). Per stance foot i, with
``F_07,i`` the ground → foot force in world axes and ``n_i`` the unit surface normal at the
foothold::

    n_i · F_07,i ≥ f_min                                        (the ground only pushes)
    e_ij · F_07,i ≤ μ cos(π/k) n_i · F_07,i,  j = 0..k−1         (friction pyramid, inscribed)

The pyramid has k edges on the cone ``|F_t| = μ F·n`` at the angles 2πj/k from the tangent
``t1`` (the world x axis projected on the tangent plane, else y) and its faces between them, with
outward normals ``e_ij = cos φ_j t1 + sin φ_j t2`` at φ_j = π/k + 2πj/k: it lies inside the cone
(inner approximation). k = 4 is ``|F_t1| + |F_t2| ≤ μ F·n``, MuJoCo's pyramidal cone of a
condim-3 contact.

# code      meaning                                                             unit   shape
# n         unit surface normal ∇F/‖∇F‖ at each foothold (world axes)           —      (..., 8, 3)
# mu        μ, friction coefficient of the pyramid                               —      ()
# f_min     minimum normal force of a stance foot                                N      ()
# faces     k, faces of the inscribed friction pyramid                           —      ()
# normal_violation    max(0, f_min − n·F_07) of each stance foot                  N      (..., 8)
# friction_violation  max(0, max_j e_j·F_07 − μ cos(π/k) n·F_07) (pyramid rows)   N      (..., 8)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array

from ..params import N_LEGS

__all__ = ['DEFAULT_FACES', 'DEFAULT_F_MIN', 'DEFAULT_MU', 'VIOLATION_TOL', 'ContactModel', 'contact_rows',
           'contact_violation', 'describe_violation', 'tangent_basis']

DEFAULT_MU = 1.0
"""Friction coefficient (docs/decisions/octopod-dynamics-friction-pyramid.md: MuJoCo's default sliding friction)."""
DEFAULT_F_MIN = 0.0
"""Minimum normal force of a stance foot [N] (the unilateral condition itself)."""
DEFAULT_FACES = 4
"""Faces of the inscribed friction pyramid (4: MuJoCo's pyramidal cone)."""
VIOLATION_TOL = 1e-7
"""A contact condition counts as violated beyond this [N] (the solver works to 1e-9)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class ContactModel:
    """Contact conditions of the stance feet (docs/decisions/octopod-dynamics-friction-pyramid.md).

    Attributes:
        mu: friction coefficient μ > 0 of the pyramid (default 1.0).
        f_min: minimum normal force f_min ≥ 0 of a stance foot [N] (default 0).
        faces: number k ≥ 3 of faces of the inscribed friction pyramid (default 4).

    Raises:
        ParameterError: a value outside its bound (named).
    """

    mu: float = DEFAULT_MU
    f_min: float = DEFAULT_F_MIN
    faces: int = DEFAULT_FACES

    def __post_init__(self) -> None:
        for name, lower, strict in (('mu', 0.0, True), ('f_min', 0.0, False)):
            value = getattr(self, name)
            ok = not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
            if not ok or (value <= lower if strict else value < lower):
                bound = f"{'>' if strict else '>='} {lower:g}"
                msg = f'{name} = {value!r}: must be a finite number {bound}'
                raise ParameterError(msg)
            object.__setattr__(self, name, float(value))
        if isinstance(self.faces, bool) or not isinstance(self.faces, (int, np.integer)) or self.faces < 3:
            msg = f'faces = {self.faces!r}: the friction pyramid needs an integer number of faces >= 3'
            raise ParameterError(msg)
        object.__setattr__(self, 'faces', int(self.faces))

    @property
    def mu_inner(self) -> float:
        """μ cos(π/k): the distance of the pyramid's faces from its axis, per unit normal force."""
        return self.mu * math.cos(math.pi / self.faces)


def tangent_basis(normals: F64) -> tuple[F64, F64]:
    """Unit tangents (t1, t2) with (t1, t2, n) right-handed: t1 = world x projected on the
    tangent plane (world y where n is within 1e-3 rad of x), t2 = n × t1."""
    ex = np.zeros_like(normals)
    ex[..., 0] = 1.0
    near_x = np.abs(normals[..., 0]) > math.cos(1e-3)
    ex[near_x] = (0.0, 1.0, 0.0)
    t1 = ex - np.sum(ex * normals, axis=-1, keepdims=True) * normals
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    return t1, np.cross(normals, t1)


def contact_rows(normals: F64, model: ContactModel) -> tuple[F64, F64]:
    """Rows ``R F ≤ h`` of one foot's contact conditions: the normal row, then the k pyramid faces.

    Args:
        normals: (..., 3) unit surface normals.
        model: μ, f_min, k.

    Returns:
        R (..., k + 1, 3) and h (k + 1,): ``−n·F ≤ −f_min``; ``(e_j − μ cos(π/k) n)·F ≤ 0``.
    """
    t1, t2 = tangent_basis(normals)
    phi = math.pi / model.faces + 2.0 * math.pi * np.arange(model.faces) / model.faces
    e = np.cos(phi)[:, None] * t1[..., None, :] + np.sin(phi)[:, None] * t2[..., None, :]
    faces = e - model.mu_inner * normals[..., None, :]
    R = np.concatenate([-normals[..., None, :], faces], axis=-2)
    h = np.concatenate([[-model.f_min], np.zeros(model.faces)])
    return R, h


def contact_violation(F07: ArrayLike, stance: ArrayLike, normals: ArrayLike,
                      model: ContactModel) -> tuple[F64, F64]:
    """How far each stance foot's force is outside the contact conditions (0 where inside).

    Works on any distribution (e.g. the thesis' minimum-norm forces).

    Args:
        F07: (..., 8, 3) ground → foot forces, world axes [N].
        stance: (..., 8) bool, True = foot on the ground (swing feet count as 0).
        normals: (..., 8, 3) unit surface normals at the footholds.
        model: μ, f_min, k.

    Returns:
        normal_violation (..., 8) = max(0, f_min − n·F) [N]; friction_violation (..., 8) =
        max(0, largest pyramid row) [N].
    """
    F = as_array(F07, 'F07')
    n = as_array(normals, 'normals')
    R, h = contact_rows(n, model)
    rows = np.einsum('...kj,...j->...k', R, F) - h  # (..., 8, k + 1)
    on = np.asarray(stance, dtype=bool)
    normal = np.where(on, np.maximum(rows[..., 0], 0.0), 0.0)
    friction = np.where(on, np.maximum(rows[..., 1:].max(axis=-1), 0.0), 0.0)
    return normal, friction


def describe_violation(heading: str, F07: F64, n: F64, normal: F64, friction: F64, model: ContactModel) -> str:
    """``heading: <every violated condition of one sample, foot by foot, by how much>``."""
    parts = []
    for i in range(N_LEGS):
        fn = float(F07[i] @ n[i])
        ft = float(np.linalg.norm(F07[i] - fn * n[i]))
        if normal[i] > VIOLATION_TOL:
            parts.append(f'leg {i + 1} normal force F.n = {fn:.4g} N < f_min = {model.f_min:g} N '
                         f'(short by {normal[i]:.3g} N)')
        if friction[i] > VIOLATION_TOL:
            parts.append(f'leg {i + 1} friction |F_t| = {ft:.4g} N outside the mu = {model.mu:g} '
                         f'{model.faces}-face pyramid at F.n = {fn:.4g} N (by {friction[i]:.3g} N)')
    worst = max(float(normal.max()), float(friction.max()))
    detail = '; '.join(parts) if parts else f'largest excess {worst:.3g} N'
    return f'{heading}: {detail}'

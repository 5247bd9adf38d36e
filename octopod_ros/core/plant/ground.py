"""The plant's ground: the walking surface F(x, y, z) = 0 of the plan as a MuJoCo plane.

The plant supports the surfaces a rigid MuJoCo plane represents exactly: F affine in x, y, z,
``a x + b y + c z + d = 0`` — the thesis walk's plane ``z = 0`` (F = z) and tilted planes for
slopes (e.g. ``z - 0.1*x``). Any other surface is refused with a :class:`ParameterError` naming
it (a height-field ground may come later). As everywhere in the suite, ∇F points away from the
ground (docs/decisions/octopod-planning-module1-frame.md), so the plane's outward normal is ``n = ∇F / |∇F|`` and must
point up
(``c > 0``).

# code    meaning                                         unit  shape
# normal  unit outward normal n = ∇F/|∇F|                 —     (3,)
# offset  n · p for every point p of the plane            m     ()
# origin  the plane point closest to the world origin     m     (3,)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import sympy as sp

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64
from octopod_ros.core import Surface

__all__ = ['GroundPlane', 'ground_plane']


class GroundPlane(NamedTuple):
    """A plane ground ``n · p = offset`` (world frame, z up).

    Attributes:
        normal: (3,) unit outward normal n (away from the ground, n_z > 0).
        offset: n · p of the plane's points [m].
        expression: the surface it came from, for messages.
    """

    normal: F64
    offset: float
    expression: str

    @property
    def origin(self) -> F64:
        """(3,) the point of the plane closest to the world origin, ``offset · n`` [m]."""
        return self.offset * self.normal

    def height(self, p: F64) -> F64:
        """Signed distance ``n · p − offset`` of points p (..., 3) above the plane [m]."""
        return np.asarray(p, dtype=np.float64) @ self.normal - self.offset


def ground_plane(surface: Surface | str) -> GroundPlane:
    """The plane of an affine walking surface (the plan's ``WalkConfig.surface``).

    Args:
        surface: a :class:`~octopod_ros.core.Surface` or an expression F(x, y, z), e.g. ``'z'``
            (the thesis walk) or ``'z - 0.1*x'`` (a 10 % slope along x).

    Returns:
        The :class:`GroundPlane` F = 0.

    Raises:
        ParameterError: the surface is not a plane (F not affine in x, y, z), or its normal
            ∇F/|∇F| does not point up (names the surface and the reason).
    """
    surf = surface if isinstance(surface, Surface) else Surface(str(surface))
    x, y, z = surf.symbols
    F = sp.expand(surf.F_sym)
    coeffs = [sp.diff(F, s) for s in (x, y, z)]
    if not all(c.is_number for c in coeffs):
        msg = (f'surface {surf.expression!r}: the plant supports plane grounds a*x + b*y + c*z + d = 0 '
               f'only (the thesis walk z = 0 and tilted planes such as z - 0.1*x)')
        raise ParameterError(msg)
    grad = np.array([float(c) for c in coeffs])
    d = float(F.subs({x: 0, y: 0, z: 0}))
    norm = float(np.linalg.norm(grad))
    if not grad[2] > 0.0:
        msg = (f'surface {surf.expression!r}: the ground normal grad F / |grad F| = '
               f'{(grad / norm).round(6).tolist()} must point up (positive z component): '
               f'write F so that it grows away from the ground, e.g. z - h(x, y)')
        raise ParameterError(msg)
    return GroundPlane(normal=grad / norm, offset=-d / norm, expression=surf.expression)

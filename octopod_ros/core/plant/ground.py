"""The plant's ground: the plan's walking surface F(x, y, z) = 0 as MuJoCo geometry.

:func:`plant_ground` maps a surface to what represents it best (docs/decisions/terrain-ground-mapping.md):

* F affine, ``a x + b y + c z + d = 0`` (the thesis walk's ``z``, slopes ``z - 0.1*x``) → a
  **plane**, exact;
* F = 0 a sphere with ∇F along the outward radius, in any form the parser accepts
  (``sqrt(x**2 + y**2 + (z + 4)**2) - 4``, ``x**2 + y**2 + (z + 4)**2 - 16``) → a **sphere**,
  exact (:func:`~octopod_ros.core.planning.surface_forms.sphere_form`);
* F a graph z = h(x, y) over the walk's region (``z - 0.05*sin(2*x)*cos(y)``, a hill, a saddle,
  the inside of a bowl) → a **height field** sampled from the exact surface, within 0.5 mm of it
  (:mod:`.heightfield`);
* with unmodelled bumps (:class:`~.roughness.Roughness`) every ground is a height field;
* anything else (not a graph over the region, non-smooth, undefined) → a :class:`ParameterError`
  naming the surface and the reason.

As everywhere in the suite ∇F points away from the ground
(docs/decisions/octopod-planning-module1-frame.md): the normal of a plane must point up, a sphere
is walked on from outside, a graph lies below the robot. Every ground is lowered by the foot
radius r along its normal (the sphere's radius is ρ − r), so a foot sphere touches it exactly
when its tip is on the walking surface.

Every ground answers ``height(p)`` (signed height of points above the intended ground),
``normal_at(p)`` (its unit normal below them), ``kind`` and ``describe()``.

# code    meaning                                         unit  shape
# normal  unit outward normal n = ∇F/|∇F| (planes)        —     (3,)
# offset  n · p for every point p of the plane            m     ()
# centre, radius  the sphere |p − centre| = radius        m     (3,), ()
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64
from octopod_ros.core import Plan, Surface
from octopod_ros.core.planning.surface_forms import Region, plane_form, sphere_form

from .heightfield import DEFAULT_TOL, GroundHeightField, height_field_ground
from .roughness import Roughness

__all__ = ['DEFAULT_MARGIN', 'Ground', 'GroundPlane', 'GroundSphere', 'ground_plane', 'plan_ground', 'plant_ground',
           'walk_region']

DEFAULT_MARGIN = 0.5
"""Ground beyond the planned feet on every side [m]: room for the body's drift off the plan."""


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
    def kind(self) -> str:
        """``'plane'``."""
        return 'plane'

    @property
    def origin(self) -> F64:
        """(3,) the point of the plane closest to the world origin, ``offset · n`` [m]."""
        return self.offset * self.normal

    def height(self, p: ArrayLike) -> F64:
        """Signed distance ``n · p − offset`` of points p (..., 3) above the plane [m]."""
        out: F64 = np.asarray(p, dtype=np.float64) @ self.normal - self.offset
        return out

    def normal_at(self, p: ArrayLike) -> F64:
        """The normal n at points p (..., 3) → (..., 3)."""
        return np.broadcast_to(self.normal, np.shape(p)).copy()

    def describe(self) -> str:
        """One line: the plane."""
        return f'plane ground of surface {self.expression!r}: normal {self.normal.round(6).tolist()}, ' \
               f'offset {self.offset:.6g} m (exact)'


class GroundSphere(NamedTuple):
    """A sphere ground |p − centre| = radius, walked on from outside.

    Attributes:
        centre: (3,) centre [m].
        radius: ρ [m].
        expression: the surface it came from.
    """

    centre: F64
    radius: float
    expression: str

    @property
    def kind(self) -> str:
        """``'sphere'``."""
        return 'sphere'

    def height(self, p: ArrayLike) -> F64:
        """Signed distance |p − centre| − ρ of points p (..., 3) above the sphere [m]."""
        out: F64 = np.linalg.norm(np.asarray(p, dtype=np.float64) - self.centre, axis=-1) - self.radius
        return out

    def normal_at(self, p: ArrayLike) -> F64:
        """The outward radial unit vector at points p (..., 3)."""
        r = np.asarray(p, dtype=np.float64) - self.centre
        out: F64 = r / np.linalg.norm(r, axis=-1, keepdims=True)
        return out

    def describe(self) -> str:
        """One line: the sphere."""
        return (f'sphere ground of surface {self.expression!r}: centre {self.centre.round(9).tolist()} m, '
                f'radius {self.radius:.9g} m (exact)')


Ground = GroundPlane | GroundSphere | GroundHeightField
"""What the plant stands on (:func:`plant_ground`)."""


def ground_plane(surface: Surface | str) -> GroundPlane:
    """The plane of an affine walking surface.

    Raises:
        ParameterError: F is not affine in x, y, z, or its normal ∇F/|∇F| does not point up.
    """
    surf = surface if isinstance(surface, Surface) else Surface(str(surface))
    form = plane_form(surf)
    if form is None:
        msg = (f'surface {surf.expression!r}: not a plane a*x + b*y + c*z + d = 0 (its gradient is not constant); '
               f'plant_ground maps curved surfaces to spheres and height fields')
        raise ParameterError(msg)
    if not form.normal[2] > 0.0:
        msg = (f'surface {surf.expression!r}: the ground normal grad F / |grad F| = '
               f'{form.normal.round(6).tolist()} must point up (positive z component): '
               f'write F so that it grows away from the ground, e.g. z - h(x, y)')
        raise ParameterError(msg)
    return GroundPlane(normal=form.normal, offset=form.offset, expression=surf.expression)


def walk_region(plan: Plan, margin: float = DEFAULT_MARGIN) -> Region:
    """The rectangle of the xy plane under every planned foot and module CG, plus ``margin`` [m]."""
    pts = np.concatenate([plan.feet_p.reshape(-1, 3), plan.x.reshape(-1, 3)])
    lo, hi = pts[:, :2].min(axis=0) - margin, pts[:, :2].max(axis=0) + margin
    return Region(float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))


def plant_ground(surface: Surface | str, *, near: ArrayLike | None = None, region: Region | None = None,
                 roughness: Roughness | None = None, quiet: ArrayLike | None = None, foot_radius: float = 0.002,
                 tol: float = DEFAULT_TOL) -> Ground:
    """The ground of a walking surface: a plane, a sphere or a height field (module docstring).

    Args:
        surface: the plan's ``WalkConfig.surface`` or an expression F(x, y, z).
        near: (K, 3) points on the surface around the walk (the planned feet): needed for spheres
            and height fields (None: planes only).
        region: the rectangle a height field covers (None: planes and spheres only).
        roughness: unmodelled bumps (always a height field).
        quiet: (K, 2) points whose bump cells stay flat (the initial footholds).
        foot_radius: the plant's foot radius r [m] (a height field samples the surface lowered by it).
        tol: the height field's error goal [m].

    Raises:
        ParameterError: the surface is refused (names it and the reason).
    """
    surf = surface if isinstance(surface, Surface) else Surface(str(surface))
    if roughness is None:
        plane = plane_form(surf)
        if plane is not None:
            return ground_plane(surf)
    if near is None:
        msg = (f'surface {surf.expression!r}: not a plane; the plant builds curved and rough grounds from the '
               f'planned walk (plan_ground(plan), or plant_ground with near= and region=)')
        raise ParameterError(msg)
    pts = np.asarray(near, dtype=np.float64).reshape(-1, 3)
    if roughness is None:
        sphere = sphere_form(surf, pts)
        if sphere is not None:
            return GroundSphere(centre=sphere.centre, radius=sphere.radius, expression=surf.expression)
    if region is None:
        msg = (f'surface {surf.expression!r}: neither a plane nor a sphere; a height field needs the region of the '
               f'walk (use plan_ground(plan) or pass region=)')
        raise ParameterError(msg)
    return height_field_ground(surf, region, pts, roughness=roughness,
                               quiet=None if quiet is None else np.asarray(quiet, dtype=np.float64),
                               foot_radius=foot_radius, tol=tol)


def plan_ground(plan: Plan, *, roughness: Roughness | None = None, foot_radius: float = 0.002,
                margin: float = DEFAULT_MARGIN, tol: float = DEFAULT_TOL, max_near: int = 600) -> Ground:
    """The ground of a plan's walk: :func:`plant_ground` over :func:`walk_region` with the planned
    stance feet as the points near the walk and the initial footholds kept flat.

    Raises:
        ParameterError: the plan's surface is refused (names it and the reason).
    """
    feet = plan.feet_p[plan.stance]  # stance feet lie on the surface
    step = max(1, feet.shape[0] // max_near)
    return plant_ground(plan.config.surface, near=feet[::step], region=walk_region(plan, margin),
                        roughness=roughness, quiet=plan.feet_p[0, :, :2], foot_radius=foot_radius, tol=tol)

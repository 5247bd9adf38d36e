"""What kind of surface F(x, y, z) = 0 is, for the geometry that represents it exactly or best.

The thesis' algorithm takes the surface's general equation for *any* smooth surface (Silva Rico
2009, ch. IV and conclusions); a physics engine needs a plane, a sphere or a sampled height field.
This module reads the kind off the surface from its mathematics, never from its text:

* :func:`plane_form`: F affine — every component of the exact gradient ∇F is a number (sympy);
* :func:`sphere_form`: the normal lines of F = 0 near the walk meet in one centre c (least
  squares), and F vanishes, with ∇F along the outward radius, on the whole cap of the sphere
  |p − c| = ρ over the walk (checked at 2000 points to 1e-10 m) — so any equivalent form the
  parser accepts (``sqrt(x**2 + y**2 + (z + 4)**2) - 4``, ``x**2 + y**2 + (z + 4)**2 - 16``,
  scaled or multiplied by a positive factor) is found;
* :func:`height_graph`: F solvable for z, single-valued, over a rectangle of the xy plane
  (∂F/∂z > 0 on the surface there, the root found by Newton's method in z), with the exact
  slope and curvature of h(x, y) by implicit differentiation, for a sampled height field.

A surface that is none of these over the walk (not a graph — e.g. a walk around a cylinder —,
non-smooth, undefined, unbounded curvature) is refused by :func:`height_graph` with a
:class:`ParameterError` naming the surface, the reason and the point.

# code     meaning                                                      unit   shape
# near     points on or near the surface around the walk (the feet)     m      (K, 3)
# h        height of the graph z = h(x, y)                              m      (...)
# slope    (∂h/∂x, ∂h/∂y)                                               1      (..., 2)
# hessian  [[h_xx, h_xy], [h_xy, h_yy]]                                  1/m    (..., 2, 2)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import sympy as sp
from scipy.spatial import cKDTree

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from .expressions import Work, compile_expression, differentiate
from .surface import Surface

__all__ = ['HeightGraph', 'PlaneForm', 'Region', 'SphereForm', 'height_graph', 'plane_form', 'sphere_form']

SPHERE_TOL = 1e-10
"""Largest distance |F|/|∇F| [m] of the candidate sphere's cap points from F = 0 (and largest
sine between ∇F and the radius) for F = 0 to count as that sphere."""
SPHERE_CHECKS = 2000
"""Points of the cap at which a candidate sphere is checked."""
MIN_NORMAL_Z = 0.05
"""Smallest z component of the unit normal for a height graph (the ground may be steep, never a wall)."""
NEWTON_STEPS = 40


class Region(NamedTuple):
    """A rectangle of the world xy plane [m]."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    @property
    def size(self) -> tuple[float, float]:
        """Side lengths along x and y [m]."""
        return self.x_max - self.x_min, self.y_max - self.y_min


class PlaneForm(NamedTuple):
    """A plane ``n · p = offset``: unit normal n = ∇F/|∇F| (3,) and offset [m]."""

    normal: F64
    offset: float


class SphereForm(NamedTuple):
    """A sphere |p − centre| = radius whose outward normal is ∇F/|∇F| (the walk is on its outside)."""

    centre: F64
    radius: float


def plane_form(surface: Surface) -> PlaneForm | None:
    """The plane of an affine F (every gradient component a number), else None.

    The gradient is sympy's exact derivative of the checked expression (no ``expand``: its cost
    is unbounded, docs/decisions/octopod-planning-bounded-expressions.md); sympy's automatic
    simplification of sums and numbers finds affine F in the forms a user writes (``z - 0.1*x``,
    ``2*(z - 1) + x``). An affine F it does not see is represented as a height field, which
    interpolates a plane exactly.
    """
    if not all(g.is_number for g in surface.grad_sym):
        return None
    grad = np.array([float(g) for g in surface.grad_sym])
    norm = float(np.linalg.norm(grad))
    if not norm > 0.0:
        return None
    d = float(surface.value(np.zeros(3)))  # F(0) = d for F = ∇F · p + d
    return PlaneForm(normal=grad / norm, offset=-d / norm)


def _fibonacci_cap(axis: F64, cos_max: float, n: int) -> F64:
    """(n, 3) unit vectors spread evenly over the cap of directions within acos(cos_max) of ``axis``."""
    k = np.arange(n) + 0.5
    cz = 1.0 - (1.0 - cos_max) * k / n
    sz = np.sqrt(np.clip(1.0 - cz * cz, 0.0, None))
    phi = k * np.pi * (3.0 - np.sqrt(5.0))  # golden angle
    local = np.stack([sz * np.cos(phi), sz * np.sin(phi), cz], axis=-1)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    out: F64 = local @ np.stack([e1, e2, axis])
    return out


def sphere_form(surface: Surface, near: F64, *, margin: float = 0.5) -> SphereForm | None:
    """The sphere F = 0 is over the walk (outward normal), else None.

    Candidate: the ``near`` points projected onto F = 0 and their normals n_i; the centre c
    minimises Σ |(I − n_i n_iᵀ)(c − p_i)|² (every normal line passes through the centre of a
    sphere), ρ = mean |p_i − c|. Accepted when at every point of the cap over the walk — the
    directions from c within the largest angle of the p_i plus ``margin``/ρ — F = 0 to
    :data:`SPHERE_TOL` (|F|/|∇F| [m]) and ∇F is along the outward radius to the same tolerance.

    Args:
        surface: the walking surface.
        near: (K, 3) points near the walk (e.g. the planned feet), K ≥ 3, spread over it.
        margin: arc length [m] beyond the walk over which the sphere is checked.
    """
    pts = np.asarray(near, dtype=np.float64).reshape(-1, 3)
    if pts.shape[0] < 3:
        return None
    with np.errstate(all='ignore'):
        try:
            p = surface.project(pts)
            n = surface.normal(p)
        except ParameterError:
            return None
        P = np.eye(3) - n[:, :, None] * n[:, None, :]  # (K, 3, 3) projectors normal to each n_i
        A = P.sum(axis=0)
        b = np.einsum('kij,kj->i', P, p)
        if np.linalg.cond(A) > 1e10:  # all normals parallel: a plane-like patch, no centre
            return None
        c = np.linalg.solve(A, b)
        r = p - c
        rho = float(np.linalg.norm(r, axis=-1).mean())
        if not (np.isfinite(rho) and rho > 0.0):
            return None
        u = r / np.linalg.norm(r, axis=-1, keepdims=True)
        if np.any(np.einsum('ki,ki->k', u, n) < 1.0 - SPHERE_TOL):  # normals not along the outward radii
            return None
        axis = u.mean(axis=0)
        axis /= np.linalg.norm(axis)
        cos_max = float(np.cos(min(np.pi, np.arccos(np.clip(u @ axis, -1.0, 1.0)).max() + margin / rho)))
        dirs = np.concatenate([u, _fibonacci_cap(axis, cos_max, SPHERE_CHECKS)])
        q = c + rho * dirs
        g = surface.gradient(q)
        gn = np.linalg.norm(g, axis=-1)
        distance = np.abs(surface.value(q)) / gn
        sine = np.linalg.norm(np.cross(g, dirs), axis=-1) / gn
        outward = np.einsum('ki,ki->k', g, dirs) > 0.0
    if np.all(distance <= SPHERE_TOL * max(1.0, rho)) and np.all(sine <= SPHERE_TOL) and np.all(outward):
        return SphereForm(centre=c, radius=rho)
    return None


# ------------------------------------------------------------------------------ height graphs
@dataclass(frozen=True, eq=False)
class HeightGraph:
    """A walking surface as the graph z = h(x, y) over :attr:`region` (from :func:`height_graph`).

    h is the root of F(x, y, z) = 0 in z by Newton's method from a nearby height; its slope and
    curvature come from implicit differentiation of F (exact second derivatives of F, sympy):

        h_x = −F_x/F_z,   h_xx = −(F_xx + 2 F_xz h_x + F_zz h_x²)/F_z,
        h_xy = −(F_xy + F_xz h_y + F_yz h_x + F_zz h_x h_y)/F_z,   (h_y, h_yy alike).

    Attributes:
        surface: the surface F = 0.
        region: the rectangle of the xy plane where h is single-valued (checked on a grid).
        guess: ``guess(xy) -> z`` a starting height near the surface (Newton's starting point).
    """

    surface: Surface
    region: Region
    guess: Callable[[F64], F64]
    second: tuple[Callable[..., F64], ...]  # F_xx, F_xy, F_yy, F_xz, F_yz, F_zz

    def height(self, xy: F64, z0: F64 | None = None) -> F64:
        """h at points xy (..., 2), from starting heights z0 (...) (default: :attr:`guess`) [m].

        Raises:
            ParameterError: Newton's method does not converge at some point (names it).
        """
        xy = np.asarray(xy, dtype=np.float64)
        z = np.array(self.guess(xy) if z0 is None else z0, dtype=np.float64)
        with np.errstate(all='ignore'):
            for _ in range(NEWTON_STEPS):
                p = np.stack([xy[..., 0], xy[..., 1], z], axis=-1)
                F = self.surface.value(p)
                g = self.surface.gradient(p)
                step = F / g[..., 2]
                z = z - step
                if np.all(np.abs(step) <= 1e-13 * (1.0 + np.abs(z))):
                    break
            residual = np.abs(F) / np.linalg.norm(g, axis=-1)  # at the last iterate but one: an upper bound
        bad = ~(residual <= 1e-11)
        if np.any(bad):
            where = xy[tuple(np.argwhere(bad)[0])]
            msg = (f'surface {self.surface.expression!r}: no height z with F(x, y, z) = 0 found near '
                   f'(x, y) = ({where[0]:.4g}, {where[1]:.4g}) (Newton in z did not converge): not a graph z = h(x, y) '
                   f'over the walk there')
            raise ParameterError(msg)
        return z

    def slope(self, xy: F64, z: F64) -> F64:
        """(∂h/∂x, ∂h/∂y) = −(F_x, F_y)/F_z (..., 2) at points (x, y, z = h(x, y))."""
        xy = np.asarray(xy, dtype=np.float64)
        g = self.surface.gradient(np.stack([xy[..., 0], xy[..., 1], z], axis=-1))
        out: F64 = -g[..., :2] / g[..., 2:]
        return out

    def slope_hessian(self, xy: F64, z: F64) -> tuple[F64, F64]:
        """(∂h/∂x, ∂h/∂y) (..., 2) and the Hessian of h (..., 2, 2) at points (x, y, z = h(x, y))."""
        xy = np.asarray(xy, dtype=np.float64)
        p = np.stack([xy[..., 0], xy[..., 1], z], axis=-1)
        g = self.surface.gradient(p)
        Fx, Fy, Fz = g[..., 0], g[..., 1], g[..., 2]
        Fxx, Fxy, Fyy, Fxz, Fyz, Fzz = (f(p[..., 0], p[..., 1], p[..., 2]) for f in self.second)
        hx, hy = -Fx / Fz, -Fy / Fz
        hxx = -(Fxx + 2.0 * Fxz * hx + Fzz * hx * hx) / Fz
        hxy = -(Fxy + Fxz * hy + Fyz * hx + Fzz * hx * hy) / Fz
        hyy = -(Fyy + 2.0 * Fyz * hy + Fzz * hy * hy) / Fz
        H = np.stack([np.stack([hxx, hxy], axis=-1), np.stack([hxy, hyy], axis=-1)], axis=-2)
        return np.stack([hx, hy], axis=-1), H


def _nearest_height(near: F64) -> Callable[[F64], F64]:
    """Starting heights: the z of the nearest of the ``near`` points (in xy) to each point."""
    tree = cKDTree(near[:, :2])
    z = near[:, 2].copy()

    def guess(xy: F64) -> F64:
        xy = np.asarray(xy, dtype=np.float64)
        _, index = tree.query(xy.reshape(-1, 2))
        out: F64 = z[index].reshape(xy.shape[:-1])
        return out

    return guess


def height_graph(surface: Surface, region: Region, near: F64, *, spacing: float = 0.01) -> HeightGraph:
    """The surface as a graph z = h(x, y) over ``region``, checked on a grid of ``spacing``.

    Args:
        surface: the walking surface.
        region: the rectangle of the xy plane the ground must cover [m].
        near: (K, 3) points on or near the surface over the region (e.g. the planned feet): the
            root taken at (x, y) is the one next to the nearest of them.
        spacing: grid step of the check [m].

    Raises:
        ParameterError: F is not smooth (``Abs``/``sign``, e.g. from ``sqrt(x**2)``), its second
            derivatives exceed the symbolic work budget, or somewhere over the region the graph
            is not defined (no root, a non-finite value), is not single-valued (the normal is
            horizontal or points down: e.g. a walk around a cylinder), or its height jumps between
            neighbouring grid points — the message names the surface, the reason and the point.
    """
    name = f'surface {surface.expression!r}'
    if surface.F_sym.has(sp.Abs, sp.sign):
        msg = f'{name}: not smooth (it holds |...| or sign(...), e.g. from sqrt(x**2)): no ground can represent it'
        raise ParameterError(msg)
    pts = np.asarray(near, dtype=np.float64).reshape(-1, 3)
    work = Work(f'{name} (curvature)')
    x, y, z = surface.symbols
    gx, gy, gz = surface.grad_sym
    pairs = ((gx, x), (gx, y), (gy, y), (gx, z), (gy, z), (gz, z))
    second = tuple(compile_expression(differentiate(g, s, work, step=f'd2F/d{g}d{s}'), (x, y, z), work,
                                      step='second derivative of F') for g, s in pairs)
    graph = HeightGraph(surface=surface, region=region, guess=_nearest_height(pts), second=second)
    (lx, ly) = region.size
    nx, ny = max(2, int(np.ceil(lx / spacing)) + 1), max(2, int(np.ceil(ly / spacing)) + 1)
    X, Y = np.meshgrid(np.linspace(region.x_min, region.x_max, nx), np.linspace(region.y_min, region.y_max, ny))
    xy = np.stack([X, Y], axis=-1)
    h = graph.height(xy)
    with np.errstate(all='ignore'):
        n = surface.normal(np.stack([X, Y, h], axis=-1))
        slope, H = graph.slope_hessian(xy, h)
    finite = np.isfinite(h) & np.all(np.isfinite(slope), axis=-1) & np.all(np.isfinite(H), axis=(-1, -2))
    if not np.all(finite):
        k = tuple(np.argwhere(~finite)[0])
        msg = f'{name}: the height, slope or curvature is not finite at (x, y) = ({X[k]:.4g}, {Y[k]:.4g})'
        raise ParameterError(msg)
    if np.any(n[..., 2] < MIN_NORMAL_Z):
        k = tuple(np.argwhere(n[..., 2] < MIN_NORMAL_Z)[0])
        msg = (f'{name}: not a graph z = h(x, y) over the walk: at (x, y, z) = ({X[k]:.4g}, {Y[k]:.4g}, {h[k]:.4g}) '
               f'the normal {n[k].round(3).tolist()} is horizontal or points down (a wall, an overhang, or the walk '
               f'goes around the surface); the plant represents planes, spheres and height graphs only')
        raise ParameterError(msg)
    # single-valued and continuous: neighbours differ by no more than the slopes allow
    for axis, step in ((1, lx / (nx - 1)), (0, ly / (ny - 1))):
        dh = np.abs(np.diff(h, axis=axis))
        s = np.abs(slope[..., 1 - axis])
        allowed = step * np.maximum(np.take(s, range(s.shape[axis] - 1), axis=axis),
                                    np.take(s, range(1, s.shape[axis]), axis=axis)) + step**2 * np.abs(H).max()
        if np.any(dh > 2.0 * allowed + 1e-9):
            k = tuple(np.argwhere(dh > 2.0 * allowed + 1e-9)[0])
            msg = (f'{name}: not single-valued over the walk: the height jumps by {dh[k]:.3g} m near (x, y) = '
                   f'({X[k]:.4g}, {Y[k]:.4g}) (two sheets of F = 0 above one point)')
            raise ParameterError(msg)
    return graph

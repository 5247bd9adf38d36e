"""A height-field ground sampled from the exact walking surface, its resolution from an error bound.

MuJoCo's height field is a grid of heights over a rectangle; it collides the cells as two
triangles each, split along the diagonal from (x_c, y_r) to (x_c+1, y_r+1) — the ground MuJoCo
sees is the piecewise-linear interpolant of the grid on those triangles (checked against
``mj_ray`` in the tests). The grid samples the *lowered* surface S_r = {p − r n(p)} of the
ground H(x, y) = h(x, y) + b(x, y) (the graph of the walking surface plus any unmodelled bumps,
:mod:`.roughness`), r the foot radius, so that a foot sphere touches it when its tip is on the
ground, as the plane is lowered by r along its normal.

**Resolution from the bound.** Linear interpolation on a triangle T of a C² function f errs by at
most ½ R_T² max‖∇²f‖₂, R_T the radius of the smallest disc containing T (Waldron, "The error in
linear interpolation at the vertices of a simplex", SIAM J. Numer. Anal. 35(3), 1998). A cell's
right triangles with legs Δx, Δy have R_T = ½ √(Δx² + Δy²), so

    |H_r − interpolant| ≤ (Δx² + Δy²) M / 8,   M = max over the region of ‖∇²H‖₂,

and the spacing is chosen square with (2 Δ²) · 1.25 M / 8 ≤ tol (M sampled on a grid of 1 cm or
λ/8, the 1.25 covering the sampling and the lowering). The interpolant is then compared with the
exact S_r at 4 × 4 points per cell (edges included); if that measured error exceeds tol the grid
is refined. Both numbers are reported (:meth:`GroundHeightField.describe`).

# code       meaning                                                   unit   shape
# H          the intended ground h + b (the feet's tips touch it)      m      (...)
# elevation  S_r heights at the grid vertices, row = y index           m      (ny, nx)
# bound      the a-priori bound (Δx² + Δy²) M / 8                      m      ()
# error      the largest |interpolant − S_r| on the check points       m      ()
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64
from octopod_ros.core.planning.surface import Surface
from octopod_ros.core.planning.surface_forms import HeightGraph, Region, height_graph

from .roughness import BumpField, Roughness, bump_field

__all__ = ['DEFAULT_TOL', 'GroundHeightField', 'height_field_ground']

DEFAULT_TOL = 5e-4
"""Largest height-field error [m] (0.5 mm)."""
SAFETY = 1.25
CHECK_POINTS = 4  # check points per cell side
MAX_SPACING = 0.25  # [m], also for planes sampled as height fields
MIN_SPACING = 0.002  # [m]: a finer grid means a surface curved on the scale of the feet
MAX_VERTICES = 2_000_000
OFFSET_STEPS = 5  # fixed-point steps of the foot-radius lowering (contraction r κ ≪ 1)


def _normal(slope: F64) -> F64:
    """Unit upward normal (−H_x, −H_y, 1)/√(1 + |∇H|²) of a graph with slope (..., 2)."""
    n = np.concatenate([-slope, np.ones((*slope.shape[:-1], 1))], axis=-1)
    out: F64 = n / np.linalg.norm(n, axis=-1, keepdims=True)
    return out


def _spectral(H: F64) -> F64:
    """Largest |eigenvalue| of symmetric 2 × 2 matrices (..., 2, 2)."""
    mean = 0.5 * (H[..., 0, 0] + H[..., 1, 1])
    rad = np.hypot(0.5 * (H[..., 0, 0] - H[..., 1, 1]), H[..., 0, 1])
    out: F64 = np.abs(mean) + rad
    return out


@dataclass(frozen=True, eq=False)
class GroundHeightField:
    """A height-field ground (from :func:`height_field_ground`).

    Attributes:
        expression: the walking surface's F (and the bumps' label), for messages.
        graph: the walking surface as z = h(x, y) over the region.
        bumps: the unmodelled bumps added to it (None: the smooth surface).
        region: the rectangle the grid covers [m].
        foot_radius: r, the lowering of S_r [m].
        elevation: (ny, nx) S_r heights at the vertices (row = y index, column = x index) [m].
        tol, bound, error, curvature: the goal, the a-priori bound, the measured error [m] and the
            largest ‖∇²H‖₂ sampled [1/m].
        vertex_slope: (ny, nx, 2) the exact slope of H at the vertices (for :meth:`normal_at`).
    """

    expression: str
    graph: HeightGraph
    bumps: BumpField | None
    region: Region
    foot_radius: float
    elevation: F64
    tol: float
    bound: float
    error: float
    curvature: float
    vertex_slope: F64

    kind = 'height field'

    @property
    def spacing(self) -> tuple[float, float]:
        """Grid steps Δx, Δy [m]."""
        ny, nx = self.elevation.shape
        lx, ly = self.region.size
        return lx / (nx - 1), ly / (ny - 1)

    # ------------------------------------------------------------------ the exact ground
    def ground(self, xy: F64, z0: F64 | None = None) -> tuple[F64, F64, F64, F64]:
        """H = h + b (...), its slope (..., 2), Hessian (..., 2, 2) and h (...) at points xy (..., 2)."""
        xy = np.asarray(xy, dtype=np.float64)
        h = self.graph.height(xy, z0)
        slope, hess = self.graph.slope_hessian(xy, h)
        if self.bumps is None:
            return h, slope, hess, h
        b, bs, bh = self.bumps.evaluate(xy)
        return h + b, slope + bs, hess + bh, h

    def surface_height(self, xy: F64) -> F64:
        """H(x, y), the intended ground's height (the plan's surface plus the bumps) [m]."""
        return self.ground(xy)[0]

    def lowered_height(self, xy: F64) -> F64:
        """Height of S_r = {p − r n(p)} above xy (..., 2): what the grid samples [m].

        The point p of the ground whose lowered point lies above xy solves p_xy = xy + r n_xy(p),
        a contraction for r κ < 1 (:data:`OFFSET_STEPS` fixed-point steps from p_xy = xy).
        """
        q = np.asarray(xy, dtype=np.float64)
        p, h = q, None
        for _ in range(OFFSET_STEPS):
            H, slope, _, h = self.ground(p, h)
            n = _normal(slope)
            p = q + self.foot_radius * n[..., :2]
        H, slope, _, _ = self.ground(p, h)
        out: F64 = H - self.foot_radius * _normal(slope)[..., 2]
        return out

    def interpolate(self, xy: F64) -> F64:
        """The grid's height at xy (..., 2) as MuJoCo interpolates it (two triangles per cell) [m]."""
        xy = np.asarray(xy, dtype=np.float64)
        dx, dy = self.spacing
        ny, nx = self.elevation.shape
        gx = (xy[..., 0] - self.region.x_min) / dx
        gy = (xy[..., 1] - self.region.y_min) / dy
        c = np.clip(np.floor(gx).astype(np.int64), 0, nx - 2)
        r = np.clip(np.floor(gy).astype(np.int64), 0, ny - 2)
        u, v = gx - c, gy - r
        e = self.elevation
        z00, z10, z01, z11 = e[r, c], e[r, c + 1], e[r + 1, c], e[r + 1, c + 1]
        lower = z00 + u * (z10 - z00) + v * (z11 - z10)  # u ≥ v: triangle (00, 10, 11)
        upper = z00 + v * (z01 - z00) + u * (z11 - z01)  # u < v: triangle (00, 01, 11)
        out: F64 = np.where(u >= v, lower, upper)
        return out

    # ------------------------------------------------------------------ the Ground interface
    def _below(self, p: F64) -> tuple[F64, F64]:
        """H and its slope below points p (..., 3) near the ground (Newton from their own z:
        first derivatives only, the plant asks this every tick)."""
        p = np.asarray(p, dtype=np.float64)
        xy = p[..., :2]
        h = self.graph.height(xy, p[..., 2] - (0.0 if self.bumps is None else self.bumps.evaluate(xy)[0]))
        slope = self.graph.slope(xy, h)
        if self.bumps is None:
            return h, slope
        b, bs, _ = self.bumps.evaluate(xy)
        return h + b, slope + bs

    def height(self, p: F64) -> F64:
        """Signed height of points p (..., 3) above the intended ground, (z − H) n_z [m]
        (the distance to first order: exact on planes, O(d² κ) otherwise)."""
        p = np.asarray(p, dtype=np.float64)
        H, slope = self._below(p)
        out: F64 = (p[..., 2] - H) * _normal(slope)[..., 2]
        return out

    def normal_at(self, p: F64) -> F64:
        """Unit upward normal of the intended ground below points p (..., 3), from the exact slopes
        at the grid vertices interpolated bilinearly (off by O(Δ² max|∇³H|), ~1e-4 rad on the demo
        surfaces; the plant asks it every tick, so it costs a lookup, not a Newton solve)."""
        p = np.asarray(p, dtype=np.float64)
        ny, nx = self.elevation.shape
        g = (p[..., :2] - (self.region.x_min, self.region.y_min)) / self.spacing  # grid coordinates (x, y)
        cell = np.minimum(np.clip(g, 0.0, None).astype(np.int64), (nx - 2, ny - 2))
        w = np.clip(g - cell, 0.0, 1.0)
        c, r = cell[..., 0], cell[..., 1]
        u, v = w[..., :1], w[..., 1:]
        s = self.vertex_slope
        lower = s[r, c] + u * (s[r, c + 1] - s[r, c])
        upper = s[r + 1, c] + u * (s[r + 1, c + 1] - s[r + 1, c])
        return _normal(lower + v * (upper - lower))

    def describe(self) -> str:
        """The grid and the bound, in one line."""
        ny, nx = self.elevation.shape
        dx, dy = self.spacing
        r = self.region
        return (f'height field of surface {self.expression!r}: {nx} x {ny} samples, spacing {dx * 1e3:.1f} x '
                f'{dy * 1e3:.1f} mm over x [{r.x_min:.3f}, {r.x_max:.3f}] m, y [{r.y_min:.3f}, {r.y_max:.3f}] m; '
                f'error <= {self.error * 1e3:.3f} mm measured at {CHECK_POINTS}x{CHECK_POINTS} points per cell '
                f'(a-priori bound (dx^2 + dy^2) {SAFETY:g} max|D2 H| / 8 = {self.bound * 1e3:.3f} mm, |D2 H| <= '
                f'{self.curvature:.3g} 1/m; goal {self.tol * 1e3:.3f} mm)')


def _check_points(region: Region, nx: int, ny: int) -> F64:
    """(my, mx, 2) points: every cell divided :data:`CHECK_POINTS` times along x and y, edges included."""
    k = CHECK_POINTS
    X, Y = np.meshgrid(np.linspace(region.x_min, region.x_max, k * (nx - 1) + 1),
                       np.linspace(region.y_min, region.y_max, k * (ny - 1) + 1))
    return np.stack([X, Y], axis=-1)


def height_field_ground(surface: Surface, region: Region, near: F64, *, roughness: Roughness | None = None,
                        quiet: F64 | None = None, foot_radius: float = 0.002, tol: float = DEFAULT_TOL,
                        ) -> GroundHeightField:
    """The height field of ``surface`` (plus ``roughness``) over ``region``, within ``tol`` of it.

    Args:
        surface: the walking surface (a graph z = h(x, y) over the region).
        region: the rectangle the ground covers [m].
        near: (K, 3) points on the surface over the region (the planned feet): which root of F.
        roughness: unmodelled bumps added to the ground (None: none).
        quiet: (K, 2) points whose bump cells stay flat (the initial footholds).
        foot_radius: r [m], the lowering (the plant's ``PlantSettings.foot_radius``).
        tol: the error goal [m] (default 0.5 mm).

    Raises:
        ParameterError: the surface is not a height graph over the region (:func:`height_graph`),
            or it is curved on the scale of the feet (spacing below 2 mm, or curvature radius
            below the foot radius), or a bad ``tol``.
    """
    if not (math.isfinite(tol) and tol > 0.0):
        msg = f'height field tol: expected a finite number > 0 m, got {tol!r}'
        raise ParameterError(msg)
    name = f'surface {surface.expression!r}' + (f' with {roughness.label()}' if roughness else '')
    graph = height_graph(surface, region, near)
    bumps = None if roughness is None else bump_field(
        roughness, (region.x_min, region.x_max), (region.y_min, region.y_max), quiet)
    expression = surface.expression + (f' + {roughness.label()}' if roughness else '')
    probe = GroundHeightField(expression, graph, bumps, region, foot_radius, np.zeros((2, 2)), tol, 0.0, 0.0, 0.0,
                              np.zeros((2, 2, 2)))
    lx, ly = region.size
    step = min(0.01, roughness.wavelength / 8.0) if roughness else 0.01
    X, Y = np.meshgrid(np.linspace(region.x_min, region.x_max, max(2, math.ceil(lx / step) + 1)),
                       np.linspace(region.y_min, region.y_max, max(2, math.ceil(ly / step) + 1)))
    _, _, hess, _ = probe.ground(np.stack([X, Y], axis=-1))
    M = float(_spectral(hess).max())
    if M * foot_radius >= 0.5:
        msg = (f'{name}: curved on the scale of the feet (|D2 H| up to {M:.3g} 1/m, curvature radius '
               f'{1.0 / M:.3g} m against a foot radius of {foot_radius:g} m)')
        raise ParameterError(msg)
    spacing = MAX_SPACING if M == 0.0 else min(MAX_SPACING, math.sqrt(4.0 * tol / (SAFETY * M)))
    for _ in range(4):
        if spacing < MIN_SPACING:
            msg = (f'{name}: curved on the scale of the feet: a height field within {tol * 1e3:g} mm needs a grid '
                   f'spacing of {spacing * 1e3:.2f} mm < {MIN_SPACING * 1e3:g} mm (|D2 H| up to {M:.3g} 1/m)')
            raise ParameterError(msg)
        nx, ny = math.ceil(lx / spacing) + 1, math.ceil(ly / spacing) + 1
        if nx * ny > MAX_VERTICES:
            msg = f'{name}: a height field within {tol * 1e3:g} mm needs {nx} x {ny} samples (> {MAX_VERTICES})'
            raise ParameterError(msg)
        Xv, Yv = np.meshgrid(np.linspace(region.x_min, region.x_max, nx), np.linspace(region.y_min, region.y_max, ny))
        vertices = np.stack([Xv, Yv], axis=-1)
        elevation = probe.lowered_height(vertices)
        slope = probe.ground(vertices)[1]
        dx, dy = lx / (nx - 1), ly / (ny - 1)
        bound = (dx * dx + dy * dy) * SAFETY * M / 8.0
        field = GroundHeightField(expression, graph, bumps, region, foot_radius, elevation, tol, bound, 0.0, M, slope)
        check = _check_points(region, nx, ny)
        error = float(np.abs(field.interpolate(check) - field.lowered_height(check)).max())
        if error <= tol:
            return GroundHeightField(expression, graph, bumps, region, foot_radius, elevation, tol, bound, error, M,
                                     slope)
        spacing *= 0.9 * math.sqrt(tol / error)
    msg = f'{name}: no height field grid met the error goal of {tol * 1e3:g} mm (last measured {error * 1e3:.3g} mm)'
    raise ParameterError(msg)

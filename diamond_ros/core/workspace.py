"""Reachable workspace, singularity map and the working rectangle of the diamond robot [D].

The thesis leaves the workspace as future work (García Gálvez 2008, §1.2, §5.2.1: only "a rectangle
700 mm × 150 mm") and carries out no singularity analysis (§3.3). With the loop equations (T3.3),
(T3.14) differentiated and the passive rates eliminated (dot each loop with e(θ3), e(θ5)):

    x2 sin(θ3 − θ2) ω2 = e(θ3)ᵀ q̇,   x4 sin(θ5 − θ4) ω4 = e(θ5)ᵀ q̇,   i.e.  A q̇ = B θ̇a,

``A = [e(θ3)ᵀ; e(θ5)ᵀ]`` (direct, "parallel" Jacobian: singular when the distal bars are parallel,
type II) and ``B = diag(x2 Δ_L, x4 Δ_R)`` (inverse, "serial" Jacobian: singular when a loop is
stretched or folded, type I, the workspace boundary); ``J24 = B⁻¹ A`` (T4.142). Distances to the
singularities are inverse condition numbers 1/κ ∈ [0, 1] (1/κ = σ_min/σ_max, 0 at a singularity):

* serial: ``min(1/κ(J23), 1/κ(J45))``, the loops' own two-bar Jacobians (TA.1), (TA.10);
* parallel: ``1/κ(A)``;
* actuation: ``1/κ(J24)``, the local conditioning index of the map τ = J24⁻ᵀ Q from the tool force
  to the motor torques (Huang et al. 2004 chose the Diamond's link lengths by this Jacobian's
  condition number); it vanishes at both kinds. The working rectangle bounds this one.

Both assembly branches of the IK are mapped: the robot's (``p.branch``, the diamond mode) and the
one with both elbows flipped; reachability is the same (the reach annuli of (T3.8), (T3.19)), the
conditioning is not. Decision record: docs/decisions/diamond-workspace-rectangle.md.

# code      meaning                                                        unit  shape
# xs, ys    grid coordinates of the map                                    m     (nx,), (ny,)
# reach     both loops strictly inside their reach annuli                  —     (ny, nx)
# serial    min(1/κ(J23), 1/κ(J45))                                        1     (ny, nx)
# parallel  1/κ([e(θ3)ᵀ; e(θ5)ᵀ])                                          1     (ny, nx)
# lci       1/κ(J24)                                                       1     (ny, nx)
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import checked_array

from .ik import e, ik_position, reach_slack
from .params import DiamondParams

__all__ = [
    'ConditioningMap',
    'Rectangle',
    'WorkspaceMap',
    'check_path',
    'conditioning',
    'flipped_branch',
    'largest_rectangle',
    'working_rectangle',
    'workspace_map',
]

DEFAULT_MIN_LCI = 0.3  # [1] the working rectangle's bound on 1/κ(J24) (decision record above)
DEFAULT_BOX = (-0.40, 0.40, -0.45, 0.05)  # [m] x_min, x_max, y_min, y_max of the map: the whole reach
DEFAULT_STEP = 0.002  # [m] grid spacing of the map


class ConditioningMap(NamedTuple):
    """Inverse condition numbers at reachable points (leading shape of q)."""

    serial: F64    # min(1/κ(J23), 1/κ(J45))
    parallel: F64  # 1/κ([e(θ3)ᵀ; e(θ5)ᵀ])
    lci: F64       # 1/κ(J24)


class WorkspaceMap(NamedTuple):
    """The map of one IK branch on a grid; measures are NaN where a point is not reachable."""

    branch: tuple[int, int, int, int]
    xs: F64
    ys: F64
    reach: np.ndarray  # (ny, nx) bool
    measures: ConditioningMap  # each (ny, nx)


class Rectangle(NamedTuple):
    """An axis-aligned rectangle of the plane [m]."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    @property
    def width(self) -> float:
        """x extent [m]."""
        return self.x_max - self.x_min

    @property
    def height(self) -> float:
        """y extent [m]."""
        return self.y_max - self.y_min

    def contains(self, q: F64, tol: float = 1e-9) -> np.ndarray:
        """Whether each point (..., 2) lies in the closed rectangle (to ``tol`` m)."""
        x, y = q[..., 0], q[..., 1]
        inside: np.ndarray = ((x >= self.x_min - tol) & (x <= self.x_max + tol)
                              & (y >= self.y_min - tol) & (y <= self.y_max + tol))
        return inside


def _inverse_condition(M: F64) -> F64:
    """σ_min / σ_max of stacked 2×2 matrices (0 where singular, NaN where not finite)."""
    finite = np.all(np.isfinite(M), axis=(-2, -1))
    sv = np.linalg.svd(np.where(finite[..., None, None], M, 0.0), compute_uv=False)
    with np.errstate(divide='ignore', invalid='ignore'):
        out: F64 = np.where(finite & (sv[..., 0] > 0.0), sv[..., -1] / sv[..., 0], 0.0)
    return out


def conditioning(p: DiamondParams, q: F64) -> ConditioningMap:
    """The three inverse condition numbers at reachable tool point(s) q (..., 2).

    Raises:
        ShapeError: q not (..., 2) or not finite.
        UnreachableError: a point outside the workspace.
    """
    ik = ik_position(p, q)
    ev = e(ik.theta)
    A = np.stack((ev[..., 1, :], ev[..., 3, :]), axis=-2)  # rows e(θ3)ᵀ, e(θ5)ᵀ
    serial = np.minimum(_inverse_condition(ik.J23), _inverse_condition(ik.J45))
    return ConditioningMap(serial, _inverse_condition(A), _inverse_condition(ik.J24))


def flipped_branch(p: DiamondParams) -> DiamondParams:
    """The same robot assembled with both elbows flipped (every arccos sign of (T3.8)–(T3.24) negated)."""
    b2, b3, b4, b5 = p.branch
    return dataclasses.replace(p, branch=(-b2, -b3, -b4, -b5))


def workspace_map(p: DiamondParams, box: tuple[float, float, float, float] = DEFAULT_BOX,
                  step: float = DEFAULT_STEP) -> WorkspaceMap:
    """Reachability and the conditioning measures on a grid of spacing ``step`` over ``box``.

    Args:
        p: robot description (its branch is mapped; :func:`flipped_branch` for the other).
        box: (x_min, x_max, y_min, y_max) [m].
        step: grid spacing [m], > 0.

    Raises:
        ParameterError: an empty box or a step that is not positive.
    """
    x0, x1, y0, y1 = (float(v) for v in box)
    if not (step > 0.0 and x1 > x0 and y1 > y0):
        msg = f'box = {box}, step = {step!r}: expected x_min < x_max, y_min < y_max and step > 0 m'
        raise ParameterError(msg)
    xs: F64 = x0 + step * np.arange(round((x1 - x0) / step) + 1, dtype=np.float64)
    ys: F64 = y0 + step * np.arange(round((y1 - y0) / step) + 1, dtype=np.float64)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1)  # (ny, nx, 2)
    slack_L, slack_R = reach_slack(p, grid)
    reach = (slack_L > 0.0) & (slack_R > 0.0)
    inside = conditioning(p, grid[reach])
    measures = []
    for values in inside:
        full = np.full(reach.shape, np.nan)
        full[reach] = values
        measures.append(full)
    return WorkspaceMap(p.branch, xs, ys, reach, ConditioningMap(*measures))


def largest_rectangle(ok: np.ndarray) -> tuple[int, int, int, int] | None:
    """Largest-area all-True axis-aligned sub-block of a boolean (ny, nx) grid, by grid points.

    The classic histogram method: per row, the heights of True runs ending there and a monotone
    stack of them; O(ny · nx). Area counts grid cells between the corner points.

    Returns:
        (iy0, iy1, ix0, ix1) inclusive index bounds, or None if fewer than 2 × 2 points are True.
    """
    ny, nx = ok.shape
    heights = np.zeros(nx, dtype=int)
    best, where = 0, None
    for iy in range(ny):
        heights = np.where(ok[iy], heights + 1, 0)
        stack: list[int] = []
        for ix in range(nx + 1):
            h = heights[ix] if ix < nx else 0
            while stack and heights[stack[-1]] >= h:
                top = stack.pop()
                left = stack[-1] + 1 if stack else 0
                rows, cols = int(heights[top]), ix - left
                area = (rows - 1) * (cols - 1)
                if rows >= 2 and cols >= 2 and area > best:
                    best, where = area, (iy - rows + 1, iy, left, ix - 1)
            stack.append(ix)
    return where


def working_rectangle(wmap: WorkspaceMap, min_lci: float = DEFAULT_MIN_LCI) -> Rectangle:
    """The largest axis-aligned rectangle of grid points that are reachable with 1/κ(J24) ≥ ``min_lci``.

    Raises:
        ParameterError: ``min_lci`` outside (0, 1), or no rectangle of 2 × 2 grid points qualifies.
    """
    if not 0.0 < min_lci < 1.0:
        msg = f'min_lci: expected in (0, 1) (an inverse condition number), got {min_lci!r}'
        raise ParameterError(msg)
    ok = wmap.reach & (np.nan_to_num(wmap.measures.lci, nan=0.0) >= min_lci)
    found = largest_rectangle(ok)
    if found is None:
        msg = f'min_lci = {min_lci:.6g}: no working rectangle (no 2 x 2 grid points with 1/kappa(J24) >= it)'
        raise ParameterError(msg)
    iy0, iy1, ix0, ix1 = found
    return Rectangle(float(wmap.xs[ix0]), float(wmap.xs[ix1]), float(wmap.ys[iy0]), float(wmap.ys[iy1]))


def check_path(rect: Rectangle, q: F64, t: F64 | None = None, *, what: str = 'path') -> None:
    """Refuse a path that leaves the working rectangle; the first offending point is named.

    Args:
        rect: the working region.
        q: path points [m], (N, 2).
        t: their times [s], (N,), to name the time too.
        what: the path's name in the message.

    Raises:
        ShapeError: q not (..., 2) or not finite.
        ParameterError: a point outside ``rect`` (its index, time, coordinates and the bounds).
    """
    q = checked_array(q, (2,), 'q')
    outside = ~rect.contains(q)
    if np.any(outside):
        k = int(np.argmax(outside.ravel()))
        x, y = q.reshape(-1, 2)[k]
        when = '' if t is None else f' (t = {float(np.ravel(t)[k]):.6g} s)'
        msg = (f'{what} leaves the working region at point {k}{when}: (x, y) = ({x:.6g}, {y:.6g}) m, outside '
               f'x in [{rect.x_min:.6g}, {rect.x_max:.6g}] m, y in [{rect.y_min:.6g}, {rect.y_max:.6g}] m')
        raise ParameterError(msg)

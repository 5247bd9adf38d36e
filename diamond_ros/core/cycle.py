"""The pick-and-place test cycle of the diamond robot: its path geometry and its timeline [A].

The thesis calls the semi-ellipse "typical of pick-and-place" (García Gálvez 2008, §5.2.1) but
gives no cycle; industrial parallel pickers are judged on the standard cycle (Adept: 25 mm up,
305 mm across, 25 mm down, and back). Here, scaled to this robot (decision record
docs/decisions/diamond-test-cycle.md):

* **go** path from the pick point A to the place point B at the working height: ``'standard'``
  — lift ``h`` (25 mm), transfer the stroke L, lower ``h``, the two corners blended by quintic
  Bézier curves that meet the straight lines with their tangent and zero curvature (so the path is
  G², and with a timing of continuous ṡ, s̈ the velocity and acceleration are continuous);
  ``'semi_ellipse'`` — the thesis' shape, x = x_c − (L/2) cos φ, y = y_w + h sin φ (vertical
  tangents at A and B);
* the path is resampled by arc length s ∈ [0, S] and interpolated by a cubic spline (C², so
  q'(s) and q''(s) are continuous); **back** is the go path reversed;
* one cycle: dwell at A (the gripper closes; the payload is **picked at the dwell's end**), go,
  dwell at B (the gripper opens; the payload is **placed at the dwell's end**), back.
  Durations are whole ticks, so the pick and place events fall on tick stamps.

# code     meaning                                                       unit   shape
# A, B     pick and place points (x, y)                                  m      (2,)
# h        lift height (up at A, down at B)                              m      ()
# blend    corner blend distance of the standard shape (≤ h, ≤ L/2)      m      ()
# s, S     arc length along the go path, its total                      m      ()
# q, dq, ddq  path point and its derivatives d/ds, d²/ds²               m, 1, 1/m  (..., 2)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.interpolate import CubicSpline

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

__all__ = ['SHAPES', 'CyclePath', 'PathPoint', 'cycle_path']

SHAPES: tuple[str, str] = ('standard', 'semi_ellipse')
LIFT = 0.025  # [m] the standard cycle's 25 mm up and down
DEFAULT_BLEND = 0.020  # [m] corner blend distance: 5 mm of straight vertical approach remain
_SPACING = 2.5e-4  # [m] arc-length spacing of the spline knots


class PathPoint(NamedTuple):
    """Path point(s) and derivatives with respect to arc length, leading shape of s."""

    q: F64    # (..., 2) [m]
    dq: F64   # (..., 2) dq/ds [1]
    ddq: F64  # (..., 2) d²q/ds² [1/m]


def _bezier5(P: F64, u: F64) -> F64:
    """Quintic Bézier curve with control points P (6, 2) at parameters u (n,) → (n, 2)."""
    binom = np.array([1.0, 5.0, 10.0, 10.0, 5.0, 1.0])
    k = np.arange(6)
    basis = binom * u[:, None] ** k * (1.0 - u[:, None]) ** (5 - k)
    out: F64 = basis @ P
    return out


def _corner(C: F64, u_in: F64, u_out: F64, d: float, n: int) -> F64:
    """G² blend of the corner C between the directions u_in, u_out at distance d (n points).

    Control points in thirds along both lines: P0..P2 on the incoming line, P3..P5 on the outgoing
    one, so B''(0) and B''(1) lie along the lines (zero curvature where the blend meets them).
    """
    P = np.array([C - d * u_in, C - (2 / 3) * d * u_in, C - (1 / 3) * d * u_in,
                  C + (1 / 3) * d * u_out, C + (2 / 3) * d * u_out, C + d * u_out])
    return _bezier5(P, np.linspace(0.0, 1.0, n))


def _line(P0: F64, P1: F64, n: int) -> F64:
    return P0 + np.linspace(0.0, 1.0, n)[:, None] * (P1 - P0)


def _dense_standard(A: F64, B: F64, h: float, d: float) -> F64:
    up, down, across = np.array([0.0, 1.0]), np.array([0.0, -1.0]), np.sign(B[0] - A[0]) * np.array([1.0, 0.0])
    C1, C2 = A + h * up, B + h * up
    pieces = [_line(A, C1 - d * up, 200), _corner(C1, up, across, d, 4000),
              _line(C1 + d * across, C2 - d * across, 2000), _corner(C2, across, down, d, 4000),
              _line(C2 + d * down, B, 200)]
    return np.concatenate([piece[1:] if k else piece for k, piece in enumerate(pieces)])


def _dense_semi_ellipse(A: F64, B: F64, h: float) -> F64:
    phi = np.linspace(0.0, np.pi, 20000)
    xc, a = 0.5 * (A[0] + B[0]), 0.5 * (B[0] - A[0])
    return np.stack((xc - a * np.cos(phi), A[1] + h * np.sin(phi)), -1)


@dataclass(frozen=True)
class CyclePath:
    """The go path of a cycle by arc length (the back path is it reversed). Build with :func:`cycle_path`."""

    shape: str
    A: tuple[float, float]
    B: tuple[float, float]
    h: float
    blend: float
    spline: CubicSpline
    bc_type: str  # the spline's end conditions

    @property
    def length(self) -> float:
        """Arc length S of the go path [m]."""
        return float(self.spline.x[-1])

    @property
    def stroke(self) -> float:
        """Horizontal distance |B − A| [m]."""
        return abs(self.B[0] - self.A[0])

    def at(self, s: F64 | float, *, back: bool = False) -> PathPoint:
        """Point and derivatives at arc length(s) s ∈ [0, S] (clipped), of the go or the back path."""
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.length)
        if back:
            u = self.length - s
            return PathPoint(self.spline(u), -self.spline(u, 1), self.spline(u, 2))
        return PathPoint(self.spline(s), self.spline(s, 1), self.spline(s, 2))

    def points(self, n: int = 2001) -> F64:
        """``n`` points of the go path, equally spaced in arc length, (n, 2) [m]."""
        return self.at(np.linspace(0.0, self.length, n)).q


def cycle_path(A: tuple[float, float], B: tuple[float, float], *, shape: str = 'standard', h: float = LIFT,
               blend: float = DEFAULT_BLEND) -> CyclePath:
    """The go path from A to B (same height) with lift ``h``, of the given shape.

    Raises:
        ParameterError: unknown shape, A and B not at one height or coincident, h or blend out of range.
    """
    if shape not in SHAPES:
        msg = f'shape: unknown transfer shape {shape!r}; valid: {", ".join(SHAPES)}'
        raise ParameterError(msg)
    a, b = np.asarray(A, dtype=np.float64), np.asarray(B, dtype=np.float64)
    if a.shape != (2,) or b.shape != (2,) or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        msg = f'A, B: expected two finite points (x, y) [m], got {A!r}, {B!r}'
        raise ParameterError(msg)
    if a[1] != b[1] or a[0] == b[0]:
        msg = f'A, B: expected two points at one working height and apart, got {A!r}, {B!r}'
        raise ParameterError(msg)
    if not h > 0.0:
        msg = f'h: lift height must be > 0 m, got {h!r}'
        raise ParameterError(msg)
    L = abs(b[0] - a[0])
    if shape == 'standard' and not 0.0 < blend <= min(h, 0.5 * L):
        msg = f'blend: expected in (0, min(h, stroke/2)] = (0, {min(h, 0.5 * L):.6g}] m, got {blend!r}'
        raise ParameterError(msg)
    dense = _dense_standard(a, b, h, blend) if shape == 'standard' else _dense_semi_ellipse(a, b, h)
    s_dense = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(dense, axis=0).T))))
    n = int(np.ceil(s_dense[-1] / _SPACING)) + 1
    s_knots = np.linspace(0.0, s_dense[-1], n)
    knots = np.stack([np.interp(s_knots, s_dense, dense[:, k]) for k in range(2)], -1)
    # the standard shape ends in straight lines (zero curvature: 'natural'); the semi-ellipse turns
    # sharply at A and B (curvature L / (2 h²)), where 'not-a-knot' keeps its tangent
    bc = 'natural' if shape == 'standard' else 'not-a-knot'
    spline = CubicSpline(s_knots, knots, bc_type=bc)
    return CyclePath(shape, (float(a[0]), float(a[1])), (float(b[0]), float(b[1])), float(h), float(blend), spline, bc)

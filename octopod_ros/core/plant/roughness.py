"""Rough ground the plan does not know: seeded, bounded bumps added to the plant's height field.

The bumps are *value noise* (Perlin, "An image synthesizer", SIGGRAPH 1985, the lattice form):
on a square lattice of spacing λ anchored at the world origin, each lattice point (i, j) draws one
value v_ij uniform in [−A, A] from its own generator, seeded by (seed, i, j) — so the bumps at a
place do not depend on the walk's region —, and between lattice points

    b(x, y) = Σ_corners v · w(1 − |Δu|) w(1 − |Δv|),   w(t) = 6t⁵ − 15t⁴ + 10t³ (Perlin 2002's fade),

a convex combination of the four corner values (so |b| ≤ A exactly) that is C² (w′ and w″ vanish
at 0 and 1: the height field's curvature bound exists). Lattice points whose cells hold a
``quiet`` point (the robot's initial footholds) are 0, so the robot starts on the smooth surface.
The plan walks the smooth surface; only the plant's ground carries b (an unmodelled disturbance).

# code        meaning                                            unit  shape
# amplitude   A, the bound |b| ≤ A                               m     ()
# wavelength  λ, the lattice spacing (bump width ≈ λ)            m     ()
# b, slope, hessian  b, ∇b, ∇²b at points (x, y)                 m…    (...), (..., 2), (..., 2, 2)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

__all__ = ['BumpField', 'Roughness', 'bump_field']

MIN_WAVELENGTH = 0.02
"""Shortest bump wavelength [m]: ten foot radii (the feet are 2 mm spheres)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class Roughness:
    """Unmodelled bumps of the plant's ground (validated on construction).

    Attributes:
        amplitude: A, the largest |bump| [m] (e.g. 0.01 for ±1 cm).
        wavelength: λ, the lattice spacing of the noise [m].
        seed: the noise's seed (the same seed, the same ground).
        flat_start: the cells under the robot's initial footholds are flat (it starts at rest on
            the planned surface).
    """

    amplitude: float
    wavelength: float
    seed: int = 0
    flat_start: bool = True

    def __post_init__(self) -> None:
        a, lam = self.amplitude, self.wavelength
        if isinstance(a, bool) or not isinstance(a, (int, float)) or not (math.isfinite(a) and a > 0.0):
            msg = f'roughness amplitude: expected a finite number > 0 m, got {a!r}'
            raise ParameterError(msg)
        if (isinstance(lam, bool) or not isinstance(lam, (int, float))
                or not (math.isfinite(lam) and lam >= MIN_WAVELENGTH)):
            msg = f'roughness wavelength: expected a finite number >= {MIN_WAVELENGTH} m, got {lam!r}'
            raise ParameterError(msg)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            msg = f'roughness seed: expected an integer >= 0, got {self.seed!r}'
            raise ParameterError(msg)
        if not 2.0 * a <= lam:
            msg = (f'roughness: amplitude {a!r} m is more than half the wavelength {lam!r} m (slopes '
                   f'beyond 45 degrees are walls, not bumps)')
            raise ParameterError(msg)

    def label(self) -> str:
        """Short text for messages and run names: ``bumps A=0.01 lambda=0.3 seed=0``."""
        return f'bumps A={self.amplitude:g} lambda={self.wavelength:g} seed={self.seed}'


def _fade(t: F64) -> tuple[F64, F64, F64]:
    """w(t) = 6t⁵ − 15t⁴ + 10t³ and its first two derivatives."""
    w = t * t * t * (t * (6.0 * t - 15.0) + 10.0)
    w1 = 30.0 * t * t * (t - 1.0) ** 2
    w2 = 60.0 * t * (t - 1.0) * (2.0 * t - 1.0)
    return w, w1, w2


class BumpField(NamedTuple):
    """The bumps over a lattice window (from :func:`bump_field`).

    Attributes:
        roughness: what they were made from.
        i0, j0: lattice indices of the window's first column and row.
        values: (rows, cols) lattice values v_ij [m], row j − j0, column i − i0.
    """

    roughness: Roughness
    i0: int
    j0: int
    values: F64

    def evaluate(self, xy: F64) -> tuple[F64, F64, F64]:
        """b (...), ∇b (..., 2) and ∇²b (..., 2, 2) at points xy (..., 2) inside the window."""
        lam = self.roughness.wavelength
        xy = np.asarray(xy, dtype=np.float64)
        g = xy / lam
        cell = np.floor(g)
        t = g - cell
        ci = cell[..., 0].astype(np.int64) - self.i0
        cj = cell[..., 1].astype(np.int64) - self.j0
        rows, cols = self.values.shape
        if np.any((ci < 0) | (ci >= cols - 1) | (cj < 0) | (cj >= rows - 1)):
            msg = 'bump field: a point lies outside the lattice window it was built for'
            raise ParameterError(msg)
        v = self.values
        v00, v10, v01, v11 = v[cj, ci], v[cj, ci + 1], v[cj + 1, ci], v[cj + 1, ci + 1]
        wx, wx1, wx2 = _fade(t[..., 0])
        wy, wy1, wy2 = _fade(t[..., 1])
        a = v00 + wx * (v10 - v00)  # along x at the cell's lower and upper rows
        c = v01 + wx * (v11 - v01)
        b = a + wy * (c - a)
        dx_row = (1.0 - wy) * (v10 - v00) + wy * (v11 - v01)
        bx = wx1 * dx_row / lam
        by = wy1 * (c - a) / lam
        bxx = wx2 * dx_row / lam**2
        byy = wy2 * (c - a) / lam**2
        bxy = wx1 * wy1 * (v11 - v01 - v10 + v00) / lam**2
        H = np.stack([np.stack([bxx, bxy], axis=-1), np.stack([bxy, byy], axis=-1)], axis=-2)
        return b, np.stack([bx, by], axis=-1), H


def _lattice_value(r: Roughness, i: int, j: int) -> float:
    """v_ij: one uniform draw in [−A, A] from the generator seeded by (seed, i, j)."""
    rng = np.random.default_rng([r.seed, i + 2**31, j + 2**31])
    return float(rng.uniform(-r.amplitude, r.amplitude))


def bump_field(roughness: Roughness, x_range: tuple[float, float], y_range: tuple[float, float],
               quiet: F64 | None = None) -> BumpField:
    """The bumps over the rectangle ``x_range`` × ``y_range`` [m].

    Args:
        roughness: amplitude, wavelength, seed.
        x_range, y_range: the rectangle the bumps must cover.
        quiet: (K, 2) points whose lattice cells stay flat (with ``roughness.flat_start``).
    """
    lam = roughness.wavelength
    i0, i1 = math.floor(x_range[0] / lam) - 1, math.floor(x_range[1] / lam) + 2
    j0, j1 = math.floor(y_range[0] / lam) - 1, math.floor(y_range[1] / lam) + 2
    values = np.array([[_lattice_value(roughness, i, j) for i in range(i0, i1 + 1)] for j in range(j0, j1 + 1)])
    if quiet is not None and roughness.flat_start:
        cells = np.floor(np.asarray(quiet, dtype=np.float64).reshape(-1, 2) / lam).astype(np.int64)
        for ci, cj in cells:
            values[cj - j0:cj - j0 + 2, ci - i0:ci - i0 + 2] = 0.0
    return BumpField(roughness, i0, j0, values)

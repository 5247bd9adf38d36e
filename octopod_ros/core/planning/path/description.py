"""The description of a body path: surface, curve, timing, body height, L_s, table resolution.

Silva Rico 2009, ch. IV: the thesis' inputs are the surface, the tracking curve and the total time;
h and L_s come from the robot description (docs/decisions/octopod-planning-cg-path.md,
docs/decisions/octopod-kinematics-placeholders.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from closed_chain_sim.core.errors import ParameterError

from ...params import BODY_HEIGHT, L_S
from ..curve import Curve
from ..surface import Surface


@dataclass(frozen=True, slots=True, kw_only=True)
class BodyPathParams:
    """Inputs of the body trajectory (the thesis' surface, curve and total time; plus h and L_s).

    Attributes:
        surface: walking surface F = 0, ∇F pointing away from the ground.
        curve: tracking curve r(γ) on the surface, defined for γ < gamma0 too (module 2 starts behind).
        gamma0, gamma_f: start and end parameter of module 1 ([A]; γ0 = 0 in eq. 4.4a,
            any value accepted here) [—].
        duration: total time t_f [s].
        h: CG height along the surface normal [A] [m].
        L_s: CG ↔ spherical-joint distance, r_s1 = (−L_s, 0, 0) (docs/decisions/octopod-kinematics-placeholders.md) [m].
        on_surface_tol: accepted |F(r)|/‖∇F‖ on the curve [m].
        n_panels: Gauss–Legendre panels of the arc-length table over module 1's range.
        gamma_min: lowest γ the curve is defined at (None: unbounded, extended as needed).
        search_window: how far behind CG1 (arc length, in units of 2 L_s) to look for CG2.
    """

    surface: Surface
    curve: Curve
    gamma0: float = 0.0
    gamma_f: float
    duration: float = 40.0
    h: float = BODY_HEIGHT
    L_s: float = L_S
    on_surface_tol: float = 1e-6
    n_panels: int = 1024
    gamma_min: float | None = None
    search_window: float = 3.0

    def __post_init__(self) -> None:
        if not isinstance(self.surface, Surface):
            msg = f'surface: expected a Surface, got {type(self.surface).__name__}'
            raise ParameterError(msg)
        if not isinstance(self.curve, Curve):
            msg = f'curve: expected a Curve, got {type(self.curve).__name__}'
            raise ParameterError(msg)
        for key in ('gamma0', 'gamma_f', 'duration', 'h', 'L_s', 'on_surface_tol', 'search_window'):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                msg = f'{key}: expected a finite number, got {value!r}'
                raise ParameterError(msg)
        for key in ('duration', 'L_s', 'on_surface_tol', 'search_window'):
            if getattr(self, key) <= 0.0:
                msg = f'{key}: expected > 0, got {getattr(self, key)!r}'
                raise ParameterError(msg)
        if self.h < 0.0:
            msg = f'h: body height must be >= 0 m, got {self.h!r}'
            raise ParameterError(msg)
        if not self.gamma_f > self.gamma0:
            msg = f'gamma_f must exceed gamma0, got gamma0={self.gamma0!r}, gamma_f={self.gamma_f!r}'
            raise ParameterError(msg)
        if not isinstance(self.n_panels, int) or self.n_panels < 8:
            msg = f'n_panels: expected an int >= 8, got {self.n_panels!r}'
            raise ParameterError(msg)
        if self.gamma_min is not None and not self.gamma_min < self.gamma0:
            msg = f'gamma_min must be < gamma0, got {self.gamma_min!r}'
            raise ParameterError(msg)

    def where(self) -> str:
        """The curve and the surface, as messages name them."""
        return f'curve {self.curve.name} on surface {self.surface.expression!r}'

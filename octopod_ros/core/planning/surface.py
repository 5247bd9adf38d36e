"""Walking surfaces F(x, y, z) = 0 (Silva Rico 2009, §4.2.1, eq. 4.7).

A :class:`Surface` holds the implicit equation as a checked sympy expression (never executed user
code, :mod:`.expressions`) and its analytic gradient. The sign of F must make ∇F point away from the
ground (e.g. ``F = z − h(x, y)``), so that ``n = ∇F/‖∇F‖`` is the module z axis [A]
(docs/decisions/octopod-planning-module1-frame.md).

# code     thesis     meaning                                           unit  shape
# F        F          implicit surface function                         m     (...)
# grad     ∇F         gradient, ∂F/∂(x, y, z)                           1     (..., 3)
# n        e_{2,1}    unit surface normal ∇F/‖∇F‖ (module z axis)       1     (..., 3)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy as sp

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite, check_shape

from .expressions import Work, compile_expression, differentiate, parse_expression

XYZ = ('x', 'y', 'z')


def _num(value: float) -> str:
    """A float as an expression literal (exact repr, no exponent surprises)."""
    return repr(float(value))


@dataclass(frozen=True, slots=True)
class Surface:
    """Implicit surface ``F(x, y, z) = 0`` given as an expression string.

    Attributes:
        expression: F in the names x, y, z, e.g. ``'z - 0.05*sin(2*x)'``.
        name: label for messages (default: the expression).
        F_sym: the checked sympy F; grad_sym: its exact gradient (∂F/∂x, ∂F/∂y, ∂F/∂z).
        work: symbolic work of building them [tree nodes], at most ``expressions.MAX_WORK``.
    """

    expression: str
    name: str = ''
    F_sym: sp.Expr = field(init=False, repr=False, compare=False)
    grad_sym: tuple[sp.Expr, sp.Expr, sp.Expr] = field(init=False, repr=False, compare=False)
    work: int = field(init=False, repr=False, compare=False)
    _F: Any = field(init=False, repr=False, compare=False)
    _grad: Any = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        expr = parse_expression(self.expression, XYZ, name=f'surface {self.name}'.strip())
        symbols = sp.symbols(XYZ, real=True)
        if not expr.free_symbols & set(symbols):
            msg = f'surface {self.expression!r}: F does not depend on x, y or z'
            raise ParameterError(msg)
        # bounded symbolic work (docs/decisions/octopod-planning-bounded-expressions.md)
        work = Work(f'surface {self.expression!r}')
        object.__setattr__(self, 'F_sym', expr)
        object.__setattr__(self, '_F', compile_expression(expr, symbols, work, step='F'))
        grad = tuple(differentiate(expr, s, work, step=f'dF/d{s}') for s in symbols)
        object.__setattr__(self, 'grad_sym', grad)
        object.__setattr__(self, '_grad', [compile_expression(g, symbols, work, step=f'dF/d{s}')
                                           for g, s in zip(grad, symbols, strict=True)])
        object.__setattr__(self, 'work', work.used)
        if not self.name:
            object.__setattr__(self, 'name', self.expression)

    @property
    def symbols(self) -> tuple[sp.Symbol, sp.Symbol, sp.Symbol]:
        """The sympy symbols x, y, z of :attr:`F_sym`."""
        x, y, z = sp.symbols(XYZ, real=True)
        return x, y, z

    def value(self, p: F64) -> F64:
        """F(p) for points p (..., 3) → (...)."""
        p = as_array(p, 'p')
        check_shape(p, (3,), 'p')
        out: F64 = self._F(p[..., 0], p[..., 1], p[..., 2])
        return out

    def gradient(self, p: F64) -> F64:
        """∇F(p) for points p (..., 3) → (..., 3)."""
        p = as_array(p, 'p')
        check_shape(p, (3,), 'p')
        return np.stack([g(p[..., 0], p[..., 1], p[..., 2]) for g in self._grad], axis=-1)

    def normal(self, p: F64) -> F64:
        """Unit normal ∇F/‖∇F‖ (eq. 4.7) at points p (..., 3) → (..., 3).

        Raises:
            ParameterError: ∇F = 0 or non-finite at some point (the first one is named).
        """
        g = self.gradient(p)
        norm = np.linalg.norm(g, axis=-1)
        bad = ~(norm > 1e-12)
        if np.any(bad):
            index = tuple(int(i) for i in np.argwhere(bad)[0])
            point = np.asarray(p)[index]
            msg = f'surface {self.expression!r}: zero or undefined gradient at point {point.tolist()}'
            raise ParameterError(msg)
        unit: F64 = g / norm[..., None]
        return unit

    def project(self, p: F64, *, tol: float = 1e-12, max_iter: int = 30) -> F64:
        """Project points onto F = 0 by Newton steps along the gradient, p ← p − F ∇F/‖∇F‖².

        Args:
            p: points (..., 3) near the surface [m].
            tol: residual |F|/‖∇F‖ accepted [m].
            max_iter: iteration limit.

        Returns:
            Points on the surface (..., 3).

        Raises:
            ParameterError: no convergence (names the first point).
        """
        q: F64 = np.array(as_array(p, 'p'), dtype=np.float64)
        check_finite(q, 'p')
        for _ in range(max_iter):
            g = self.gradient(q)
            F = self.value(q)
            gg = np.einsum('...i,...i->...', g, g)
            if np.any(~(gg > 0.0)):
                break
            q = q - (F / gg)[..., None] * g
            if np.all(np.abs(F) <= tol * np.sqrt(gg)):
                return q
        g = self.gradient(q)
        with np.errstate(all='ignore'):
            residual = np.abs(self.value(q)) / np.linalg.norm(g, axis=-1)
        bad = ~(residual <= 1e-9)
        if np.any(bad):
            index = tuple(int(i) for i in np.argwhere(bad)[0])
            msg = (f'surface {self.expression!r}: projection of point {np.asarray(p)[index].tolist()} '
                   f'onto the surface did not converge (|F|/|grad F| = {residual[index]:.3g} m)')
            raise ParameterError(msg)
        return q


def as_surface(value: Surface | str) -> Surface:
    """A Surface as given, or built from an expression string F(x, y, z).

    Raises:
        ParameterError: neither a Surface nor a string (and the errors of a bad expression).
    """
    if isinstance(value, str):
        return Surface(value)
    if not isinstance(value, Surface):
        msg = f'surface: expected a Surface or an expression string, got {type(value).__name__}'
        raise ParameterError(msg)
    return value


# --- built-in surfaces (all pass through the same parser) -------------------------------------

def plane(z0: float = 0.0) -> Surface:
    """Horizontal plane ``z = z0`` (the thesis example walk, F = z)."""
    return Surface(f'z - ({_num(z0)})', name=f'plane z={z0:g}')


def tilted_plane(slope_x: float = 0.0, slope_y: float = 0.0, z0: float = 0.0) -> Surface:
    """Plane ``z = z0 + slope_x·x + slope_y·y`` (normal up)."""
    return Surface(f'z - ({_num(z0)}) - ({_num(slope_x)})*x - ({_num(slope_y)})*y',
                   name=f'tilted plane {slope_x:g}x + {slope_y:g}y')


def paraboloid(a: float, z0: float = 0.0) -> Surface:
    """Bowl (a > 0) or dome (a < 0) ``z = z0 + a (x² + y²)``."""
    return Surface(f'z - ({_num(z0)}) - ({_num(a)})*(x**2 + y**2)', name=f'paraboloid a={a:g}')


def sinusoidal_terrain(amplitude: float, wavelength: float, *, along: str = 'x') -> Surface:
    """Corrugated terrain ``z = A sin(2π u / λ)`` with u = x or y.

    Raises:
        ParameterError: wavelength not > 0, or ``along`` not 'x' / 'y'.
    """
    if along not in ('x', 'y'):
        msg = f"sinusoidal_terrain: along must be 'x' or 'y', got {along!r}"
        raise ParameterError(msg)
    if not wavelength > 0.0:
        msg = f'sinusoidal_terrain: wavelength must be > 0 m, got {wavelength!r}'
        raise ParameterError(msg)
    return Surface(f'z - ({_num(amplitude)})*sin(2*pi*{along}/({_num(wavelength)}))',
                   name=f'sinusoidal A={amplitude:g} lambda={wavelength:g}')


def cylinder(radius: float) -> Surface:
    """Outside of a circular cylinder about the x axis, ``F = sqrt(y² + z²) − ρ`` (normal outward).

    Raises:
        ParameterError: radius not > 0.
    """
    if not radius > 0.0:
        msg = f'cylinder: radius must be > 0 m, got {radius!r}'
        raise ParameterError(msg)
    return Surface(f'sqrt(y**2 + z**2) - ({_num(radius)})', name=f'cylinder rho={radius:g}')

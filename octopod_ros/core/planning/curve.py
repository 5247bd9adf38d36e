"""Parametric tracking curves r(γ) = x(γ) i + y(γ) j + z(γ) k (Silva Rico 2009, §4.2.1, eq. 4.1).

A :class:`Curve` holds three checked expressions in ``gamma`` (never executed user code,
:mod:`.expressions`). The curve must be defined for γ below the start value as well: module 2
starts behind module 1 (§4.2.2; docs/decisions/octopod-planning-module2-placement.md).

# code     thesis   meaning                              unit   shape
# gamma    γ        curve parameter                      any    (N,)
# r        r(γ)     curve point                          m      (N, 3)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from closed_chain_sim.core.errors import ParameterError

from .expressions import Work, parse_expression, substitute
from .surface import Surface, _num

GAMMA = 'gamma'


@dataclass(frozen=True, slots=True)
class Curve:
    """Parametric curve ``r(γ) = (x(γ), y(γ), z(γ))`` given as three expression strings.

    Attributes:
        x, y, z: expressions in ``gamma``, e.g. ``('gamma', '0', '0')``.
        name: label for messages (default: the three expressions).
    """

    x: str
    y: str
    z: str
    name: str = ''
    r_sym: tuple[sp.Expr, sp.Expr, sp.Expr] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        exprs = tuple(parse_expression(text, (GAMMA,), name=f'curve {axis}(gamma)')
                      for axis, text in zip('xyz', (self.x, self.y, self.z), strict=True))
        object.__setattr__(self, 'r_sym', exprs)
        if not self.name:
            object.__setattr__(self, 'name', f'({self.x}, {self.y}, {self.z})')

    @property
    def gamma(self) -> sp.Symbol:
        """The sympy symbol γ of :attr:`r_sym`."""
        return sp.Symbol(GAMMA, real=True)


# --- built-in curves ------------------------------------------------------------------------

def line(start: tuple[float, float, float] = (0.0, 0.0, 0.0),
         direction: tuple[float, float, float] = (1.0, 0.0, 0.0)) -> Curve:
    """Straight line ``r = start + γ · d̂`` (γ is arc length; the thesis' 3 m example walk).

    Raises:
        ParameterError: zero direction.
    """
    d = np.asarray(direction, dtype=np.float64)
    norm = float(np.linalg.norm(d))
    if not norm > 0.0:
        msg = f'line: direction must be non-zero, got {direction!r}'
        raise ParameterError(msg)
    d = d / norm
    x, y, z = (f'({_num(p)}) + ({_num(u)})*gamma' for p, u in zip(start, d, strict=True))
    return Curve(x, y, z, name=f'line from {tuple(start)} along {tuple(float(u) for u in d.round(6))}')


def circle(radius: float, center: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Curve:
    """Horizontal circle (arc) of radius ρ, counter-clockwise, γ the angle from −y.

    ``r = c + ρ (sin γ, −cos γ, 0)``: at γ = 0 the point is ``c − ρ ŷ`` heading +x, so a walk
    starting at γ = 0 leaves like the straight-line example and turns left.

    Raises:
        ParameterError: radius not > 0.
    """
    if not radius > 0.0:
        msg = f'circle: radius must be > 0 m, got {radius!r}'
        raise ParameterError(msg)
    cx, cy, cz = (_num(c) for c in center)
    rho = _num(radius)
    return Curve(f'{cx} + {rho}*sin(gamma)', f'{cy} - {rho}*cos(gamma)', f'{cz}',
                 name=f'circle rho={radius:g}')


def helix(radius: float, pitch: float) -> Curve:
    """Helix on the cylinder ``sqrt(y² + z²) = ρ`` about the x axis (:func:`.surface.cylinder`).

    ``r = (p γ / 2π, −ρ sin γ, ρ cos γ)``: it starts on top of the cylinder (normal +z), advances
    ``p`` along x per turn and winds to the right (−y) first.

    Raises:
        ParameterError: radius not > 0.
    """
    if not radius > 0.0:
        msg = f'helix: radius must be > 0 m, got {radius!r}'
        raise ParameterError(msg)
    rho, c = _num(radius), _num(pitch / (2.0 * math.pi))
    return Curve(f'{c}*gamma', f'-{rho}*sin(gamma)', f'{rho}*cos(gamma)',
                 name=f'helix rho={radius:g} pitch={pitch:g}')


def on_height_field(surface: Surface, x: str, y: str, name: str = '') -> Curve:
    """Lift a planar curve (x(γ), y(γ)) onto a height field ``F = z − f(x, y)``.

    Args:
        surface: a surface whose F has ∂F/∂z ≡ 1 (e.g. :func:`.surface.sinusoidal_terrain`).
        x, y: expressions in ``gamma``.
        name: label.

    Raises:
        ParameterError: F is not literally of the form ``z − f(x, y)`` (∂F/∂z = 1 without
            simplification), a bad expression, or f(x(γ), y(γ)) too complex or not finite.
    """
    xs, ys, zs = surface.symbols
    # F = z − f(x, y) read off exactly: ∂F/∂z is the number 1 and z − F is free of z (no simplify
    # or expand, whose cost is unbounded: docs/decisions/octopod-planning-bounded-expressions.md)
    f = zs - surface.F_sym
    if surface.grad_sym[2] != 1 or zs in f.free_symbols:
        msg = f'on_height_field: surface {surface.expression!r} is not of the form z - f(x, y)'
        raise ParameterError(msg)
    # Validate x, y through the parser, then substitute symbolically (no strings re-parsed).
    xe = parse_expression(x, (GAMMA,), name='curve x(gamma)')
    ye = parse_expression(y, (GAMMA,), name='curve y(gamma)')
    work = Work(f'curve ({x}, {y}) on surface {surface.expression!r}')
    ze = substitute(f, {xs: xe, ys: ye}, work, step='z(gamma) = f(x(gamma), y(gamma))')
    curve = Curve(x, y, '0', name=name or f'({x}, {y}) on {surface.name}')
    object.__setattr__(curve, 'r_sym', (xe, ye, ze))
    object.__setattr__(curve, 'z', str(ze))
    return curve

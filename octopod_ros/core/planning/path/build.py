"""Building a body path: sympy derivatives under the work budget, the arc-length table, input checks.

:func:`build_body_path` differentiates r(γ) and G(γ) = ∇F(r(γ)) three times with sympy (bounded:
docs/decisions/octopod-planning-bounded-expressions.md), tabulates the arc length of the CG path
with 8-point Gauss–Legendre panels, room behind γ0 included for module 2
(docs/decisions/octopod-planning-arc-length-inversion.md,
docs/decisions/octopod-planning-module2-placement.md), and checks the curve and the surface at
every quadrature node, naming the first γ where they fail.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import sympy as sp

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from ..expressions import Work, compile_expression, differentiate, ordinal, substitute
from .body_path import GL_NODES, GL_WEIGHTS, BodyPath
from .description import BodyPathParams
from .motion import first_not_finite
from .moving_frame import dot

#: the arc-length table reaches at most MAX_BACK_SPAN · (γf − γ0) behind γ0 (module 2 starts there), in at most
#: MAX_BACK_PANELS · n_panels panels (wider than the forward ones beyond that): a short walk or a
#: slowly parametrised curve cannot ask for millions of panels (docs/decisions/octopod-planning-bounded-expressions.md)
MAX_BACK_SPAN = 32.0
MAX_BACK_PANELS = 8


@np.errstate(all='ignore')  # overflow and NaN on the table are refused explicitly
def build_body_path(params: BodyPathParams) -> BodyPath:
    """Compile the CG path, tabulate its arc length and validate the inputs (§4.2.1).

    The composite G(γ) = ∇F(r(γ)) and r(γ) are differentiated three times with sympy; the table
    covers [γ_lo, γ_f] with γ_lo far enough behind γ0 for module 2.

    Raises:
        ParameterError: the curve leaves the surface, ∇F = 0, a degenerate tangent (r' = 0 or
            c' ∥ n), a non-finite value, or too little curve behind γ0 — naming the curve, the
            surface and the γ where it fails.
    """
    P = params
    gsym = P.curve.gamma
    xs, ys, zs = P.surface.symbols
    r_sym = list(P.curve.r_sym)
    sub = {xs: r_sym[0], ys: r_sym[1], zs: r_sym[2]}
    work = Work(P.where())  # bounded symbolic work (docs/decisions/octopod-planning-bounded-expressions.md)
    grad_sym = [substitute(g, sub, work, step=f'dF/d{v}(r(gamma))')
                for g, v in zip(P.surface.grad_sym, 'xyz', strict=True)]
    F_on_curve = compile_expression(substitute(P.surface.F_sym, sub, work, step='F(r(gamma))'), [gsym], work,
                                    step='F(r(gamma))')

    def derivs(exprs: list[sp.Expr], labels: list[str]) -> list[list[Any]]:
        """Compiled exprs and their γ-derivatives up to the 3rd (the 4th is never built)."""
        out, cur = [], exprs
        for k in range(4):
            out.append([compile_expression(e, [gsym], work, step=f'{label}, derivative {k}')
                        for e, label in zip(cur, labels, strict=True)])
            if k < 3:
                cur = [differentiate(e, gsym, work, step=f'the {ordinal(k + 1)} derivative of {label} in gamma')
                       for e, label in zip(cur, labels, strict=True)]
        return out

    r_f = derivs(r_sym, ['x(gamma)', 'y(gamma)', 'z(gamma)'])
    G_f = derivs(grad_sym, ['dF/dx(r(gamma))', 'dF/dy(r(gamma))', 'dF/dz(r(gamma))'])
    dummy = BodyPath(P, 1.0, P.gamma0, r_f, G_f, np.array([P.gamma0, P.gamma_f]), np.zeros(2), 0.0)

    # room behind γ0 for module 2: need search_window · 2 L_s of arc length
    need = P.search_window * 2.0 * P.L_s + 4.0 * P.L_s
    span = P.gamma_f - P.gamma0
    max_back = MAX_BACK_SPAN * span  # at most MAX_BACK_SPAN · n_panels panels behind γ0
    lo = P.gamma0
    if P.gamma_min is not None:
        lo = max(P.gamma_min, P.gamma0 - max_back)
    else:
        back = 0.25 * span
        while True:
            lo = P.gamma0 - back
            nodes = np.linspace(lo, P.gamma0, 257)
            with np.errstate(all='ignore'):
                sp_ = dummy.speed(nodes)
            if not np.all(np.isfinite(sp_)):
                break
            if np.trapezoid(sp_, nodes) >= need or back >= max_back:
                break  # too little room shows as the module-2 start error when module 2 is placed
            back = min(2.0 * back, max_back)
    # panels: n_panels over [γ0, γf], the same width behind, at most MAX_BACK_PANELS · n_panels of them
    width = span / P.n_panels
    n_back = math.ceil((P.gamma0 - lo) / width)
    edges: F64 = P.gamma0 + width * np.arange(-n_back, P.n_panels + 1, dtype=np.float64)
    if n_back > MAX_BACK_PANELS * P.n_panels:  # far behind (short walk, slow curve): wider panels there
        n_back = MAX_BACK_PANELS * P.n_panels
        behind = P.gamma0 - (P.gamma0 - lo) * np.arange(n_back, 0, -1, dtype=np.float64) / n_back
        edges = np.concatenate([behind, edges[edges >= P.gamma0]])
    edges[0] = max(edges[0], lo)
    a, b = edges[:-1], edges[1:]
    half = 0.5 * (b - a)
    nodes = a[:, None] + half[:, None] * (1.0 + GL_NODES)
    _validate_nodes(P, dummy, F_on_curve, np.sort(np.concatenate([nodes.ravel(), edges])))
    speed = dummy.speed(nodes)
    cum = np.concatenate([[0.0], np.cumsum(half * (speed @ GL_WEIGHTS))])
    i0 = n_back
    s0 = float(cum[i0])
    path = BodyPath(P, float(cum[-1] - s0), float(edges[0]), r_f, G_f, edges, cum, s0, work.used)
    if not path.S > 0.0:
        msg = f'curve {P.curve.name}: zero arc length between gamma0 and gamma_f'
        raise ParameterError(msg)
    return path


def _validate_nodes(P: BodyPathParams, path: BodyPath, F_on_curve: Any, g: F64) -> None:
    """Check the curve and surface at the quadrature nodes; name the first failing γ."""
    where = P.where()
    with np.errstate(all='ignore'):
        r = path.curve_derivs(g, 3)
        Gs = path.gradient_derivs(g, 3)
        F = F_on_curve(g)
    bad = first_not_finite({'r(gamma)': r[0], "r'(gamma)": r[1], 'grad F(r(gamma))': Gs[0], 'F(r(gamma))': F})
    if bad is not None:
        name, k, problem = bad
        msg = (f'{where}: not finite at gamma={g[k]:.6g}: {name} {problem} there (the curve and surface must '
               f'be defined on [{g.min():.6g}, {g.max():.6g}], including room behind gamma0 for module 2, '
               f'docs/decisions/octopod-planning-module2-placement.md; set gamma_min if the curve ends there)')
        raise ParameterError(msg)
    G = Gs[0]
    gn = np.linalg.norm(G, axis=-1)
    if np.any(gn <= 1e-12):
        k = int(np.argmax(gn <= 1e-12))
        msg = f'{where}: zero surface gradient at gamma={g[k]:.6g}, point {r[0][k].round(6).tolist()}'
        raise ParameterError(msg)
    off = np.abs(F) / gn
    if np.any(off > P.on_surface_tol):
        k = int(np.argmax(off))
        msg = (f'{where}: the curve is not on the surface: |F|/|grad F| = {off[k]:.3g} m > '
               f'{P.on_surface_tol:g} m at gamma={g[k]:.6g}')
        raise ParameterError(msg)
    rn = np.linalg.norm(r[1], axis=-1)
    if np.any(rn <= 1e-9):
        k = int(np.argmax(rn <= 1e-9))
        msg = f"{where}: degenerate tangent r'(gamma) = 0 at gamma={g[k]:.6g}"
        raise ParameterError(msg)
    higher = {f'the {ordinal(j)} derivative of {name} in gamma': values[j]
              for name, values in (('r(gamma)', r), ('grad F(r(gamma))', Gs)) for j in (1, 2, 3)}
    bad = first_not_finite(higher)
    if bad is not None:  # the body accelerations need them all
        name, k, problem = bad
        msg = f'{where}: {name} {problem} at gamma={g[k]:.6g} (docs/decisions/octopod-planning-bounded-expressions.md)'
        raise ParameterError(msg)
    n = G / gn[:, None]
    with np.errstate(all='ignore'):
        c = path.cg_derivs(g)[0]
    lateral = np.linalg.norm(np.cross(n, c[1]), axis=-1) / np.linalg.norm(c[1], axis=-1)
    degenerate = ~(lateral > 1e-6) | ~(dot(c[1], r[1]) > 0.0)  # c' must run along r' (h < radius of curvature)
    if np.any(degenerate):
        k = int(np.argmax(degenerate))
        msg = (f"{where}: degenerate CG-path tangent at gamma={g[k]:.6g} (c' = 0 or parallel to the "
               f'normal; body height h={P.h:g} m exceeds the radius of curvature?)')
        raise ParameterError(msg)

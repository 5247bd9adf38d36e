"""Predicted tree sizes of a derivative and of a substitution, before sympy computes them.

The work budget (:mod:`.budget`) refuses a step whose predicted size would exceed what is left, so
sympy never starts a step that could run long (docs/decisions/octopod-planning-bounded-expressions.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import sympy as sp

from .constants import Scan

# Chain- and product-rule sizes. sympy's canonical form merges and drops terms, and sometimes adds a
# few (2*(a + b) -> 2*a + 2*b, (a*b)**2 -> a**2*b**2): its result is within a factor 2 of the
# prediction (test_expressions checks it on generated trees), usually well below it.
#: |f'(a)| = c + k |a| in sympy's form, as (c, k): sin' = cos(a) (1, 1), cos' = -sin(a) (3, 1),
#: tan' = tan(a)**2 + 1 (5, 1), asin' = (1 - a**2)**(-1/2) (8, 1), acos' = -(…) (10, 1),
#: atan' = (a**2 + 1)**-1 (6, 1), tanh' = 1 - tanh(a)**2 (7, 1), log' = a**-1 (2, 1), Abs' = sign(a);
#: atan2(y, x)' = (x y' − y x')/(x² + y²), per argument (9, 2); anything else (10, 3)
_DERIVATIVE_SIZE: dict[type[sp.Basic], tuple[int, int]] = {
    sp.sin: (1, 1), sp.cos: (3, 1), sp.tan: (5, 1), sp.asin: (8, 1), sp.acos: (10, 1), sp.atan: (6, 1),
    sp.sinh: (1, 1), sp.cosh: (1, 1), sp.tanh: (7, 1), sp.exp: (1, 1), sp.log: (2, 1),
    sp.Abs: (1, 1), sp.sign: (3, 1), sp.atan2: (9, 2),
}


def derivative_size(expr: sp.Basic, symbol: sp.Symbol) -> int:
    """Predicted tree size of ``d expr / d symbol`` written out by the chain and product rules
    (sympy's result is at most twice this; one pass over the distinct nodes)."""
    scan, dep, memo = Scan(), dict[sp.Basic, bool](), dict[sp.Basic, int]()

    def depends(e: sp.Basic) -> bool:
        known = dep.get(e)
        if known is None:
            known = e == symbol or any(depends(a) for a in e.args)
            dep[e] = known
        return known

    def size(e: sp.Basic) -> int:
        known = memo.get(e)
        if known is None:
            known = _derivative_node_size(e, symbol, scan.size, depends, size)
            memo[e] = known
        return known

    return max(1, size(expr))  # a derivative is at least the node 0


def _derivative_node_size(e: sp.Basic, symbol: sp.Symbol, n: Callable[[sp.Basic], int],
                          depends: Callable[[sp.Basic], bool], D: Callable[[sp.Basic], int]) -> int:
    """Size of d e from the sizes n and derivative sizes D of its arguments (one rule per node kind)."""
    if not depends(e):
        return 0
    if e == symbol:
        return 1
    args = e.args
    if e.is_Add:
        return 1 + sum(D(a) for a in args)
    if e.is_Mul:  # Σ_i a_1 … a_i' … a_m
        total = sum(n(a) for a in args)
        return 1 + sum(1 + D(a) + total - n(a) for a in args if depends(a))
    if e.is_Pow:
        base, exponent = args
        if not depends(exponent):  # x · b**(x − 1) · b'
            return 4 + n(base) + 2 * n(exponent) + D(base)
        if not depends(base):  # b**x · log(b) · x'
            return 3 + n(e) + n(base) + D(exponent)
        return 8 + n(e) + 2 * n(base) + n(exponent) + D(base) + D(exponent)
    c, k = _DERIVATIVE_SIZE.get(type(e), (10, 3))  # f(a, …): Σ_i f_i'(a, …) · a_i'
    inner = sum(n(a) for a in args)
    return 1 + sum(1 + c + k * inner + D(a) for a in args if depends(a))


def substitution_size(expr: sp.Basic, mapping: Mapping[sp.Symbol, sp.Basic]) -> int:
    """Predicted tree size of ``expr.subs(mapping)``: every occurrence of a symbol replaced (sympy's
    result is at most twice this)."""
    scan, memo = Scan(), dict[sp.Basic, int]()

    def size(e: sp.Basic) -> int:
        known = memo.get(e)
        if known is None:
            known = scan.size(mapping[e]) if e in mapping else 1 + sum(size(a) for a in e.args)
            memo[e] = known
        return known

    return size(expr)

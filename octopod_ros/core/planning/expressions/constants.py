"""float64 values of constant sub-expressions, tree sizes, and expressions as short message text.

Every sub-expression without a variable is evaluated with the :mod:`math` module, node by node and
memoised (:class:`Scan`), never with sympy's arbitrary precision: one float operation per distinct
node whatever the magnitudes, so ``exp(exp(exp(100)))`` is known to be beyond float range at once
(docs/decisions/octopod-planning-bounded-expressions.md). A constant must be real and of magnitude
at most :data:`MAX_MAGNITUDE`; a compiled expression may hold only :data:`FLOAT_FUNCTIONS`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import sympy as sp

MAX_MAGNITUDE = 1.0e300  # |value| of any constant sub-expression (float64 ends at 1.8e308)


def _sign(value: float) -> float:
    return math.copysign(1.0, value) if value else 0.0


#: sympy function classes a compiled expression may contain → their float64 evaluation
#: (``sqrt`` is a power in sympy; ``Abs``/``sign`` appear through ``sqrt(x**2) = |x|``)
FLOAT_FUNCTIONS: dict[type[sp.Basic], Callable[..., float]] = {
    sp.sin: math.sin, sp.cos: math.cos, sp.tan: math.tan,
    sp.asin: math.asin, sp.acos: math.acos, sp.atan: math.atan, sp.atan2: math.atan2,
    sp.sinh: math.sinh, sp.cosh: math.cosh, sp.tanh: math.tanh,
    sp.exp: math.exp, sp.log: math.log, sp.Abs: abs, sp.sign: _sign,
}


def _float_of(expr: sp.Basic, args: list[float]) -> float:
    """float64 value of one node from its arguments' values (may raise OverflowError & co.)."""
    if expr.is_Rational:
        p, q = int(expr.p), int(expr.q)
        return p / q  # exact big-int division: OverflowError beyond float range
    if expr.is_Float or expr.is_NumberSymbol:
        return float(expr)
    if any(math.isnan(a) for a in args):
        return math.nan
    if expr.is_Add:
        return math.fsum(args)
    if expr.is_Mul:
        return math.prod(args)
    if expr.is_Pow:
        value = args[0] ** args[1]
        return value if isinstance(value, float) else math.nan  # complex: a negative base
    function = FLOAT_FUNCTIONS.get(type(expr))
    if function is None:
        return math.nan  # zoo, nan, oo, I, DiracDelta, …: not a real float
    return float(function(*args))


class Scan:
    """Memoised facts about the nodes of sympy trees (each distinct node visited once).

    ``size``: tree size (nodes counted with multiplicity); ``value``: float64 value of a node
    without free symbols (inf beyond float range, nan if not real or undefined).
    """

    def __init__(self) -> None:
        self._size: dict[sp.Basic, int] = {}
        self._value: dict[sp.Basic, float] = {}
        self._free: dict[sp.Basic, bool] = {}

    def size(self, expr: sp.Basic) -> int:
        known = self._size.get(expr)
        if known is None:
            known = 1 + sum(self.size(a) for a in expr.args)
            self._size[expr] = known
        return known

    def is_constant(self, expr: sp.Basic) -> bool:
        known = self._free.get(expr)
        if known is None:
            known = not expr.is_Symbol and all(self.is_constant(a) for a in expr.args)
            self._free[expr] = known
        return known

    def value(self, expr: sp.Basic) -> float:
        known = self._value.get(expr)
        if known is None:
            args = [self.value(a) for a in expr.args]
            try:
                known = _float_of(expr, args)
            except OverflowError:
                known = math.inf
            except (ValueError, ZeroDivisionError, TypeError):
                known = math.nan
            self._value[expr] = known
        return known

    def constant_problem(self, expr: sp.Basic) -> str | None:
        """Why the constant ``expr`` is refused (not real, beyond float range), or None."""
        value = self.value(expr)
        if math.isnan(value):
            return 'is not a finite real number (division by zero, complex, or outside the domain)'
        if not abs(value) <= MAX_MAGNITUDE:
            return f'grows beyond float range (|value| > {MAX_MAGNITUDE:.0e})'
        return None

    def problem(self, expr: sp.Basic) -> tuple[sp.Basic, str] | None:
        """First node of ``expr`` that cannot be compiled: an out-of-range constant or a function
        outside :data:`FLOAT_FUNCTIONS`; None if there is none."""
        stack, seen = [expr], set()
        while stack:
            node = stack.pop()
            if node in seen:
                continue
            seen.add(node)
            if self.is_constant(node):
                why = self.constant_problem(node)
                if why is not None:
                    return _innermost(self, node, why), why
                continue
            if isinstance(node, sp.Function) and type(node) not in FLOAT_FUNCTIONS:
                return node, f'involves {type(node).__name__}, not one of the whitelisted smooth functions'
            stack.extend(node.args)
        return None


def _innermost(scan: Scan, node: sp.Basic, why: str) -> sp.Basic:
    """The deepest sub-expression of a refused constant that is refused for the same reason."""
    for arg in node.args:
        if scan.constant_problem(arg) == why:
            return _innermost(scan, arg, why)
    return node


def constant_value(expr: sp.Expr) -> float:
    """float64 value of an expression without free symbols (inf beyond float range, nan if not real).

    Computed node by node with the :mod:`math` module, so its cost is one float operation per
    distinct node whatever the magnitudes (sympy's ``evalf`` of ``exp(exp(exp(100)))`` does not end).
    """
    return Scan().value(expr)


def tree_size(expr: sp.Basic) -> int:
    """Number of nodes of ``expr`` counted with multiplicity (the work measure of :class:`Work`)."""
    return Scan().size(expr)


def short_text(expr: sp.Basic, limit: int = 80) -> str:
    """``expr`` for a message: at most ``limit`` characters, a huge number as its magnitude."""
    if expr is sp.zoo:
        return 'zoo (a division by zero)'
    if expr.is_Rational:
        p, q = abs(int(expr.p)), int(expr.q)
        digits = (p.bit_length() - q.bit_length()) * math.log10(2.0)
        if abs(digits) > 15:
            return f'a number of about 1e{digits:+.0f}'
    try:
        text = str(sp.sstr(expr))
    except ValueError:  # an integer beyond Python's str() digit limit inside
        text = f'a {type(expr).__name__} expression'
    return text if len(text) <= limit else text[: limit - 3] + '...'

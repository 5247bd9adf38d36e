"""Safe, bounded handling of user-supplied math expressions (surfaces F(x, y, z), curves r(γ)).

The thesis' inputs are "the general equation of the surface, the parametric equation of the tracking
curve and the total time" (Silva Rico 2009, abstract and conclusion 5). Users type them as strings. They are
**never evaluated as Python**: the string is parsed by :mod:`ast` (which only builds a syntax tree),
every node is checked against a whitelist, and the sympy expression is then *built from the checked
tree node by node* — no ``eval``, ``exec``, ``sympify`` or ``parse_expr`` ever sees user text
(docs/decisions/octopod-planning-expression-whitelist.md). Derivatives are taken with :func:`sympy.diff` and compiled
with :func:`sympy.lambdify` from the trusted sympy tree.

Accepted grammar: float/int literals, the allowed variable names, the constants ``pi`` and ``E``,
``+ - * / **`` and unary ``+ -``, and calls ``f(a)`` / ``atan2(a, b)`` of the whitelisted smooth
functions below. Rejected: attribute access, subscripts, lambdas, comprehensions, keywords, strings,
complex literals, comparisons, ``^`` (use ``**``), integer powers beyond :data:`MAX_EXPONENT`,
literals above :data:`MAX_LITERAL`, texts longer than :data:`MAX_LENGTH` or nested deeper than
:data:`MAX_DEPTH`.

Every symbolic step is **bounded** (docs/decisions/octopod-planning-bounded-expressions.md), so that
an expression is accepted or refused in well under 2 s and sympy is never left to run for minutes:

* **constants in float range**: every sub-expression without a variable is evaluated in float64 (the
  :mod:`math` module, never mpmath) as it is built, and as every derivative is built; it must be
  real and of magnitude at most :data:`MAX_MAGNITUDE`. sympy then never meets a constant such as
  ``exp(exp(exp(100)))``, whose decimal expansion (10^43 digits) its numerical evaluation would
  try to compute while sorting or simplifying terms;
* **a work budget**: the work of one build (a surface with its gradient; a body path with
  ∇F(r(γ)), r(γ) and their derivatives) is measured deterministically as the number of tree nodes
  sympy builds or compiles (:class:`Work`), at most :data:`MAX_WORK`. A derivative or a
  substitution is *predicted* first (:func:`derivative_size`, :func:`substitution_size`: the size
  the chain and product rules give) and refused before sympy computes it if it would exceed the
  budget; no ``simplify`` or ``expand`` is ever called;
* **only evaluable functions**: a compiled expression may hold only the whitelisted functions and
  ``Abs``/``sign`` (``sqrt(x**2)`` is ``|x|``); ``DiracDelta``, ``zoo``, ``nan`` and the like are
  refused with a message instead of failing inside the generated code.

Values computed on a grid are not checked here: :func:`compile_expression` returns inf/nan where
the expression overflows or is undefined, and its callers (the planner) refuse non-finite values
where they evaluate them, naming the γ or point.

# code        meaning                                                   shape
# text        the user's expression string                              str
# variables   allowed free symbols, e.g. ('x', 'y', 'z') or ('gamma',)  tuple[str, ...]
# nodes       tree size: sub-expressions counted with multiplicity      int
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import sympy as sp

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

MAX_LENGTH = 2000     # characters
MAX_DEPTH = 60        # syntax-tree depth
MAX_EXPONENT = 64     # |integer or float literal exponent|
MAX_LITERAL = 1.0e12  # |numeric literal|
MAX_MAGNITUDE = 1.0e300  # |value| of any constant sub-expression (float64 ends at 1.8e308)
MAX_WORK = 6_000      # tree nodes sympy may build or compile for one surface or one body path

#: whitelisted function names → sympy callables (smooth on their domains; arity in FUNCTION_ARITY)
FUNCTIONS: dict[str, Callable[..., sp.Expr]] = {
    'sin': sp.sin, 'cos': sp.cos, 'tan': sp.tan,
    'asin': sp.asin, 'acos': sp.acos, 'atan': sp.atan, 'atan2': sp.atan2,
    'sinh': sp.sinh, 'cosh': sp.cosh, 'tanh': sp.tanh,
    'exp': sp.exp, 'log': sp.log, 'sqrt': sp.sqrt,
}
FUNCTION_ARITY: dict[str, int] = {name: (2 if name == 'atan2' else 1) for name in FUNCTIONS}
CONSTANTS: dict[str, sp.Expr] = {'pi': sp.pi, 'E': sp.E}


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

_BINOPS: dict[type[ast.operator], Callable[[sp.Expr, sp.Expr], sp.Expr]] = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}

_ORDINALS = ('', '1st', '2nd', '3rd')


def ordinal(k: int) -> str:
    """'1st', '2nd', '3rd', '4th', … (for messages)."""
    return _ORDINALS[k] if 0 < k < len(_ORDINALS) else f'{k}th'


def _fail(name: str, text: str, problem: str) -> ParameterError:
    msg = f'{name} {text!r}: {problem}'
    return ParameterError(msg)


# ---------------------------------------------------------------------------- float64 constants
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


class _Scan:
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


def _innermost(scan: _Scan, node: sp.Basic, why: str) -> sp.Basic:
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
    return _Scan().value(expr)


def tree_size(expr: sp.Basic) -> int:
    """Number of nodes of ``expr`` counted with multiplicity (the work measure of :class:`Work`)."""
    return _Scan().size(expr)


# ---------------------------------------------------------------------------- size predictions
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
    scan, dep, memo = _Scan(), dict[sp.Basic, bool](), dict[sp.Basic, int]()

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
    scan, memo = _Scan(), dict[sp.Basic, int]()

    def size(e: sp.Basic) -> int:
        known = memo.get(e)
        if known is None:
            known = scan.size(mapping[e]) if e in mapping else 1 + sum(size(a) for a in e.args)
            memo[e] = known
        return known

    return size(expr)


# ---------------------------------------------------------------------------- the work budget
class Work:
    """Deterministic work measure of one build: tree nodes sympy builds or compiles, bounded.

    Each step is charged with the size of its result; a derivative or substitution is first
    refused if its *predicted* size would exceed what is left (:meth:`require`), so sympy never
    starts a step that could run long. The refusal names the build and the step.

    Attributes:
        what: the build, for messages, e.g. ``"surface 'z - sin(x)'"``.
        limit: the budget [nodes] (default :data:`MAX_WORK`).
        used: nodes charged so far.
    """

    def __init__(self, what: str, limit: int = MAX_WORK) -> None:
        self.what, self.limit, self.used = what, limit, 0
        self._scan = _Scan()

    def fail(self, problem: str) -> ParameterError:
        """A ParameterError naming the build."""
        return ParameterError(f'{self.what}: {problem}')

    def require(self, nodes: int, step: str) -> None:
        """Refuse ``step`` if ``nodes`` more would exceed the budget."""
        if self.used + nodes > self.limit:
            raise self.fail(f'too complex: {step} would have about {nodes} nodes, beyond the budget of '
                            f'{self.limit} for the whole expression '
                            f'(docs/decisions/octopod-planning-bounded-expressions.md)')

    def charge(self, expr: sp.Expr, step: str) -> sp.Expr:
        """Check ``expr`` (constants in range, evaluable functions) and charge its size; returns it."""
        found = self._scan.problem(expr)
        if found is not None:
            node, why = found
            raise self.fail(f'{step}: {_short(node)} {why}')
        nodes = self._scan.size(expr)
        self.require(nodes, step)
        self.used += nodes
        return expr


def _short(expr: sp.Basic, limit: int = 80) -> str:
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


def differentiate(expr: sp.Expr, symbol: sp.Symbol, work: Work, *, step: str) -> sp.Expr:
    """``sp.diff(expr, symbol)``, refused first if its predicted size exceeds the budget, then checked."""
    work.require(derivative_size(expr, symbol), step)
    return work.charge(sp.diff(expr, symbol), step)


def substitute(expr: sp.Expr, mapping: Mapping[sp.Symbol, sp.Expr], work: Work, *, step: str) -> sp.Expr:
    """``expr.subs(mapping)``, refused first if its predicted size exceeds the budget, then checked
    (e.g. ``log(z)`` on a curve with z = 0 gives ``zoo``, refused here)."""
    work.require(substitution_size(expr, mapping), step)
    return work.charge(expr.subs(dict(mapping)), step)


# ---------------------------------------------------------------------------- parsing
def _literal(node: ast.expr) -> float | None:
    """Value of a numeric literal, optionally signed (``-3``), else None."""
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
        inner = _literal(node.operand)
        if inner is None:
            return None
        return -inner if isinstance(node.op, ast.USub) else inner
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return float(node.value)
    return None


def _has_symbol(node: ast.AST, variables: Sequence[str]) -> bool:
    return any(isinstance(n, ast.Name) and n.id in variables for n in ast.walk(node))


class _Builder:
    """Checks one syntax tree against the whitelist and builds the sympy tree from it."""

    def __init__(self, text: str, variables: Sequence[str], name: str) -> None:
        self.text, self.variables, self.name = text, tuple(variables), name
        self.source = text.strip()
        self.symbols = {v: sp.Symbol(v, real=True) for v in variables}
        self.scan = _Scan()

    def fail(self, problem: str) -> ParameterError:
        return _fail(self.name, self.text, problem)

    def build(self, node: ast.expr, depth: int = 0) -> sp.Expr:
        """The sympy tree of ``node``; every constant sub-tree checked before it is used further."""
        expr = self.build_node(node, depth)
        if self.scan.is_constant(expr):
            why = self.scan.constant_problem(expr)
            if why is not None:
                segment = ast.get_source_segment(self.source, node) or sp.sstr(expr)
                raise self.fail(f'{segment} {why}')
        return expr

    def build_node(self, node: ast.expr, depth: int) -> sp.Expr:
        if depth > MAX_DEPTH:
            raise self.fail(f'nested deeper than {MAX_DEPTH} levels')
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise self.fail(f'literal {node.value!r} is not a real number')
            value = float(node.value)
            if not (math.isfinite(value) and abs(value) <= MAX_LITERAL):
                raise self.fail(f'numeric literal {node.value!r} exceeds {MAX_LITERAL:g}')
            if type(node.value) is int:
                return sp.Integer(node.value)
            return sp.Float(repr(node.value), 17)
        if isinstance(node, ast.Name):
            if node.id in self.symbols:
                return self.symbols[node.id]
            if node.id in CONSTANTS:
                return CONSTANTS[node.id]
            allowed = ', '.join([*self.variables, *CONSTANTS])
            hint = ' (a function name needs a call)' if node.id in FUNCTIONS else ''
            raise self.fail(f'unknown name {node.id!r}{hint}; allowed names: {allowed}')
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.USub):
                return -self.build(node.operand, depth + 1)
            if isinstance(node.op, ast.UAdd):
                return self.build(node.operand, depth + 1)
            raise self.fail(f'operator {type(node.op).__name__} is not allowed')
        if isinstance(node, ast.BinOp):
            op = type(node.op)
            if op is ast.BitXor:
                raise self.fail("'^' is not a power here; write '**'")
            if op not in _BINOPS:
                raise self.fail(f'operator {op.__name__} is not allowed (use + - * / **)')
            left, right = self.build(node.left, depth + 1), self.build(node.right, depth + 1)
            if op is ast.Pow:
                self.check_exponent(node.right)
                self.check_power_size(left, right)
            return _BINOPS[op](left, right)
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
                what = node.func.id if isinstance(node.func, ast.Name) else type(node.func).__name__
                raise self.fail(f'call of {what} is not allowed; functions: {", ".join(FUNCTIONS)}')
            fname = node.func.id
            if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
                raise self.fail(f'{fname}(): keyword or starred arguments are not allowed')
            if len(node.args) != FUNCTION_ARITY[fname]:
                raise self.fail(f'{fname}() takes {FUNCTION_ARITY[fname]} argument(s), got {len(node.args)}')
            args = [self.build(a, depth + 1) for a in node.args]
            return FUNCTIONS[fname](*args)
        raise self.fail(f'{type(node).__name__} syntax is not allowed')

    def check_power_size(self, base: sp.Expr, exponent: sp.Expr) -> None:
        """Refuse numeric powers whose value would have more than 300 digits (``(2**64)**64**...``)."""
        if not (base.is_Number and exponent.is_Number) or base == 0:
            return
        num, den = sp.fraction(sp.Rational(base) if base.is_Rational else base)
        if base.is_Rational:
            digits = (abs(int(num)).bit_length() - int(den).bit_length()) * math.log10(2.0)
        else:
            try:
                digits = math.log10(abs(float(base)))
            except (OverflowError, ValueError):
                digits = math.inf
        if abs(digits * float(exponent)) > 300.0:
            raise self.fail('a numeric power is too large (more than 300 digits)')

    def check_exponent(self, node: ast.expr) -> None:
        """Bound constant exponents: ``x**3`` ok, ``2**(2**99)`` and ``x**10**9`` rejected."""
        value = _literal(node)
        if value is not None:
            if abs(value) > MAX_EXPONENT:
                raise self.fail(f'exponent {value:g} exceeds {MAX_EXPONENT}')
            return
        if not _has_symbol(node, self.variables):
            raise self.fail('a constant exponent must be a plain number (e.g. x**3, not x**(2**10))')


def parse_expression(text: str, variables: Sequence[str], *, name: str = 'expression') -> sp.Expr:
    """Parse ``text`` into a sympy expression in ``variables`` without executing any code.

    Args:
        text: the user's expression, e.g. ``'z - 0.05*sin(2*x)'``.
        variables: allowed free symbols, e.g. ``('x', 'y', 'z')``.
        name: what the text is, for the error message, e.g. ``'surface'`` or ``'curve x(gamma)'``.

    Returns:
        The sympy expression; its symbols are real ``sympy.Symbol`` named as in ``variables``.

    Raises:
        ParameterError: not a string, empty, too long, a syntax error, any node outside the
            whitelist, or a constant sub-expression that is not real or grows beyond float range;
            the message names the expression and the problem.
    """
    if not isinstance(text, str):
        msg = f'{name}: expected an expression string, got {type(text).__name__}'
        raise ParameterError(msg)
    if len(text) > MAX_LENGTH:
        raise _fail(name, text[:40] + '...', f'longer than {MAX_LENGTH} characters')
    if not text.strip():
        raise _fail(name, text, 'empty expression')
    if '\x00' in text:
        raise _fail(name, text, 'contains a NUL character')
    try:
        tree = ast.parse(text.strip(), mode='eval')
    except SyntaxError as err:
        raise _fail(name, text, f'syntax error at column {err.offset}: {err.msg}') from None
    except (RecursionError, MemoryError, ValueError):
        raise _fail(name, text, 'cannot be parsed (too deeply nested)') from None
    builder = _Builder(text, variables, name)
    try:
        expr = builder.build(tree.body)
    except RecursionError:
        raise _fail(name, text, 'nested too deeply') from None
    if expr.has(sp.zoo, sp.nan, sp.oo, -sp.oo) or expr.has(sp.I):
        raise _fail(name, text, 'is not a finite real expression (division by zero or complex)')
    found = builder.scan.problem(expr)
    if found is not None:
        raise _fail(name, text, f'{_short(found[0])} {found[1]}')
    return expr


# ---------------------------------------------------------------------------- compilation
def compile_expression(expr: sp.Expr, symbols: Sequence[sp.Symbol], work: Work | None = None, *,
                       step: str = 'expression') -> Callable[..., F64]:
    """Compile a trusted sympy expression to a numpy function that always broadcasts.

    Args:
        expr: sympy expression (built by :func:`parse_expression` or derived from one).
        symbols: argument order.
        work: the build's budget, charged with the size of ``expr`` (None: a budget of its own).
        step: what ``expr`` is, for messages, e.g. ``'dF/dx'``.

    Returns:
        ``f(*arrays) -> F64`` of the broadcast shape of the arguments (constants broadcast too);
        inf or nan where the expression overflows or is undefined (callers check).

    Raises:
        ParameterError: ``expr`` holds an out-of-range constant or a non-evaluable function, or
            exceeds the work budget.
    """
    (work or Work(step)).charge(expr, f'compiling {step}')
    raw = sp.lambdify(list(symbols), expr, modules='numpy', cse=True, docstring_limit=0)  # no str(expr)

    def f(*args: F64) -> F64:
        shape = np.broadcast_shapes(*(np.shape(a) for a in args))
        with np.errstate(all='ignore'):
            out = np.asarray(raw(*args), dtype=np.float64)
        return np.broadcast_to(out, shape) if out.shape != shape else out

    return f

"""User expression text → sympy tree, through a whitelist of the syntax tree, without executing code.

The string is parsed by :mod:`ast` (which only builds a syntax tree), every node is checked against
the whitelist below, and the sympy expression is built from the checked tree node by node — no
``eval``, ``exec``, ``sympify`` or ``parse_expr`` ever sees user text
(docs/decisions/octopod-planning-expression-whitelist.md). Every constant sub-tree is checked to be
real and in float range as it is built.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Sequence

import sympy as sp

from closed_chain_sim.core.errors import ParameterError

from .constants import Scan, short_text

MAX_LENGTH = 2000     # characters
MAX_DEPTH = 60        # syntax-tree depth
MAX_EXPONENT = 64     # |integer or float literal exponent|
MAX_LITERAL = 1.0e12  # |numeric literal|

#: whitelisted function names → sympy callables (smooth on their domains; arity in FUNCTION_ARITY)
FUNCTIONS: dict[str, Callable[..., sp.Expr]] = {
    'sin': sp.sin, 'cos': sp.cos, 'tan': sp.tan,
    'asin': sp.asin, 'acos': sp.acos, 'atan': sp.atan, 'atan2': sp.atan2,
    'sinh': sp.sinh, 'cosh': sp.cosh, 'tanh': sp.tanh,
    'exp': sp.exp, 'log': sp.log, 'sqrt': sp.sqrt,
}
FUNCTION_ARITY: dict[str, int] = {name: (2 if name == 'atan2' else 1) for name in FUNCTIONS}
CONSTANTS: dict[str, sp.Expr] = {'pi': sp.pi, 'E': sp.E}

_BINOPS: dict[type[ast.operator], Callable[[sp.Expr, sp.Expr], sp.Expr]] = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}


def _fail(name: str, text: str, problem: str) -> ParameterError:
    msg = f'{name} {text!r}: {problem}'
    return ParameterError(msg)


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
        self.scan = Scan()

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
        raise _fail(name, text, f'{short_text(found[0])} {found[1]}')
    return expr


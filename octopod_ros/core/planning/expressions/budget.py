"""The deterministic work budget of one build, and the sympy steps charged to it.

:class:`Work` counts the tree nodes sympy builds or compiles for one surface or one body path, at
most :data:`MAX_WORK`; :func:`differentiate`, :func:`substitute` and :func:`compile_expression` are
the only ways the planner calls sympy on user expressions, each refused first when its predicted
size would exceed the budget (docs/decisions/octopod-planning-bounded-expressions.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
import sympy as sp

from closed_chain_sim.core.errors import ParameterError
from closed_chain_sim.core.types import F64

from .constants import Scan, short_text
from .sizes import derivative_size, substitution_size

MAX_WORK = 6_000      # tree nodes sympy may build or compile for one surface or one body path

_ORDINALS = ('', '1st', '2nd', '3rd')


def ordinal(k: int) -> str:
    """'1st', '2nd', '3rd', '4th', … (for messages)."""
    return _ORDINALS[k] if 0 < k < len(_ORDINALS) else f'{k}th'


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
        self._scan = Scan()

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
            raise self.fail(f'{step}: {short_text(node)} {why}')
        nodes = self._scan.size(expr)
        self.require(nodes, step)
        self.used += nodes
        return expr


def differentiate(expr: sp.Expr, symbol: sp.Symbol, work: Work, *, step: str) -> sp.Expr:
    """``sp.diff(expr, symbol)``, refused first if its predicted size exceeds the budget, then checked."""
    work.require(derivative_size(expr, symbol), step)
    return work.charge(sp.diff(expr, symbol), step)


def substitute(expr: sp.Expr, mapping: Mapping[sp.Symbol, sp.Expr], work: Work, *, step: str) -> sp.Expr:
    """``expr.subs(mapping)``, refused first if its predicted size exceeds the budget, then checked
    (e.g. ``log(z)`` on a curve with z = 0 gives ``zoo``, refused here)."""
    work.require(substitution_size(expr, mapping), step)
    return work.charge(expr.subs(dict(mapping)), step)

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

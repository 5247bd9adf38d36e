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

One job per module: :mod:`.parse` (text → sympy through the whitelist), :mod:`.constants` (float64
values of constant sub-expressions, tree sizes), :mod:`.sizes` (predicted sizes of derivatives and
substitutions), :mod:`.budget` (the work budget and the sympy steps charged to it, compilation).
Every public name is re-exported here (``from octopod_ros.core.planning.expressions import ...``).

# code        meaning                                                   shape
# text        the user's expression string                              str
# variables   allowed free symbols, e.g. ('x', 'y', 'z') or ('gamma',)  tuple[str, ...]
# nodes       tree size: sub-expressions counted with multiplicity      int
"""

from .budget import MAX_WORK, Work, compile_expression, differentiate, ordinal, substitute
from .constants import FLOAT_FUNCTIONS, MAX_MAGNITUDE, constant_value, tree_size
from .parse import (
    CONSTANTS,
    FUNCTION_ARITY,
    FUNCTIONS,
    MAX_DEPTH,
    MAX_EXPONENT,
    MAX_LENGTH,
    MAX_LITERAL,
    parse_expression,
)
from .sizes import derivative_size, substitution_size

__all__ = [
    'CONSTANTS',
    'FLOAT_FUNCTIONS',
    'FUNCTIONS',
    'FUNCTION_ARITY',
    'MAX_DEPTH',
    'MAX_EXPONENT',
    'MAX_LENGTH',
    'MAX_LITERAL',
    'MAX_MAGNITUDE',
    'MAX_WORK',
    'Work',
    'compile_expression',
    'constant_value',
    'derivative_size',
    'differentiate',
    'ordinal',
    'parse_expression',
    'substitute',
    'substitution_size',
    'tree_size',
]

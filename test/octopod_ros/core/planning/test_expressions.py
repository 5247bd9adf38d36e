"""Safe, bounded expression handling: accepted grammar, rejected injections, fuzzing (the surface and curve
inputs of Silva Rico (2009) ch. IV; docs/decisions/octopod-planning-expression-whitelist.md), and the bounds
(docs/decisions/octopod-planning-bounded-expressions.md): reported hangs and overflows as regressions, float64
constants, the work budget, generated trees through a whole plan."""

from __future__ import annotations

import math
import os
import re
import signal
import time
from collections.abc import Iterator
from contextlib import contextmanager, suppress

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from closed_chain_sim.core.errors import ParameterError, SingularityError
from octopod_ros.core.planning.curve import Curve
from octopod_ros.core.planning.expressions import (
    FUNCTION_ARITY,
    MAX_WORK,
    Work,
    compile_expression,
    constant_value,
    derivative_size,
    differentiate,
    parse_expression,
    substitution_size,
    tree_size,
)
from octopod_ros.core.planning.path import check_motion_finite
from octopod_ros.core.planning.plan import Plan, WalkConfig, plan_walk
from octopod_ros.core.planning.surface import Surface

XYZ = ('x', 'y', 'z')


@pytest.mark.parametrize(('text', 'point', 'expected'), [
    ('z - 0.05*sin(2*x)', (0.3, 0.0, 0.1), 0.1 - 0.05 * math.sin(0.6)),
    ('x**2 + y**2 - z', (1.5, -2.0, 0.25), 1.5**2 + 4.0 - 0.25),
    ('sqrt(y**2 + z**2) - 1', (0.0, 0.6, 0.8), 0.0),
    ('-z + exp(-x) * cos(pi*y)', (0.2, 0.5, 1.0), -1.0 + math.exp(-0.2) * math.cos(math.pi * 0.5)),
    ('atan2(y, x) + E', (1.0, 1.0, 0.0), math.pi / 4 + math.e),
    ('x**-2 + 2.5e-3', (2.0, 0.0, 0.0), 0.25 + 2.5e-3),
])
def test_accepts_math_and_evaluates_like_python_math(text, point, expected):
    expr = parse_expression(text, XYZ)
    f = compile_expression(expr, sp.symbols(XYZ, real=True))
    assert float(f(*point)) == pytest.approx(expected, rel=1e-14, abs=1e-14)


def test_gradient_is_analytic_and_matches_finite_differences():
    surf = Surface('z - 0.05*sin(2*x)*cos(3*y) - 0.1*x*y')
    rng = np.random.default_rng(7)
    p = rng.uniform(-1.0, 1.0, (20, 3))
    g = surf.gradient(p)
    h = 1e-6
    fd = np.stack([(surf.value(p + h * e) - surf.value(p - h * e)) / (2 * h) for e in np.eye(3)], axis=-1)
    np.testing.assert_allclose(g, fd, atol=1e-9)


INJECTIONS = [
    ("__import__('os').system('x')", 'call of Attribute'),
    ('__import__("os")', 'call of __import__'),
    ('().__class__', 'Attribute'),
    ('().__class__.__bases__[0].__subclasses__()', 'not allowed'),
    ('lambda: 1', 'Lambda'),
    ('x.real', 'Attribute'),
    ('eval("1")', 'call of eval'),
    ('exec("x=1")', 'call of exec'),
    ('open("/etc/passwd")', 'call of open'),
    ('sin.__globals__', 'Attribute'),
    ('[c for c in ()]', 'ListComp'),
    ('x[0]', 'Subscript'),
    ('"abc"', 'not a real number'),
    ('1j', 'not a real number'),
    ('x if y else z', 'IfExp'),
    ('x < y', 'Compare'),
    ('(x := 3)', 'NamedExpr'),
    ('9**9**9**9', 'constant exponent'),
    ('x**(2**10)', 'constant exponent'),
    ('10**1000', 'exponent 1000'),
    ('((2**64)**64)**64', 'too large'),
    ('1e400', 'exceeds'),
    ('x^2', r"'\^' is not a power"),
    ('sin(x, y)', 'takes 1 argument'),
    ('sin(x=1)', 'keyword'),
    ('foo(x)', 'call of foo'),
    ('gamma', "unknown name 'gamma'"),
    ('sin', 'needs a call'),
    ('1/0', 'not a finite real'),
    ('x +', 'syntax error'),
    ('', 'empty'),
    ('x; import os', 'syntax error'),
    ('(' * 300 + 'x' + ')' * 300, 'nested|parsed'),
    ('x' + '+x' * 1200, 'longer than'),
]


@pytest.mark.parametrize(('text', 'message'), INJECTIONS)
def test_rejects_injection_and_unsafe_syntax(text, message, monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr(os, 'system', lambda *a: calls.append(a))
    with pytest.raises(ParameterError, match=message):
        parse_expression(text, XYZ, name='surface')
    assert calls == []


def test_code_in_an_expression_is_never_executed(tmp_path, monkeypatch):
    target = tmp_path / 'pwned'
    monkeypatch.setattr(os, 'system', lambda *_: pytest.fail('os.system called'))
    for text in (f"open({str(target)!r}, 'w').write('x')",
                 f"__import__('pathlib').Path({str(target)!r}).touch()",
                 "__import__('os').system('touch pwned')"):
        with pytest.raises(ParameterError):
            parse_expression(text, XYZ)
        with pytest.raises(ParameterError):
            Surface(text)
    assert not target.exists()


def test_error_names_the_expression_and_the_problem():
    with pytest.raises(ParameterError, match=r"curve y\(gamma\) 'gamma \+ t': unknown name 't'; allowed names: gamma"):
        Curve('gamma', 'gamma + t', '0')
    with pytest.raises(ParameterError, match=r"surface '1 \+ 2': F does not depend on x, y or z"):
        Surface('1 + 2')


ALPHABET = st.sampled_from([
    *'xyz0123456789.+-*/()e ,_[]', '**', 'sin', 'cos', 'sqrt', 'pi', 'E', '__', 'import', 'os', 'lambda', ':',
    '"', "'", '.', '^',
    'exec', 'eval', 'class', '=', 'gamma', 'atan2', '1e308', '9**9'])


@settings(max_examples=400, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(ALPHABET, min_size=0, max_size=30).map(''.join))
def test_fuzz_random_strings_either_parse_to_safe_sympy_or_raise_parameter_error(text):
    try:
        expr = parse_expression(text, XYZ)
    except ParameterError as err:
        message = str(err)
        assert 'expression' in message
        return
    assert isinstance(expr, sp.Expr)
    assert {s.name for s in expr.free_symbols} <= set(XYZ)
    assert not expr.atoms(sp.Function) - {a for a in expr.atoms(sp.Function) if a.func in {
        sp.sin, sp.cos, sp.tan, sp.asin, sp.acos, sp.atan, sp.atan2, sp.sinh, sp.cosh, sp.tanh,
        sp.exp, sp.log}}


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.text(max_size=60))
@pytest.mark.slow
def test_fuzz_arbitrary_unicode_never_escapes(text):
    with suppress(ParameterError):
        parse_expression(text, XYZ)


# --- bounded handling (docs/decisions/octopod-planning-bounded-expressions.md) ------------------------

@contextmanager
def answers_within(seconds: float) -> Iterator[None]:
    """Fail the test, instead of hanging the suite, if the block runs longer than ``seconds``.

    A guard of the test only (SIGALRM interrupts sympy's and mpmath's pure-Python loops, as the
    unbounded code on main needed); the code under test is bounded by its work budget, not by time.
    """
    def expire(*_: object) -> None:
        pytest.fail(f'did not answer within {seconds} s')

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def _plan(surface: str, curve: tuple[str, str, str] = ('gamma', '0', '0')) -> Plan:
    return plan_walk(WalkConfig(surface=surface, curve=curve, duration=1.0, gamma_f=1.0))


SIN10 = 'z - 0.01*' + 'sin(' * 10 + 'x' + ')' * 10

#: (id, surface, curve, message): inputs that passed the whitelist and then hung or crashed on the
#: code before the bounds (what it did is in the id); each now answers with one ParameterError.
REGRESSIONS = [
    ('nested exponentials of a large constant: hung in evalf (minutes)',
     'z - exp(exp(exp(100)))', ('gamma', '0', '0'),
     r"^surface 'z - exp\(exp\(exp\(100\)\)\)': exp\(exp\(100\)\) grows beyond float range \(\|value\| > 1e\+300\)$"),
    ('exponential tower under a power: hung in evalf',
     'z - 0.01*exp((exp(exp(100)))**64)', ('gamma', '0', '0'), r': exp\(exp\(100\)\) grows beyond float range'),
    ('exponential tower: OverflowError (int too large to convert to float) in mpmath',
     'z - 0.01*exp(((exp(exp(1000)))**64)**64)', ('gamma', '0', '0'), r': exp\(1000\) grows beyond float range'),
    ('sinh of an exponential tower: OverflowError (too many digits in integer) in mpmath',
     'z - (-(64) - sinh(exp(exp(exp(log(64))))))', ('gamma', '0', '0'),
     r': exp\(exp\(exp\(log\(64\)\)\)\) grows beyond float range'),
    ('tower in the curve: hung in evalf',
     'z', ('gamma + 0.01*sinh(exp(exp(exp(pi**64))))', '0', '0'),
     r"^curve x\(gamma\) '.*': exp\(pi\*\*64\) grows beyond float range"),
    ('a constant squared in the gradient: OverflowError in the lambdified code',
     'z - 0.01*sinh(atan2(700**64, atan2(1e-6, x)))', ('gamma', '0', '0'),
     r"^surface '.*': dF/dx: a number of about 1e\+364 grows beyond float range"),
    ('log(0) on the curve: KeyError ComplexInfinity from the code printer',
     'z - 0.01*(10**0.5 - log(1000*z))', ('gamma', '0', '0'),
     r"on surface '.*': dF/dz\(r\(gamma\)\): zoo \(a division by zero\) is not a finite real number"),
    ('DiracDelta in a derivative: NameError in the lambdified code',
     'z - 0.01*sin(atan2(atan2(1e-6, x), atan2(1e-6, x)))', ('gamma', '0', '0'),
     r'the 1st derivative of dF/dx\(r\(gamma\)\) in gamma: DiracDelta\(.*\) involves DiracDelta, not one of'),
    ('sin nested ten deep, the curve on it: derivative swell, planned in about 6 s',
     SIN10, ('gamma', '0', SIN10[4:].replace('x', 'gamma')),
     r'too complex: the \d(st|nd|rd) derivative of \S+ in gamma would have about \d+ nodes, '
     r'beyond the budget of 6000 for the whole expression '
     r'\(docs/decisions/octopod-planning-bounded-expressions\.md\)$'),
    ('a slowly parametrised curve: MemoryError (1.7 GiB arc-length table)',
     'z', ('1e-4*gamma', '0', '0'), r'^module 2: no intersection of the joint sphere'),
]


@pytest.mark.parametrize(('surface', 'curve', 'message'), [r[1:] for r in REGRESSIONS],
                         ids=[r[0] for r in REGRESSIONS])
def test_reported_hang_and_overflow_inputs_answer_with_one_parameter_error(surface, curve, message):
    with answers_within(30.0), pytest.raises(ParameterError) as err:
        _plan(surface, curve)
    assert re.search(message, str(err.value)), str(err.value)
    assert '\n' not in str(err.value)


def test_constants_are_evaluated_in_float64_without_mpmath():
    x = sp.Symbol('x', real=True)
    assert constant_value(sp.exp(2) * sp.pi - sp.Rational(1, 3)) == math.exp(2) * math.pi - 1 / 3
    assert constant_value(sp.atan2(1, -2) + sp.sqrt(2)) == math.atan2(1, -2) + math.sqrt(2)
    assert constant_value(sp.exp(sp.exp(sp.exp(100)))) == math.inf  # instantly (evalf would not end)
    assert constant_value(sp.Integer(10)**400) == math.inf
    assert constant_value(sp.exp(-sp.exp(100))) == 0.0
    for not_real in (sp.sqrt(-2), sp.log(-1), sp.asin(3), sp.zoo, sp.nan, sp.Integer(-8)**sp.Rational(1, 3)):
        assert math.isnan(constant_value(not_real)), not_real
    assert math.isnan(constant_value(sp.Function('g')(1)))
    assert tree_size(sp.sin(x) * sp.cos(sp.sin(x))) == 6  # sub-trees counted with multiplicity


def test_work_budget_refuses_a_derivative_before_sympy_computes_it(monkeypatch):
    x = sp.Symbol('x', real=True)
    expr = parse_expression(SIN10[4:], XYZ)
    predicted = derivative_size(expr, x)
    # chain rule: D(sin^k x) = 1 + (1 + |cos(sin^(k-1) x)| - |sin^(k-1) x| + D(sin^(k-1) x)) = 3 + k + D(…),
    # D(x) = 1, so D(sin^10 x) = 86; the product rule on 0.01 · sin^10 x adds 1 + 1 + |0.01|
    assert predicted == 89
    work = Work("surface 'test'", limit=predicted - 1)
    monkeypatch.setattr(sp, 'diff', lambda *_: pytest.fail('sympy.diff started'))
    with pytest.raises(ParameterError, match=rf"^surface 'test': too complex: dF/dx would have about "
                                             rf"{predicted} nodes, beyond the budget of {predicted - 1} for the whole"):
        differentiate(expr, x, work, step='dF/dx')
    assert work.used == 0


def test_compiled_expressions_hold_only_evaluable_functions_and_finite_constants():
    x = sp.Symbol('x', real=True)
    for expr, message in ((sp.DiracDelta(x), 'involves DiracDelta'), (x * sp.zoo, 'zoo'),
                          (x * sp.exp(800), r'exp\(800\) grows beyond float range'),
                          (x * sp.Integer(10)**301, r'a number of about 1e\+301 grows beyond float range')):
        with pytest.raises(ParameterError, match=message):
            compile_expression(expr, [x], step='test')


def test_planner_refuses_a_derivative_that_overflows_on_the_table():
    """r(γ) and r'(γ) are finite up to γf, r'' is not: refused at the table, naming the order and γ."""
    curve = ('gamma', '0', 'exp(1e3*gamma - 460)')
    with pytest.raises(ParameterError, match=r"the 2nd derivative of r\(gamma\) in gamma grows beyond float "
                                             r"range at gamma=1\.15"):
        plan_walk(WalkConfig(surface='z - exp(1e3*x - 460)', curve=curve, duration=1.0, gamma_f=1.16))


def test_non_finite_motion_is_refused_naming_the_sample():
    a = np.zeros((5, 2, 3))
    a[3, 1, 2] = np.inf
    with pytest.raises(ParameterError, match=r'^where: the planned a grows beyond float range at sample 3 '
                                             r'\(t=0\.3 s, gamma=1\.5\)'):
        check_motion_finite('where', {'t': np.full(5, np.nan), 'x': np.zeros((5, 3)), 'a': a},
                            np.linspace(0.0, 2.0, 5), np.linspace(0.0, 0.4, 5))


# --- generated expressions (Hypothesis): whitelisted trees, large and small constants ----------
UNARY = tuple(name for name, arity in FUNCTION_ARITY.items() if arity == 1)
CONSTANT_TEXTS = ('1e12', '1e6', '1000', '710', '700', '100', '64', '20', '10', 'pi', 'E',
                  '0', '1', '2', '0.5', '0.05', '1e-6', '1e-12', '-1', '-3', '1e-300')
LARGE = CONSTANT_TEXTS[:11]
EXPONENT_TEXTS = ('2', '3', '-1', '-2', '0.5', '1.5', '64', '-64', '63')
Tree = tuple[object, ...]


def _leaves(names: tuple[str, ...]) -> st.SearchStrategy[Tree]:
    return st.one_of(st.sampled_from(names).map(lambda v: ('var', v)),
                     st.sampled_from(CONSTANT_TEXTS).map(lambda c: ('num', c)))


def _extend(children: st.SearchStrategy[Tree]) -> st.SearchStrategy[Tree]:
    return st.one_of(
        st.tuples(st.just('call'), st.sampled_from(UNARY), children),
        st.tuples(st.just('atan2'), children, children),
        st.tuples(st.just('bin'), st.sampled_from(('+', '-', '*', '/')), children, children),
        st.tuples(st.just('pow'), children, st.sampled_from(EXPONENT_TEXTS)),
        st.tuples(st.just('powt'), children, children),  # a constant exponent tree is refused
        st.tuples(st.just('neg'), children))


def _tower(names: tuple[str, ...]) -> st.SearchStrategy[Tree]:
    """Nested exponentials and powers of large constants (the reported hang)."""
    inner = st.one_of(st.sampled_from(LARGE).map(lambda c: ('num', c)),
                      st.tuples(st.just('bin'), st.just('*'), st.sampled_from(LARGE).map(lambda c: ('num', c)),
                                st.sampled_from(names).map(lambda v: ('var', v))))
    wraps = st.lists(st.sampled_from(('exp', 'exp', 'exp', 'sinh', 'cosh', 'pow', 'sqrt', 'log')), min_size=1,
                     max_size=5)

    def wrap(tree: Tree, outer: list[str]) -> Tree:
        for f in outer:
            tree = ('pow', tree, '64') if f == 'pow' else ('call', f, tree)
        return tree

    return st.builds(wrap, inner, wraps)


def trees(names: tuple[str, ...]) -> st.SearchStrategy[Tree]:
    """Random whitelisted trees in the placeholder ``names``, towers of large constants mixed in."""
    base = st.recursive(_leaves(names), _extend, max_leaves=10)
    mixed = st.tuples(st.just('bin'), st.sampled_from(('+', '*', '-')), base, _tower(names))
    return st.one_of(base, _tower(names), mixed)


def render(tree: Tree, names: dict[str, str]) -> str:
    """The expression text of ``tree`` with placeholders replaced by ``names``."""
    kind, *args = tree
    r = [render(a, names) if isinstance(a, tuple) else a for a in args]
    return {'var': lambda: names[str(r[0])], 'num': lambda: str(r[0]), 'call': lambda: f'{r[0]}({r[1]})',
            'atan2': lambda: f'atan2({r[0]}, {r[1]})', 'bin': lambda: f'({r[1]} {r[0]} {r[2]})',
            'pow': lambda: f'({r[0]})**{r[1]}', 'powt': lambda: f'({r[0]})**({r[1]})',
            'neg': lambda: f'-({r[0]})'}[str(kind)]()


def _walk_case(mode: int, t: Tree, u: Tree) -> tuple[str, tuple[str, str, str]]:
    """0: height field z − f(x, y) with the curve (γ, 0, f(γ, 0)) on it; 1: a curve on z = 0; 2: a
    surface z − 0.01 f(x, z) under the thesis line."""
    if mode == 0:
        return f'z - ({render(t, {"X": "x", "Y": "y"})})', ('gamma', '0', render(t, {'X': 'gamma', 'Y': '0'}))
    if mode == 1:
        g = render(u, {'G': 'gamma'})
        return 'z', (f'gamma + 0.01*({g})', f'0.01*({g})', '0')
    return f'z - 0.01*({render(t, {"X": "x", "Y": "z"})})', ('gamma', '0', '0')


PLAN_ARRAYS = ('s', 's_d', 's_dd', 'gamma', 'x', 'v', 'a', 'R', 'euler', 'euler_d', 'euler_dd', 'omega', 'alpha',
               'p_s', 'feet_p', 'feet_v', 'feet_a', 'progress')


@settings(max_examples=60, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.integers(0, 2), trees(('X', 'Y')), trees(('G',)))
def test_generated_expressions_plan_finite_or_refuse_within_the_bound(mode, t, u):
    """Surface + curve + a 1 s plan: finite arrays or one ParameterError/SingularityError; the work of
    each build within MAX_WORK (the deterministic measure) and the wall time within 5 x 2 s (load)."""
    surface, curve = _walk_case(mode, t, u)
    start = time.perf_counter()
    with answers_within(60.0):
        try:
            built = Surface(surface)
            plan = plan_walk(WalkConfig(surface=built, curve=curve, duration=1.0, gamma_f=1.0))
        except (ParameterError, SingularityError) as err:
            message, plan = str(err), None
            assert '\n' not in message
    elapsed = time.perf_counter() - start
    assert elapsed < 10.0, f'{elapsed:.1f} s for {surface!r}, {curve!r}'
    if plan is not None:
        assert built.work <= MAX_WORK and plan.path.work <= MAX_WORK
        for name in PLAN_ARRAYS:
            assert np.all(np.isfinite(getattr(plan, name))), name


@settings(max_examples=120, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(trees(('G',)))
@pytest.mark.slow
def test_predicted_sizes_bound_what_sympy_builds(t):
    """The gate of the work budget is sound within its factor: sympy's derivative (substitution) is
    at most twice what :func:`derivative_size` (:func:`substitution_size`) predicts."""
    g = sp.Symbol('gamma', real=True)
    try:
        expr = parse_expression(render(t, {'G': 'gamma'}), ('gamma',))
    except ParameterError:
        return
    x = sp.Symbol('x', real=True)
    mapping = {g: 3 * sp.sin(x) + x**2}
    assert tree_size(expr.subs(mapping)) <= 2 * substitution_size(expr, mapping)
    for _ in range(3):
        predicted = derivative_size(expr, g)
        if predicted > 1000:  # keeps the test fast; the bound does not depend on the size
            break
        expr = sp.diff(expr, g)
        assert tree_size(expr) <= 2 * predicted, expr

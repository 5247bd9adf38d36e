"""Safe expression parsing: accepted grammar, rejected injections, fuzzing.

The surface and curve inputs of Silva Rico (2009) ch. IV; docs/decisions.md §5 D1.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from closed_chain_sim.core.errors import ParameterError
from octopod_ros.core.planning.curve import Curve
from octopod_ros.core.planning.expressions import compile_expression, parse_expression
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
    monkeypatch.setattr(os, 'system', lambda *a: pytest.fail('os.system called'))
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


ALPHABET = st.sampled_from(list('xyz0123456789.+-*/()e ,_[]') + [
    '**', 'sin', 'cos', 'sqrt', 'pi', 'E', '__', 'import', 'os', 'lambda', ':', '"', "'", '.', '^',
    'exec', 'eval', 'class', '=', 'gamma', 'atan2', '1e308', '9**9'])


@settings(max_examples=400, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(ALPHABET, min_size=0, max_size=30).map(''.join))
def test_fuzz_random_strings_either_parse_to_safe_sympy_or_raise_parameter_error(text):
    try:
        expr = parse_expression(text, XYZ)
    except ParameterError as err:
        assert 'expression' in str(err)
        return
    assert isinstance(expr, sp.Expr)
    assert {s.name for s in expr.free_symbols} <= set(XYZ)
    assert not expr.atoms(sp.Function) - {a for a in expr.atoms(sp.Function) if a.func in {
        sp.sin, sp.cos, sp.tan, sp.asin, sp.acos, sp.atan, sp.atan2, sp.sinh, sp.cosh, sp.tanh,
        sp.exp, sp.log}}


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.text(max_size=60))
def test_fuzz_arbitrary_unicode_never_escapes(text):
    try:
        parse_expression(text, XYZ)
    except ParameterError:
        pass

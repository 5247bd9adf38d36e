"""Boundary checks and the error hierarchy (closed_chain_sim.core.validate, .errors)."""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import pytest

from closed_chain_sim.core import errors
from closed_chain_sim.core.errors import ClosedChainError, ParameterError, ShapeError, UnreachableError
from closed_chain_sim.core.validate import as_array, check_finite, check_shape, checked_array


def test_as_array_converts_and_names_failures() -> None:
    out = as_array([1, 2], 'q')
    assert out.dtype == np.float64 and out.tolist() == [1.0, 2.0]
    with pytest.raises(ShapeError, match=r'^q: cannot convert to a float array: '):
        as_array(['a', 'b'], 'q')
    with pytest.raises(ShapeError, match=r'^q: cannot convert to a float array: '):
        as_array([[1.0], [1.0, 2.0]], 'q')


@pytest.mark.parametrize(('shape', 'tail', 'message'), [
    ((3,), (2,), 'q: expected (..., 2), got (3,)'),
    ((), (2,), 'q: expected (..., 2), got ()'),
    ((4, 8, 2), (8, 3), 'q: expected (..., 8, 3), got (4, 8, 2)'),
])
def test_check_shape_message(shape: tuple[int, ...], tail: tuple[int, ...], message: str) -> None:
    with pytest.raises(ShapeError, match='^' + re.escape(message) + '$'):
        check_shape(np.zeros(shape), tail, 'q')


def test_check_shape_accepts_any_leading_shape() -> None:
    for shape in ((2,), (5, 2), (3, 4, 2)):
        check_shape(np.zeros(shape), (2,), 'q')


def test_check_finite_names_the_first_bad_index() -> None:
    a = np.zeros((3, 4))
    check_finite(a, 'feet')
    a[2, 1], a[1, 3] = np.inf, np.nan
    with pytest.raises(ShapeError, match=r'^feet: non-finite value nan at index \(1, 3\)$'):
        check_finite(a, 'feet')


def test_checked_array_checks_the_leading_shape() -> None:
    ok = checked_array(np.zeros((5, 8, 3)), (8, 3), 'foot_vel', lead=(5,), lead_of='ik.theta')
    assert ok.shape == (5, 8, 3)
    with pytest.raises(ShapeError, match=r'^foot_vel: expected leading shape \(\) \(that of ik\.theta\), '
                                         r'got \(5, 8, 3\); hint: one sample'):
        checked_array(np.zeros((5, 8, 3)), (8, 3), 'foot_vel', lead=(), lead_of='ik.theta')
    with pytest.raises(ShapeError, match=r'^x: non-finite value inf'):
        checked_array([np.inf, 0.0], (2,), 'x')


def test_error_hierarchy() -> None:
    for cls in (ParameterError, ShapeError, UnreachableError, errors.SingularityError, errors.BranchJumpError):
        assert issubclass(cls, ClosedChainError) and issubclass(cls, ValueError)


@pytest.mark.parametrize(('kwargs', 'message'), [
    ({'index': (2,), 'ratio': None}, 'leg 1: unreachable at index (2,)'),
    ({'index': (2,), 'ratio': None, 'detail': 'circles do not intersect'}, 'leg 1: circles do not intersect'),
    ({'index': (0, 1), 'ratio': -1.5}, 'leg 1: no real solution at index (0, 1): |C|/sqrt(A^2+B^2) = 1.5 > 1'),
    ({'index': (), 'ratio': 1.25, 'detail': 'bound'}, 'leg 1: no real solution at index (): '
                                                     '|C|/sqrt(A^2+B^2) = 1.25 > 1 (bound)'),
])
def test_unreachable_error_messages(kwargs: dict[str, Any], message: str) -> None:
    err = UnreachableError('leg 1', **kwargs)
    assert str(err) == message
    assert (err.where, err.index, err.ratio, err.detail) == ('leg 1', kwargs['index'], kwargs['ratio'],
                                                             kwargs.get('detail', ''))

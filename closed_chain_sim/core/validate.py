"""Checks at the public boundary of the cores: conversion, shapes, finiteness.

Every public core function converts and checks its array arguments once, on entry, so that bad
input gets one message naming the argument and never turns into a NaN downstream. Messages read
like ``'q: expected (..., 2), got (3,)'`` and ``'feet: non-finite value nan at index (3, 2)'``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from .errors import ParameterError, ShapeError
from .types import F64


def as_array(value: Any, name: str) -> F64:
    """Convert ``value`` to a float64 array, naming it in the error if that fails."""
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        msg = f'{name}: cannot convert to a float array: {err}'
        raise ShapeError(msg) from err


def check_shape(arr: F64, tail: tuple[int, ...], name: str) -> None:
    """Require ``arr.shape == (..., *tail)``.

    Raises:
        ShapeError: ``'q: expected (..., 2), got (3,)'``.
    """
    if arr.ndim < len(tail) or tuple(arr.shape[arr.ndim - len(tail):]) != tail:
        want = ', '.join(['...', *map(str, tail)])
        msg = f'{name}: expected ({want}), got {tuple(arr.shape)}'
        raise ShapeError(msg)


def check_finite(arr: F64, name: str) -> None:
    """Require every entry of ``arr`` to be finite; name the first bad index.

    Raises:
        ShapeError: ``'feet: non-finite value nan at index (3, 2)'``.
    """
    bad = ~np.isfinite(arr)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        msg = f'{name}: non-finite value {float(arr[index])} at index {index}'
        raise ShapeError(msg)


def checked_array(value: Any, tail: tuple[int, ...], name: str, *, lead: tuple[int, ...] | None = None,
                  lead_of: str = '') -> F64:
    """``value`` as a finite float64 array of shape ``(*lead, *tail)`` (any lead if None).

    Args:
        value: the argument.
        tail: required trailing shape, e.g. ``(8, 3)``.
        name: the argument's name for the messages.
        lead: required leading (time) shape, e.g. ``()`` for one sample or ``(N,)``.
        lead_of: what fixes ``lead``, for the message (e.g. ``'ik.theta'``).

    Raises:
        ShapeError: not convertible, wrong trailing or leading shape, or NaN/inf.
    """
    arr = as_array(value, name)
    check_shape(arr, tail, name)
    if lead is not None and arr.shape[:arr.ndim - len(tail)] != lead:
        source = f' (that of {lead_of})' if lead_of else ''
        msg = (f'{name}: expected leading shape {lead}{source}, got {arr.shape}; hint: one sample has '
               f'no leading axis, N samples have (N, ...)')
        raise ShapeError(msg)
    check_finite(arr, name)
    return arr


def check_choice(name: str, value: Any, choices: Iterable[Any]) -> None:
    """Refuse a value that is not one of ``choices``: ``'mode = 'fast': expected one of ['static',
    'dynamic']'`` (the choices in the order given).

    Raises:
        ParameterError: ``value`` not in ``choices``.
    """
    valid = list(choices)
    if value not in valid:
        msg = f'{name} = {value!r}: expected one of {valid}'
        raise ParameterError(msg)


def check_names(what: str, names: Iterable[str], expected: Sequence[str]) -> None:
    """Refuse a message whose names (joints, legs, bodies) are not ``expected``, in that order:
    the one check of every node that reads named arrays.

    Raises:
        ShapeError: ``'joint_states names do not match the description: got 71 names from
            'leg1_theta1', expected 72 from 'leg1_theta1' to 'leg8_theta9''``.
    """
    got = list(names)
    if got != list(expected):
        first = f' from {got[0]!r}' if got else ''
        msg = (f'{what} names do not match the description: got {len(got)} names{first}, expected '
               f'{len(expected)} from {expected[0]!r} to {expected[-1]!r}')
        raise ShapeError(msg)

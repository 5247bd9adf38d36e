"""Boundary checks for public core functions: shapes and finiteness (style guide §4)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import ShapeError

F64 = NDArray[np.float64]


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
    """Require every entry of ``arr`` to be finite; name the first bad index."""
    bad = ~np.isfinite(arr)
    if np.any(bad):
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        msg = f'{name}: non-finite value {arr[index]!r} at index {index}'
        raise ShapeError(msg)

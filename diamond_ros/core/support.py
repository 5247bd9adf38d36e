"""Argument checks and 2×2 algebra shared by the diamond dynamics modules.

# code   meaning                                         shape
# A      stacked 2×2 matrices                           (..., 2, 2)
# b      stacked 2-vectors                              (..., 2)
"""

from __future__ import annotations

import numpy as np

from closed_chain_sim.core.errors import ShapeError, SingularityError
from closed_chain_sim.core.types import F64
from closed_chain_sim.core.validate import as_array, check_finite, check_shape

from .ik import DiamondIK
from .params import DiamondParams

__all__ = ['broadcast', 'check_finite_result', 'external_force', 'solve_2x2', 'transpose', 'vec2']


def vec2(arr: object, name: str) -> F64:
    """``arr`` as a finite float array of shape (..., 2) (ShapeError names ``name``)."""
    a = as_array(arr, name)
    check_shape(a, (2,), name)
    check_finite(a, name)
    return a


def broadcast(*named: tuple[F64, str]) -> list[F64]:
    """The arrays broadcast to one shape; ShapeError lists every name and shape if they do not."""
    if all(a.shape == named[0][0].shape for a, _ in named):
        return [a for a, _ in named]
    try:
        shape = np.broadcast_shapes(*(a.shape for a, _ in named))
    except ValueError:
        shapes = ', '.join(f'{n} {a.shape}' for a, n in named)
        msg = f'cannot broadcast {shapes} to a common (..., 2)'
        raise ShapeError(msg) from None
    return [np.broadcast_to(a, shape) for a, _ in named]


def check_finite_result(arr: F64, name: str, ik: DiamondIK) -> None:
    """SingularityError naming the first sample where ``arr`` is not finite and its joint angles."""
    bad = ~np.isfinite(arr)
    if np.any(bad):
        index = tuple(int(i) for i in np.argwhere(bad)[0])[: ik.theta.ndim - 1]
        deg = np.degrees(ik.theta[index])
        msg = (f'{name}: not finite at sample {index}: singular configuration (theta = '
               f'{np.array2string(deg, precision=3)} deg; type I/II singularity, '
               f'docs/decisions/diamond-singularity-margin.md)')
        raise SingularityError(msg)


def external_force(p: DiamondParams, F_e: object) -> F64:
    """The external end-effector force: ``p.F_e`` when None, else checked (..., 2) [N]."""
    return np.asarray(p.F_e, dtype=np.float64) if F_e is None else vec2(F_e, 'F_e')


def transpose(A: F64) -> F64:
    """Aᵀ of stacked matrices."""
    return np.swapaxes(A, -1, -2)


def solve_2x2(A: F64, b: F64) -> tuple[F64, F64]:
    """x = A⁻¹ b for stacked 2×2 A by Cramer's rule, and det A (inf/NaN where det A = 0)."""
    det = A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]
    with np.errstate(divide='ignore', invalid='ignore'):
        x0 = (A[..., 1, 1] * b[..., 0] - A[..., 0, 1] * b[..., 1]) / det
        x1 = (A[..., 0, 0] * b[..., 1] - A[..., 1, 0] * b[..., 0]) / det
    return np.stack((x0, x1), -1), det

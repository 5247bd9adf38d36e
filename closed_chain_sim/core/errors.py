"""Error hierarchy shared by both robots (DEVELOPERS.md, "Conventions").

Every error subclasses :class:`ClosedChainError` and a builtin (``ValueError``) so callers may
catch either.  Values the user acts on are attributes as well as part of the message.
"""

from __future__ import annotations


class ClosedChainError(Exception):
    """Base class of every error raised by closed_chain_sim."""


class ParameterError(ClosedChainError, ValueError):
    """A parameter (robot description, node parameter, YAML entry) is missing or invalid."""


class ShapeError(ClosedChainError, ValueError):
    """An array argument has the wrong shape, or holds NaN/inf."""


class UnreachableError(ClosedChainError, ValueError):
    """No real solution: the target lies outside the workspace.

    Attributes:
        where: equation and angle being solved, e.g. ``'T3.8 theta2'``.
        index: index of the first offending sample, e.g. ``(12,)`` or ``(12, 3)``.
        ratio: ``-C / sqrt(A^2 + B^2)`` there (``|ratio| > 1`` means unreachable), or None when
            the bound is not of that form (``detail`` then names it).
        detail: the violated geometric bound in words (may be empty).
    """

    def __init__(self, where: str, *, index: tuple[int, ...], ratio: float | None, detail: str = '') -> None:
        self.where, self.index, self.ratio, self.detail = where, index, ratio, detail
        if ratio is None:  # not a trigonometric bound: the detail says what was violated
            msg = f'{where}: {detail}' if detail else f'{where}: unreachable at index {index}'
        else:
            extra = f' ({detail})' if detail else ''
            msg = (
                f'{where}: no real solution at index {index}: '
                f'|C|/sqrt(A^2+B^2) = {abs(ratio):.6g} > 1{extra}'
            )
        super().__init__(msg)


class SingularityError(ClosedChainError, ValueError):
    """The configuration is at (or within a margin of) a singularity."""


class BranchJumpError(ClosedChainError, ValueError):
    """A trajectory would switch assembly mode between two consecutive samples."""

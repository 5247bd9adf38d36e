"""Robot-independent numpy helpers (never imports rclpy or rosbags)."""

from .errors import (
    BranchJumpError,
    ClosedChainError,
    ParameterError,
    ShapeError,
    SingularityError,
    UnreachableError,
)
from .trig import solve_trig
from .validate import as_array, check_finite, check_shape

__all__ = [
    'BranchJumpError',
    'ClosedChainError',
    'ParameterError',
    'ShapeError',
    'SingularityError',
    'UnreachableError',
    'as_array',
    'check_finite',
    'check_shape',
    'solve_trig',
]

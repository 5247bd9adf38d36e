"""Robot-independent numpy helpers shared by both cores (never imports rclpy or rosbags).

errors (the error hierarchy), types (array aliases), validate (boundary checks), trig (angles and
``A cos θ + B sin θ + C = 0``), spatial (cross product, ``S(r)``, rotations of vector stacks),
quintic (rest-to-rest time scaling).
"""

from .errors import (
    BranchJumpError,
    ClosedChainError,
    ParameterError,
    ShapeError,
    SingularityError,
    UnreachableError,
)
from .quintic import QuinticSample, quintic_profile
from .spatial import cross, rotate, rotate_back, skew
from .trig import RATIO_TOL, TrigRoots, first_unreachable, solve_trig, trig_ratio, trig_roots, wrap
from .types import F64, I64, Bool
from .validate import as_array, check_finite, check_shape, checked_array

__all__ = [
    'F64',
    'I64',
    'RATIO_TOL',
    'Bool',
    'BranchJumpError',
    'ClosedChainError',
    'ParameterError',
    'QuinticSample',
    'ShapeError',
    'SingularityError',
    'TrigRoots',
    'UnreachableError',
    'as_array',
    'check_finite',
    'check_shape',
    'checked_array',
    'cross',
    'first_unreachable',
    'quintic_profile',
    'rotate',
    'rotate_back',
    'skew',
    'solve_trig',
    'trig_ratio',
    'trig_roots',
    'wrap',
]

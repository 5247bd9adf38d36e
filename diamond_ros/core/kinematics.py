"""Diamond robot kinematics (García Gálvez 2008, §3.3 and Appendix A), one name for its three modules.

:mod:`~diamond_ros.core.ik` (inverse positions, velocities, accelerations),
:mod:`~diamond_ros.core.ik_thesis` (the thesis' literal V/H formulas, for regression) and
:mod:`~diamond_ros.core.fk` (forward kinematics, singularity margins, joint positions).
"""

from __future__ import annotations

from .fk import check_configuration, forward_kinematics, joint_points, singularity_margins
from .ik import (
    DEFAULT_MAX_JUMP,
    DiamondIK,
    JointTrajectory,
    ik_acceleration,
    ik_position,
    ik_velocity,
    inverse_kinematics,
    reach_slack,
    unwrap_along_time,
    wrap_angle,
)
from .ik_thesis import ik_acceleration_thesis, ik_velocity_thesis

__all__ = [
    'DEFAULT_MAX_JUMP',
    'DiamondIK',
    'JointTrajectory',
    'check_configuration',
    'forward_kinematics',
    'ik_acceleration',
    'ik_acceleration_thesis',
    'ik_position',
    'ik_velocity',
    'ik_velocity_thesis',
    'inverse_kinematics',
    'joint_points',
    'reach_slack',
    'singularity_margins',
    'unwrap_along_time',
    'wrap_angle',
]
